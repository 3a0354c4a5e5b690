facecap_library(sim SOURCES random.cc sensor.cc pixel_rays.cc board.cc board_renderer.cc
                            calibration_take.cc rasterizer.cc test_scene.cc
                            performance.cc sphere_performer.cc marker_visibility.cc face_take.cc face_performer.cc
                DEPS facecap_face facecap_io facecap_calib facecap_camera facecap_util ${OpenCV_LIBS})
facecap_test(sim random_test)
facecap_test(sim calibration_take_test)
facecap_test(sim calibration_accuracy_test SLOW)
facecap_test(sim rasterizer_test)
facecap_test(sim marker_visibility_test)
facecap_test(sim face_take_test)
facecap_test(sim face_take_face_head_test)
