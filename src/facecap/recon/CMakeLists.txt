facecap_library(recon SOURCES correspondence.cc reconstruction.cc DEPS facecap_camera)
# The take-level side of reconstruction: its debug tables (points3d.csv, detections.csv) and
# its evaluation against a simulated take's truth; needs the detector and the take reader.
facecap_library(recon_io SOURCES reconstruction_csv.cc reconstruction_evaluation.cc
                DEPS facecap_recon facecap_detect facecap_io)
# Synthetic frames with known correspondences for the tests and the benchmark.
facecap_library(recon_testing SOURCES face_points_scene.cc DEPS facecap_recon)
facecap_test(recon correspondence_test DEPS facecap_recon_testing)
facecap_test(recon reconstruction_test DEPS facecap_recon_testing)
facecap_test(recon reconstruction_csv_test DEPS facecap_recon_io facecap_recon_testing)
facecap_test(recon reconstruction_evaluation_test DEPS facecap_recon_io facecap_recon_testing)
