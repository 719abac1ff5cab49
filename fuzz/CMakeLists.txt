# libFuzzer targets, one per parser (docs/2026-12-20-fuzzing-and-sanitizers.md; scripts/fuzz.sh
# builds and runs them). Configured with BODIES_ENABLE_FUZZERS (clang only), which instruments
# the whole build (cmake/BodiesSanitizers.cmake).

# Coverage feedback only where the parsers are: the tests of the same build then run the fits'
# hot loops (skinning, solvers, rendering) without the per-comparison callbacks of
# -fsanitize=fuzzer-no-link. clang refuses a precompiled header built without that flag, so
# these sources parse their headers themselves.
set(BODIES_FUZZ_COVERED
  core error.cc json_file.cc text_scan.cc camera.cc
  io bvh_reader.cc importers.cc landmarks_file.cc pcd.cc ply.cc realdepth.cc sequence.cc skeleton_files.cc
  model obj_reader.cc target_file.cc makehuman.cc
  energy pose_prior.cc
  pipeline fit_settings.cc evaluation.cc session.cc)
foreach(item IN LISTS BODIES_FUZZ_COVERED)
  if(item MATCHES "\\.cc$")
    set_source_files_properties(${PROJECT_SOURCE_DIR}/src/${module}/${item}
                                DIRECTORY ${PROJECT_SOURCE_DIR}/src/${module}
                                PROPERTIES COMPILE_OPTIONS -fsanitize=fuzzer-no-link
                                           SKIP_PRECOMPILE_HEADERS ON)
  else()
    set(module ${item})
  endif()
endforeach()

set(BODIES_FUZZ_TARGETS)

# bodies_fuzzer(NAME DEPS ...): fuzz_NAME from fuzz_NAME.cc.
function(bodies_fuzzer name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  add_executable(fuzz_${name} fuzz_${name}.cc)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${ARG_DEPS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  bodies_set_warnings(fuzz_${name})
  set(BODIES_FUZZ_TARGETS ${BODIES_FUZZ_TARGETS} fuzz_${name} PARENT_SCOPE)
endfunction()

bodies_fuzzer(sequence DEPS bodies::io OpenCV::imgcodecs)
bodies_fuzzer(landmarks DEPS bodies::io)
bodies_fuzzer(skeleton DEPS bodies::io)
bodies_fuzzer(fit_config DEPS bodies::pipeline nlohmann_json::nlohmann_json)
bodies_fuzzer(bvh DEPS bodies::io)
bodies_fuzzer(obj DEPS bodies::model)
bodies_fuzzer(pcd DEPS bodies::io)
bodies_fuzzer(ply DEPS bodies::io)
bodies_fuzzer(tum DEPS bodies::io OpenCV::imgcodecs)
bodies_fuzzer(target DEPS bodies::model)
bodies_fuzzer(mhskel DEPS bodies::model)
bodies_fuzzer(mhweights DEPS bodies::model)
bodies_fuzzer(image DEPS bodies::io OpenCV::imgcodecs)
bodies_fuzzer(eval DEPS bodies::pipeline nlohmann_json::nlohmann_json)
bodies_fuzzer(pose_prior DEPS bodies::energy)

add_executable(fuzz_seeds write_seeds.cc)
target_include_directories(fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(fuzz_seeds PRIVATE bodies::pipeline OpenCV::imgcodecs nlohmann_json::nlohmann_json)
bodies_set_warnings(fuzz_seeds)

# `cmake --build build-fuzz --target fuzzers` builds every target and the seed writer.
add_custom_target(fuzzers DEPENDS ${BODIES_FUZZ_TARGETS} fuzz_seeds)
