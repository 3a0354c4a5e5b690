facecap_library(recon SOURCES correspondence.cc reconstruction.cc DEPS facecap_camera)
# Synthetic frames with known correspondences for the tests and the benchmark.
facecap_library(recon_testing SOURCES face_points_scene.cc DEPS facecap_recon)
facecap_test(recon correspondence_test DEPS facecap_recon_testing)
facecap_test(recon reconstruction_test DEPS facecap_recon_testing)
