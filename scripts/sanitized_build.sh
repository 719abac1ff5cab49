# Sourced by scripts/test.sh and scripts/fuzz.sh: configures the clang ASan + UBSan build with the
# fuzz targets in folder $1, the same way for both, so that the test script's sanitizer build
# (build-asan/) also serves its fuzz smoke run. -O2 without NDEBUG: asserts stay on and the heavy
# fits stay within the CI budget (docs/2026-12-20-fuzzing-and-sanitizers.md). Benchmarks are not
# built (speed is not measured here); warnings as errors are the Release build's job.
configure_sanitized_build() {
  cmake -S . -B "$1" -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=RelWithDebInfo \
    "-DCMAKE_CXX_FLAGS_RELWITHDEBINFO=-O2 -gline-tables-only" -DBODIES_ENABLE_SANITIZERS=ON \
    -DBODIES_ENABLE_FUZZERS=ON -DBODIES_ENABLE_TESTS=ON -DBODIES_ENABLE_BENCHMARKS=OFF > /dev/null
}
