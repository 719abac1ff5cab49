#!/usr/bin/env bash
# The test command (README, .ci/run): installs what is missing, checks formatting, then
#   1. builds Release with warnings as errors in build/ and runs every test;
#   2. builds with AddressSanitizer + UBSan (clang, build-asan/, with the fuzz targets) and runs
#      the tests again but the long ones listed in tests/sanitizer_skip.txt, any finding failing
#      the test (docs/2026-12-20-fuzzing-and-sanitizers.md);
#   3. runs each fuzz target of that build for a few seconds (scripts/fuzz.sh).
# One stage alone: scripts/test.sh --release | --sanitize | --fuzz. Tests that need ../shared/
# skip with a message when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

stages=(release sanitize fuzz)
case "${1:-}" in
  "") ;;
  --release | --sanitize | --fuzz) stages=("${1#--}") ;;
  *)
    echo "usage: scripts/test.sh [--release | --sanitize | --fuzz]" >&2
    exit 2
    ;;
esac

scripts/setup.sh --no-build

echo "== format check (clang-format) =="
git ls-files '*.h' '*.cc' | xargs clang-format --dry-run --Werror

for stage in "${stages[@]}"; do
  case "$stage" in
    release)
      echo "== build (Release) =="
      cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBODIES_ENABLE_TESTS=ON \
        -DBODIES_ENABLE_BENCHMARKS=ON -DBODIES_WARNINGS_AS_ERRORS=ON
      cmake --build build -j"$(nproc)"
      echo "== tests =="
      ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 300
      ;;
    sanitize)
      echo "== build (ASan + UBSan, build-asan) =="
      source scripts/sanitized_build.sh
      configure_sanitized_build build-asan
      cmake --build build-asan -j"$(nproc)"
      echo "== tests (ASan + UBSan), without the long ones of tests/sanitizer_skip.txt =="
      # Every listed name must still be a test (a renamed one would run here unnoticed).
      mapfile -t skipped < <(grep -v '^#' tests/sanitizer_skip.txt | cut -d' ' -f1)
      known=$(ctest --test-dir build-asan -N | sed -n 's/^ *Test *#[0-9]*: \([^ ]*\).*/\1/p')
      for name in "${skipped[@]}"; do
        if ! grep -qxF -- "$name" <<< "$known"; then
          echo "tests/sanitizer_skip.txt: '$name' is not a test of this build" >&2
          exit 1
        fi
      done
      skip_regex="^($(printf '%s\n' "${skipped[@]}" | sed 's/[.]/[.]/g' | paste -sd'|'))( |$)"
      ASAN_OPTIONS=detect_leaks=1:strict_string_checks=1:check_initialization_order=1 \
        UBSAN_OPTIONS=print_stacktrace=1 \
        ctest --test-dir build-asan --output-on-failure -j"$(nproc)" --timeout 300 \
        -E "$skip_regex"
      ;;
    fuzz)
      # The sanitizer build holds the fuzz targets too: only a --fuzz run alone builds build-fuzz.
      echo "== fuzz smoke run =="
      if [[ " ${stages[*]} " == *" sanitize "* ]]; then
        BODIES_FUZZ_BUILD=build-asan scripts/fuzz.sh 5
      else
        scripts/fuzz.sh 5
      fi
      ;;
  esac
done
