#!/usr/bin/env bash
# scripts/fuzz.sh SECONDS [TARGET...]: builds the libFuzzer targets of fuzz/ in build-fuzz/ (or
# $BODIES_FUZZ_BUILD; clang, ASan + UBSan, scripts/sanitized_build.sh) and runs each (default: all) for SECONDS, starting from the
# seeds fuzz_seeds writes and growing BUILD/fuzz/corpus/TARGET/. Prints the executions per
# target; a crash, hang (> 10 s per input), leak or OOM (> 2 GB) fails the script and leaves the
# input in BUILD/fuzz/artifacts/TARGET/ (rerun it with BUILD/fuzz/fuzz_TARGET FILE).
# The test script runs this for a few seconds per target (the CI smoke run).
set -euo pipefail
cd "$(dirname "$0")/.."
seconds=${1:?usage: scripts/fuzz.sh SECONDS [TARGET...]}
shift

build=${BODIES_FUZZ_BUILD:-build-fuzz}
source scripts/sanitized_build.sh
configure_sanitized_build "$build"
cmake --build "$build" -j"$(nproc)" --target fuzzers

dir=$build/fuzz
rm -rf "$dir/seeds"
"$dir/fuzz_seeds" "$dir/seeds"
targets=("$@")
if ((${#targets[@]} == 0)); then
  for exe in "$dir"/fuzz_*; do
    name=${exe##*/fuzz_}
    [ "$name" = seeds ] || targets+=("$name")
  done
fi

failed=()
printf '%-12s %12s %10s %8s %8s\n' target executions exec/s rss_mb corpus
for t in "${targets[@]}"; do
  mkdir -p "$dir/corpus/$t" "$dir/artifacts/$t" "$dir/seeds/$t"
  log="$dir/artifacts/$t/last.log"
  if ! "$dir/fuzz_$t" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 \
    -print_final_stats=1 -artifact_prefix="$dir/artifacts/$t/" "$dir/corpus/$t" \
    "$dir/seeds/$t" < /dev/null > "$log" 2>&1; then
    failed+=("$t")
  fi
  stat() { sed -n "s/^stat::$1: *//p" "$log" | tail -1; }
  printf '%-12s %12s %10s %8s %8s\n' "$t" "$(stat number_of_executed_units)" \
    "$(stat average_exec_per_sec)" "$(stat peak_rss_mb)" "$(find "$dir/corpus/$t" -type f | wc -l)"
done
if ((${#failed[@]})); then
  for t in "${failed[@]}"; do
    echo "== fuzz_$t failed (log $dir/artifacts/$t/last.log) =="
    grep -E "ERROR|SUMMARY|runtime error|internal error|terminate|Test unit written" \
      "$dir/artifacts/$t/last.log" | head -20
  done
  exit 1
fi
