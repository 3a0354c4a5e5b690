# The default rig is compiled in (DefaultFaceRigText) so that the default face model loads
# wherever the facecap program runs; editing the YAML re-runs this step.
set(FACECAP_DEFAULT_RIG ${PROJECT_SOURCE_DIR}/data/faces/default/rig.yaml)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${FACECAP_DEFAULT_RIG})
file(READ ${FACECAP_DEFAULT_RIG} FACECAP_DEFAULT_RIG_TEXT)
configure_file(default_rig_text.cc.in ${CMAKE_CURRENT_BINARY_DIR}/default_rig_text.cc @ONLY)

facecap_library(face SOURCES mesh.cc default_head.cc muscle_rig.cc marker_layout.cc yaml_fields.cc
                face_rig_io.cc face_model.cc deformation.cc expressions.cc
                bounded_least_squares.cc muscle_solver.cc eye_status.cc
                ${CMAKE_CURRENT_BINARY_DIR}/default_rig_text.cc
                DEPS facecap_geometry facecap_util Eigen3::Eigen ${OpenCV_LIBS})
facecap_test(face mesh_test)
facecap_test(face deformation_test)
facecap_test(face face_rig_io_test)
facecap_test(face bounded_least_squares_test DEPS Ceres::ceres)
facecap_test(face muscle_solver_test)
facecap_test(face eye_status_test)
