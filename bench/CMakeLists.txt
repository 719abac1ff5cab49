# Google Benchmark programs. Speed is measured here, never in tests.
function(bodies_benchmark name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} benchmark::benchmark)
  target_compile_definitions(${name} PRIVATE BODIES_DEFAULT_SHARED_DIR="${BODIES_SHARED_DIR}")
  bodies_set_warnings(${name})
endfunction()

bodies_benchmark(skinning_bench SOURCES skinning_bench.cc DEPS bodies::model)
bodies_benchmark(solve_bench SOURCES solve_bench.cc DEPS bodies::energy)
bodies_benchmark(shape_solver_bench SOURCES shape_solver_bench.cc DEPS bodies::solve)
# test_scenes.cc: the analytic Kinect-like scenes the vision tests use (not in the library).
bodies_benchmark(vision_bench SOURCES vision_bench.cc ../src/vision/test_scenes.cc DEPS bodies::vision)
bodies_benchmark(render_bench SOURCES render_bench.cc DEPS bodies::sim OpenCV::imgcodecs)
bodies_benchmark(track_bench SOURCES track_bench.cc DEPS bodies::pipeline)
bodies_benchmark(modeler_bench SOURCES modeler_bench.cc DEPS bodies::pipeline)
