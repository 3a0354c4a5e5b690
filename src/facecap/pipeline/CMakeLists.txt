facecap_library(
    pipeline SOURCES face_template.cc expression_solver.cc parallel_for.cc frame_set_processor
        .cc output_folder.cc result_files.cc evaluation.cc take_tracking.cc marker_solve.cc DEPS
            facecap_track facecap_recon facecap_detect facecap_render facecap_io facecap_face
                Threads::Threads nlohmann_json::nlohmann_json)
