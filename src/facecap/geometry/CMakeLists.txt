facecap_library(geometry
  SOURCES rotation.cc rigid3.cc horn_alignment.cc robust_horn_alignment.cc cauchy_weights.cc statistic_alignment.cc congruent_triangles.cc
          convex_polygon.cc feature_polygon_search.cc
  DEPS facecap_util Eigen3::Eigen)
facecap_test(geometry rotation_test DEPS ${OpenCV_LIBS})
facecap_test(geometry rigid3_test)
facecap_test(geometry horn_alignment_test)
facecap_test(geometry robust_horn_alignment_test)
facecap_test(geometry cauchy_weights_test)
facecap_test(geometry statistic_alignment_test)
facecap_test(geometry congruent_triangles_test)
facecap_test(geometry convex_polygon_test)
facecap_test(geometry feature_polygon_search_test)
