facecap_library(io SOURCES csv.cc frame_source.cc frame_sink.cc take_folder.cc take_reader.cc
                DEPS facecap_camera facecap_util ${OpenCV_LIBS})
facecap_test(io csv_test)
facecap_test(io frame_io_test)
facecap_test(io take_reader_test)
