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
# Not a Google Benchmark: tracks the real depth frames of ../shared/realdepth and writes overlays.
add_executable(realdepth_eval realdepth_eval.cc)
target_link_libraries(realdepth_eval PRIVATE bodies::pipeline)
target_compile_definitions(realdepth_eval PRIVATE BODIES_DEFAULT_SHARED_DIR="${BODIES_SHARED_DIR}")
bodies_set_warnings(realdepth_eval)

# Not a Google Benchmark: the paper's Table 2 (tracking time per stage) and Fig. 13 ablation.
add_executable(track_table2 track_table2.cc)
target_link_libraries(track_table2 PRIVATE bodies::pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(track_table2 PRIVATE BODIES_DEFAULT_SHARED_DIR="${BODIES_SHARED_DIR}")
bodies_set_warnings(track_table2)

# Not a Google Benchmark: the measurement bias of each modelling term at near-true poses.
add_executable(shape_bias shape_bias.cc)
target_link_libraries(shape_bias PRIVATE bodies::pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
bodies_set_warnings(shape_bias)

# Not a Google Benchmark: the measurement error of the best in-basis fit to a bumped subject.
add_executable(basis_floor basis_floor.cc)
target_link_libraries(basis_floor PRIVATE bodies::pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
bodies_set_warnings(basis_floor)

# Not a Google Benchmark: where the sensor puts a body's outline against the true one (the
# calibration of TrackerOptions::outline_edge_bleed_px).
add_executable(edge_response edge_response.cc)
target_link_libraries(edge_response PRIVATE bodies::pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
bodies_set_warnings(edge_response)

# Not a Google Benchmark: scores the true and the fitted pose of chosen frames, and tracks from
# each (why a depth-only frame was lost).
add_executable(track_probe track_probe.cc)
target_link_libraries(track_probe PRIVATE bodies::pipeline CLI11::CLI11 nlohmann_json::nlohmann_json)
bodies_set_warnings(track_probe)

# Not a Google Benchmark: which region the seedless start takes for the person, and why.
add_executable(person_probe person_probe.cc)
target_link_libraries(person_probe PRIVATE bodies::pipeline OpenCV::imgcodecs)
bodies_set_warnings(person_probe)
