# Helpers so that every target gets the same warnings and test registration without global flags.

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
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "BODIES_SHARED_DIR=${BODIES_SHARED_DIR}")
endfunction()
