# Helpers so that every target gets the same warnings and test registration without global flags.

# Precompiled headers: Eigen, gtest and nlohmann/json cost about 1.5-2 s of parsing each, in
# nearly every source, on a CI that compiles the project twice (docs/2026-12-20-fuzzing-and-
# sanitizers.md, "CI time"). The libraries each get their own; the tests share one.
option(BODIES_PRECOMPILE_HEADERS "Precompile the heavy third-party headers" ON)
set(BODIES_PCH_HEADERS <algorithm> <cmath> <memory> <span> <string> <vector> <Eigen/Core>
                       <Eigen/Geometry>)

function(bodies_set_warnings target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -Wpedantic -Wshadow -Wnon-virtual-dtor
                                           -Wold-style-cast -Wcast-align -Woverloaded-virtual)
  if(BODIES_WARNINGS_AS_ERRORS)
    target_compile_options(${target} PRIVATE -Werror)
  endif()
endfunction()

# bodies_library(NAME SOURCES ... DEPS ...): a static library bodies_NAME with alias bodies::NAME,
# the same name it has when installed (BodiesInstall.cmake): src/NAME/*.h go to
# include/bodies/NAME/, so `#include "NAME/x.h"` reads alike in the tree and in a consumer.
function(bodies_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(bodies_${name} STATIC ${ARG_SOURCES})
  add_library(bodies::${name} ALIAS bodies_${name})
  set_target_properties(bodies_${name} PROPERTIES EXPORT_NAME ${name})
  target_include_directories(bodies_${name} PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/src>
                                                   $<INSTALL_INTERFACE:include/bodies>)
  set_property(GLOBAL APPEND PROPERTY BODIES_LIBRARIES ${name})
  target_link_libraries(bodies_${name} PUBLIC ${ARG_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  bodies_set_warnings(bodies_${name})
  if(BODIES_PRECOMPILE_HEADERS)
    target_precompile_headers(bodies_${name} PRIVATE ${BODIES_PCH_HEADERS})
  endif()
endfunction()

# bodies_test(NAME SOURCES ... DEPS ...): a GoogleTest executable registered with CTest.
function(bodies_test name)
  if(NOT BODIES_ENABLE_TESTS)
    return()
  endif()
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} bodies::testing GTest::gtest GTest::gtest_main)
  bodies_set_warnings(${name})
  if(BODIES_PRECOMPILE_HEADERS)
    # One header for every test: compiled once, in the tests' own flags.
    if(NOT TARGET bodies_test_pch)
      add_library(bodies_test_pch OBJECT ${PROJECT_SOURCE_DIR}/cmake/pch_host.cc)
      target_link_libraries(bodies_test_pch PRIVATE Eigen3::Eigen GTest::gtest
                                                    nlohmann_json::nlohmann_json)
      bodies_set_warnings(bodies_test_pch)
      target_precompile_headers(bodies_test_pch PRIVATE <gtest/gtest.h> <nlohmann/json.hpp>
                                <filesystem> ${BODIES_PCH_HEADERS})
    endif()
    target_precompile_headers(${name} REUSE_FROM bodies_test_pch)
  endif()
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "BODIES_SHARED_DIR=${BODIES_SHARED_DIR}")
endfunction()
