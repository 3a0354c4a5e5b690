facecap_library(detect SOURCES marker_detector.cc marker_cores.cc measured_regions.cc rim_ellipse_fit.cc edge_bits_avx2.cc faint_detections.cc take_marker_detector.cc
                        synthetic_markers.cc detection_accuracy.cc
                DEPS facecap_util Eigen3::Eigen opencv_core opencv_imgproc)

# The slow, clear reference the tests hold the fast detector against; not part of the library.
if(FACECAP_BUILD_TESTS)
  add_library(facecap_detect_reference STATIC reference_marker_detector.cc)
  target_link_libraries(facecap_detect_reference PUBLIC facecap_detect Eigen3::Eigen)
  facecap_target_defaults(facecap_detect_reference)
endif()
facecap_test(detect marker_detector_test DEPS facecap_detect_reference)
facecap_test(detect detection_accuracy_test)
facecap_test(detect faint_detections_test)
facecap_test(detect marker_cores_test)
facecap_test(detect measured_regions_test)
facecap_test(detect edge_bits_avx2_test)
facecap_test(detect rim_ellipse_fit_test)

# The OpenCV baselines of the speed comparison (bench/detect_bench.cc, facecap bench detect).
facecap_library(detect_baseline SOURCES opencv_baseline.cc detect_bench_scene.cc
                DEPS facecap_detect opencv_imgproc opencv_features2d)
