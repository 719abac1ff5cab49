# report.html (report_page.h). Its 3D view is viewer/viewer.js bundled with three.js by esbuild
# (npm packages in the repository's package.json, installed by `npm ci`: scripts/setup.sh) into a
# generated C++ source, so that the program carries it and the page works offline. Without node
# or the npm packages the configure stops here with what to run: a report without its 3D view
# would be a silent loss of the feature.
find_program(BODIES_NODE node)
set(BODIES_NODE_MODULES "${PROJECT_SOURCE_DIR}/node_modules")
if(NOT BODIES_NODE)
  message(FATAL_ERROR "node (Node.js) not found: report.html's 3D view is bundled from npm "
                      "packages at build time. Run scripts/setup.sh --no-build (it installs "
                      "nodejs and runs `npm ci`), or install Node.js >= 18 and run `npm ci` in "
                      "${PROJECT_SOURCE_DIR}.")
endif()
foreach(package three esbuild playwright-core gltf-validator)
  if(NOT EXISTS "${BODIES_NODE_MODULES}/${package}/package.json")
    message(FATAL_ERROR "npm package '${package}' not installed in ${BODIES_NODE_MODULES}: run "
                        "`npm ci` in ${PROJECT_SOURCE_DIR} (scripts/setup.sh does).")
  endif()
endforeach()

set(viewer_cc "${CMAKE_CURRENT_BINARY_DIR}/viewer_script.cc")
set(viewer_js "${CMAKE_CURRENT_BINARY_DIR}/viewer_bundle.js")
add_custom_command(
  OUTPUT "${viewer_cc}" "${viewer_js}"
  COMMAND "${BODIES_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/viewer/build_viewer.mjs"
          "${CMAKE_CURRENT_SOURCE_DIR}/viewer/viewer.js" "${viewer_cc}" "${viewer_js}"
  DEPENDS viewer/viewer.js viewer/build_viewer.mjs "${PROJECT_SOURCE_DIR}/package-lock.json"
  COMMENT "Bundling report.html's three.js viewer"
  VERBATIM)

bodies_library(report
  SOURCES
    base64.cc
    markup.cc
    report_page.cc
    svg_plot.cc
    "${viewer_cc}"
  DEPS bodies::pipeline
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
if(CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  # clang (the sanitizer build) evaluates the constexpr chunk table within 2^20 steps by default;
  # measuring the 660 KB bundle's string literals takes a few million.
  set_source_files_properties("${viewer_cc}" PROPERTIES COMPILE_OPTIONS -fconstexpr-steps=16777216)
endif()

bodies_test(report_test
  SOURCES
    base64_test.cc
    report_page_test.cc
    svg_plot_test.cc
  DEPS bodies::report nlohmann_json::nlohmann_json)

# The page in a real browser and the glb in the Khronos validator, on a fit made by the fixture
# (the program, so these run after the build of apps/bodies). The browser test skips (77) when
# chromium is missing; scripts/setup.sh installs it and the npm packages.
if(BODIES_ENABLE_TESTS)
  set(fixture_dir "${CMAKE_CURRENT_BINARY_DIR}/browser_test")
  add_test(NAME report_fixture_fit
           COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/make_test_result.sh" $<TARGET_FILE:bodies>
                   "${fixture_dir}" "${BODIES_SHARED_DIR}")
  set_tests_properties(report_fixture_fit PROPERTIES FIXTURES_SETUP report_result TIMEOUT 300)
  add_test(NAME report_browser_test
           COMMAND "${BODIES_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.mjs"
                   "${fixture_dir}/result" "${fixture_dir}/sequence" --screenshots
                   "${fixture_dir}/screenshots")
  set_tests_properties(report_browser_test PROPERTIES FIXTURES_REQUIRED report_result
                                                      SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_test(NAME report_browser_test_na
           COMMAND "${BODIES_NODE}" "${CMAKE_CURRENT_SOURCE_DIR}/report_browser_test.mjs"
                   "${fixture_dir}/upper_result" "${fixture_dir}/upper_sequence" --expect-na)
  set_tests_properties(report_browser_test_na PROPERTIES FIXTURES_REQUIRED report_result
                                                         SKIP_RETURN_CODE 77 TIMEOUT 300)
  add_test(NAME gltf_validator_test
           COMMAND "${BODIES_NODE}" "${PROJECT_SOURCE_DIR}/src/model/gltf_validator_test.mjs"
                   "${fixture_dir}/result/body.glb" --textured "${fixture_dir}/default.glb"
                   "${fixture_dir}/makehuman.glb" --optional)
  set_tests_properties(gltf_validator_test PROPERTIES FIXTURES_REQUIRED report_result TIMEOUT 300)
endif()
