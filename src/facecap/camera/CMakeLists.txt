facecap_library(camera SOURCES camera.cc epipolar.cc rig.cc rig_io.cc rig_summary.cc
                standard_rigs.cc triangulation.cc rigid_pose_refinement.cc
                DEPS facecap_geometry ${OpenCV_LIBS})
facecap_test(camera camera_test)
facecap_test(camera rig_io_test)
facecap_test(camera standard_rigs_test)
facecap_test(camera epipolar_test)
facecap_test(camera triangulation_test DEPS ${OpenCV_LIBS})
facecap_test(camera rigid_pose_refinement_test)
