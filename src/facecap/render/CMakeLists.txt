find_package(OpenGL REQUIRED COMPONENTS EGL)
find_library(GLES3_LIBRARY NAMES GLESv2 REQUIRED)
facecap_library(render SOURCES headless_gl.cc mesh_renderer.cc face_video.cc
                DEPS facecap_camera ${OpenCV_LIBS} OpenGL::EGL ${GLES3_LIBRARY})
facecap_test(render mesh_renderer_test USES_GL)
facecap_test(render face_video_test)
