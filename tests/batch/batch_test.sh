#!/usr/bin/env bash
# ctest batch_script_test: scripts/batch.sh (GNU parallel) on three tiny simulated sequences, the
# middle one broken on purpose (its depth frames removed). The two good fits must be written, the
# bad one listed as failed, and the batch must exit 1 without stopping at the failure. Then the
# same three as the tasks of a Slurm array (scripts/batch.slurm, run here without Slurm).
# Usage: batch_test.sh BODIES WORK_PARENT
set -euo pipefail
bodies=$1
root=$(cd "$(dirname "$0")/../.." && pwd)
work=$(mktemp -d "$2/batch_script_test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "batch_script_test: $*" >&2; exit 1; }
command -v parallel >/dev/null || fail "GNU parallel not installed (scripts/setup.sh installs it)"

mkdir -p "$work/seq"
for name in good_a bad_b good_c; do
  "$bodies" --quiet simulate --frames 4 --no-rgb --seed "${#name}" --out "$work/seq/$name" >/dev/null
done
[[ -d "$work/seq/bad_b/depth" ]] || fail "simulate wrote no depth/ folder: $(ls "$work/seq/bad_b")"
rm -rf "$work/seq/bad_b/depth"

status=0
start=$(date +%s.%N)
"$root/scripts/batch.sh" --jobs 3 --bodies "$bodies" "$work/out" \
  "$work/seq/good_a" "$work/seq/bad_b" "$work/seq/good_c" -- --frames 4 >"$work/batch.txt" 2>&1 \
  || status=$?
end=$(date +%s.%N)
cat "$work/batch.txt"
[[ $status -eq 1 ]] || fail "batch exit status $status, expected 1 (one fit failed)"
for name in good_a good_c; do
  [[ -f "$work/out/$name/result.json" ]] || fail "no $name/result.json"
  [[ "$(cat "$work/out/status/$name")" == 0 ]] || fail "$name status $(cat "$work/out/status/$name")"
done
[[ ! -e "$work/out/bad_b/result.json" ]] || fail "the bad sequence has a result"
grep -q "^batch: FAILED bad_b (exit 2): bodies: " "$work/batch.txt" || fail "bad_b not listed"
grep -q "^batch: 2 of 3 fits succeeded" "$work/batch.txt" || fail "no count line"
[[ "$(grep -c FAILED "$work/batch.txt")" == 1 ]] || fail "more than one failure listed"
# --summary lists the same afterwards (the Slurm path's last step).
summary_status=0
"$root/scripts/batch.sh" --summary "$work/out" >"$work/summary.txt" || summary_status=$?
if [[ $summary_status -ne 1 ]] || ! grep -q "FAILED bad_b" "$work/summary.txt"; then
  fail "--summary exit $summary_status: $(cat "$work/summary.txt")"
fi
# The Slurm array script, run as Slurm would run each task (SLURM_ARRAY_TASK_ID 1..3).
printf '%s\n' "$work/seq/good_a" "$work/seq/bad_b" "$work/seq/good_c" >"$work/list.txt"
for task in 1 2 3; do
  task_status=0
  (cd "$work" && SLURM_ARRAY_TASK_ID=$task SLURM_SUBMIT_DIR=$root BODIES=$bodies \
    bash "$root/scripts/batch.slurm" "$work/list.txt" "$work/slurm_out" --frames 4) || task_status=$?
  expected=0
  [[ $task == 2 ]] && expected=2
  [[ $task_status == "$expected" ]] || fail "batch.slurm task $task exit $task_status, expected $expected"
done
summary_status=0
"$root/scripts/batch.sh" --summary "$work/slurm_out" >"$work/slurm_summary.txt" || summary_status=$?
if [[ $summary_status -ne 1 ]] || ! grep -q "FAILED bad_b" "$work/slurm_summary.txt" \
   || ! grep -q "2 of 3 fits succeeded" "$work/slurm_summary.txt"; then
  fail "batch.slurm --summary exit $summary_status: $(cat "$work/slurm_summary.txt")"
fi
echo "batch_script_test: ok, batch of 3 in $(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.1f", b - a }') s"
