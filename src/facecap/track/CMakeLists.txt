facecap_library(track
  SOURCES motion_model.cc marker_template.cc assignment.cc point_registration.cc
          initial_labelling.cc lost_marker_groups.cc tracker.cc gap_filling.cc tracking_output.cc
          face_template.cc feature_order.cc mouth_winding.cc
  DEPS facecap_geometry facecap_face facecap_io)
# Scripted synthetic takes with ground truth for the tests and the benchmark.
facecap_library(track_testing SOURCES synthetic_take.cc DEPS facecap_track)
facecap_test(track motion_model_test)
facecap_test(track marker_template_test DEPS facecap_track_testing)
facecap_test(track assignment_test)
facecap_test(track lost_marker_groups_test)
facecap_test(track feature_order_test)
facecap_test(track mouth_winding_test)
facecap_test(track initial_labelling_test DEPS facecap_track_testing)
facecap_test(track tracker_recovery_test DEPS facecap_track_testing)
facecap_test(track tracker_test DEPS facecap_track_testing)
facecap_test(track gap_filling_test DEPS facecap_track_testing)
facecap_test(track tracking_output_test DEPS facecap_track_testing)
facecap_test(track tracker_reconstruction_test DEPS facecap_track_testing facecap_recon)
