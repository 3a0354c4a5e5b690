facecap_library(io SOURCES marker_trajectories.cc c3d.cc trc.cc animated_glb.cc
                DEPS facecap_geometry Eigen3::Eigen TinyGLTF::TinyGLTF)
facecap_test(io c3d_test)
facecap_test(io trc_test)
facecap_test(io animated_glb_test)
