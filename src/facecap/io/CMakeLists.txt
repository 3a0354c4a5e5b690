facecap_library(io SOURCES csv.cc frame_source.cc frame_sink.cc matroska_uids.cc take_folder.cc take_reader.cc
                marker_trajectories.cc c3d.cc trc.cc animated_glb.cc
                DEPS facecap_camera facecap_util ${OpenCV_LIBS} TinyGLTF::TinyGLTF)
facecap_test(io csv_test)
facecap_test(io frame_io_test)
facecap_test(io take_reader_test)
facecap_test(io c3d_test)
facecap_test(io trc_test)
facecap_test(io animated_glb_test)
