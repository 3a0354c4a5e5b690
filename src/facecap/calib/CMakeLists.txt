facecap_library(calib SOURCES board.cc board_detection.cc board_bundle_adjustment.cc
                              pose_averaging.cc rig_calibration.cc capture_reader.cc
                              capture_calibration.cc calibration_report.cc
                              rig_accuracy.cc
                DEPS facecap_camera ${OpenCV_LIBS} Ceres::ceres nlohmann_json::nlohmann_json)
facecap_test(calib board_test)
facecap_test(calib pose_averaging_test)
facecap_test(calib rig_calibration_test)
facecap_test(calib rig_accuracy_test)
facecap_test(calib capture_calibration_test SLOW)
facecap_test(calib stereo_photographs_test
  DEFINES FACECAP_OPENCV_SAMPLE_DATA="/usr/share/doc/opencv-doc/examples/data")
