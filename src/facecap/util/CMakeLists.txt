facecap_library(util SOURCES error.cc atomic_file.cc progress.cc)
facecap_test(util atomic_file_test)
facecap_test(util progress_test)
