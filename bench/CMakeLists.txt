# Google Benchmark programs: each measures facecap's code side by side with a baseline in the
# same run. `make bench` runs them all.
function(facecap_benchmark name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(${name} ${name}.cc)
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  facecap_target_defaults(${name})
  set_property(GLOBAL APPEND PROPERTY FACECAP_BENCHMARKS ${name})
endfunction()

facecap_benchmark(undistort_bench DEPS facecap_camera)
facecap_benchmark(recon_bench DEPS facecap_recon_testing ${OpenCV_LIBS})
facecap_benchmark(detect_bench DEPS facecap_detect_baseline facecap_io)
facecap_benchmark(tracker_bench DEPS facecap_track_testing)
facecap_benchmark(pipeline_bench DEPS facecap_pipeline)
facecap_benchmark(solver_bench DEPS facecap_face facecap_geometry Ceres::ceres)
facecap_benchmark(expression_bench DEPS facecap_pipeline)
facecap_benchmark(simulate_bench DEPS facecap_sim)

get_property(benchmarks GLOBAL PROPERTY FACECAP_BENCHMARKS)
add_custom_target(run_benchmarks DEPENDS ${benchmarks})
foreach(benchmark ${benchmarks})
  add_custom_command(TARGET run_benchmarks POST_BUILD COMMAND ${benchmark} VERBATIM)
endforeach()
