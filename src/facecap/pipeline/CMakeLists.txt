facecap_library(pipeline
  SOURCES expression_solver.cc parallel_for.cc frame_set_processor.cc
          output_folder.cc result_files.cc evaluation.cc take_tracking.cc marker_solve.cc
          standard_take.cc pipeline_speed.cc head_pose_refinement.cc weak_pair_markers.cc
          fitted_face_acquisition.cc hidden_marker_placement.cc
  DEPS facecap_track facecap_sim facecap_recon facecap_recon_io facecap_detect facecap_render facecap_io
       facecap_face Threads::Threads nlohmann_json::nlohmann_json)
facecap_test(pipeline track_command_test USES_BROWSER USES_GL)
facecap_test(pipeline bad_input_test USES_GL)
facecap_test(pipeline head_pose_refinement_test)
facecap_test(pipeline expression_solver_test)
facecap_test(pipeline weak_pair_markers_test)
facecap_test(pipeline output_folder_test)
facecap_test(pipeline parallel_for_test)
facecap_test(pipeline fitted_face_acquisition_test)
facecap_test(pipeline hidden_marker_placement_test)
facecap_test(pipeline evaluation_test)
facecap_test(pipeline face_marker_detection_test DEPS facecap_detect_reference)
facecap_test(pipeline simulated_take_accuracy_test SLOW)
