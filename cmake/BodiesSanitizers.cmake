# Instrumented build flavours (docs/2026-12-20-fuzzing-and-sanitizers.md):
#  BODIES_ENABLE_SANITIZERS: AddressSanitizer + UndefinedBehaviorSanitizer on every target, any
#    finding aborts the program (-fno-sanitize-recover), so a test with UB fails
#    (scripts/test.sh --sanitize, build-asan/).
#  BODIES_ENABLE_FUZZERS: the same, plus the fuzz/ targets and libFuzzer's coverage feedback in
#    the parsers' sources (clang only; scripts/fuzz.sh). The tests of such a build run as in a
#    sanitizer-only one, so the CI runs both from one build (scripts/test.sh).
# A sanitizer is a property of the whole build, not of one target: every object must be
# instrumented alike (a half-instrumented program reports false positives), so these are the
# build's only directory-wide flags. Included before the targets are defined.

option(BODIES_ENABLE_SANITIZERS "Build everything with AddressSanitizer and UBSan" OFF)
option(BODIES_ENABLE_FUZZERS "Build the libFuzzer targets in fuzz/ (clang only, implies the sanitizers)" OFF)

if(BODIES_ENABLE_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(FATAL_ERROR "BODIES_ENABLE_FUZZERS needs clang (libFuzzer): configure with "
                      "-DCMAKE_CXX_COMPILER=clang++ (scripts/fuzz.sh does)")
endif()

if(BODIES_ENABLE_SANITIZERS OR BODIES_ENABLE_FUZZERS)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
