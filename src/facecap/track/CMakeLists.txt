facecap_library(track SOURCES motion_model.cc DEPS facecap_geometry)
facecap_test(track motion_model_test)
