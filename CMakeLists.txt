cmake_minimum_required(VERSION 3.25)
project(bodies VERSION 0.1.0 LANGUAGES CXX)

option(BODIES_ENABLE_TESTS "Build the GoogleTest suites" ON)
option(BODIES_ENABLE_BENCHMARKS "Build the Google Benchmark programs in bench/" ON)
option(BODIES_WARNINGS_AS_ERRORS "Treat compiler warnings as errors (CI turns this on)" OFF)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(BodiesTargets)
include(BodiesSanitizers)

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(TBB REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCVComponents REQUIRED)
find_package(TinyGLTF REQUIRED)

if(BODIES_ENABLE_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
endif()
if(BODIES_ENABLE_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# Where tests find ../shared/ (MakeHuman assets, mocap, real depth frames). Overridable with the
# BODIES_SHARED_DIR environment variable at run time.
set(BODIES_SHARED_DIR "${CMAKE_CURRENT_SOURCE_DIR}/../shared" CACHE PATH "Folder holding the shared data")

add_subdirectory(src)
add_subdirectory(apps)
include(BodiesInstall)
if(BODIES_ENABLE_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(BODIES_ENABLE_FUZZERS)
  add_subdirectory(fuzz)
endif()
