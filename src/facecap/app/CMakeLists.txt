facecap_library(app SOURCES run.cc rig_command.cc demo_command.cc detect_command.cc
                bench_command.cc face_command.cc simulate_command.cc calibrate_command.cc
                track_command.cc solve_command.cc evaluate_command.cc
                evaluate_reconstruction_command.cc
                DEPS facecap_pipeline facecap_recon_io facecap_sim facecap_calib facecap_camera facecap_face
                     facecap_detect facecap_detect_baseline facecap_io CLI11::CLI11
                     nlohmann_json::nlohmann_json)
target_compile_definitions(facecap_app PRIVATE FACECAP_VERSION="${PROJECT_VERSION}")

add_executable(facecap main.cc)
target_link_libraries(facecap PRIVATE facecap_app)
facecap_target_defaults(facecap)
set_target_properties(facecap PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

facecap_test(app cli_test)
facecap_test(app detect_command_test)
facecap_test(app detect_accuracy_test)
