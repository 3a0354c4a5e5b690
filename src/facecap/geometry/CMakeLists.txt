facecap_library(geometry SOURCES rotation.cc rigid3.cc DEPS facecap_util Eigen3::Eigen)
facecap_test(geometry rotation_test DEPS ${OpenCV_LIBS})
facecap_test(geometry rigid3_test)
