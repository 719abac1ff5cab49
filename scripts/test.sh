#!/usr/bin/env bash
# The test command (README, .ci/run): installs what is missing, checks formatting, builds Release
# with warnings as errors, and runs every test. Tests that need ../shared/ skip with a message
# when it is missing.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/setup.sh --no-build

echo "== format check (clang-format) =="
git ls-files '*.h' '*.cc' | xargs clang-format --dry-run --Werror

echo "== build =="
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DBODIES_ENABLE_TESTS=ON \
  -DBODIES_ENABLE_BENCHMARKS=ON -DBODIES_WARNINGS_AS_ERRORS=ON
cmake --build build -j"$(nproc)"

echo "== tests =="
ctest --test-dir build --output-on-failure -j"$(nproc)" --timeout 300
