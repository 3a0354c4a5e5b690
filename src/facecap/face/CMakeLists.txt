facecap_library(face
  SOURCES bounded_least_squares.cc muscle_solver.cc eye_status.cc
  DEPS facecap_geometry Eigen3::Eigen)
facecap_test(face bounded_least_squares_test DEPS Ceres::ceres)
facecap_test(face muscle_solver_test)
facecap_test(face eye_status_test)
