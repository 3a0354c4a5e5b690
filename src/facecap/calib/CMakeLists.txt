facecap_library(calib SOURCES board.cc board_detection.cc board_bundle_adjustment.cc
                              pose_averaging.cc rig_calibration.cc
                DEPS facecap_camera ${OpenCV_LIBS} Ceres::ceres)
facecap_test(calib board_test)
facecap_test(calib rig_calibration_test)
