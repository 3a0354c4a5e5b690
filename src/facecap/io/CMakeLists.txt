facecap_library(io SOURCES marker_trajectories.cc c3d.cc trc.cc DEPS facecap_util Eigen3::Eigen)
facecap_test(io c3d_test)
facecap_test(io trc_test)
