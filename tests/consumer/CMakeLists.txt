# A program outside the bodies tree that uses the installed package, as a user's project would:
#   cmake -S tests/consumer -B BUILD -DCMAKE_PREFIX_PATH=PREFIX && cmake --build BUILD
cmake_minimum_required(VERSION 3.25)
project(bodies_consumer LANGUAGES CXX)

find_package(bodies 0.1 CONFIG REQUIRED)

add_executable(bodies_consumer main.cc)
target_compile_features(bodies_consumer PRIVATE cxx_std_20)
target_link_libraries(bodies_consumer PRIVATE bodies::measure)
target_compile_definitions(bodies_consumer PRIVATE BODIES_PACKAGE_VERSION="${bodies_VERSION}")
