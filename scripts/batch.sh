#!/usr/bin/env bash
# Fits many sequences, each its own job: GNU parallel on this machine, or a Slurm array
# (scripts/batch.slurm). A failed fit never stops the others; the failures are listed at the end.
#
#   scripts/batch.sh [--jobs N] [--bodies EXE] OUT SEQ... [-- FIT_OPTIONS...]
#   scripts/batch.sh --summary OUT        # list what a finished batch (or Slurm array) left
#
# Each SEQ is fitted into OUT/NAME (NAME = the folder's base name, which must be unique), its
# output in OUT/logs/NAME.log and its exit status in OUT/status/NAME. FIT_OPTIONS go to every
# `bodies fit` (e.g. -- --model makehuman:../shared/makehuman --basis macro+measure). --jobs
# defaults to the number of cores; each fit gets --threads cores/jobs unless FIT_OPTIONS set it.
# Exit status: 0 when every fit succeeded, 1 when one failed, 2 on bad usage.
set -euo pipefail

usage() { sed -n '5,6p' "$0" | sed 's/^#   /usage: /' >&2; exit 2; }

# Lists OUT/status: one line per failed sequence with the last line of its log, then a count.
summary() {
  local out=$1 failed=0 total=0 name status
  [[ -d "$out/status" ]] || { echo "batch: no $out/status: not a batch folder" >&2; exit 2; }
  for file in "$out"/status/*; do
    [[ -e "$file" ]] || continue
    name=$(basename "$file")
    status=$(cat "$file")
    total=$((total + 1))
    if [[ "$status" != 0 ]]; then
      failed=$((failed + 1))
      echo "batch: FAILED $name (exit $status): $(tail -n 1 "$out/logs/$name.log" 2>/dev/null)"
    fi
  done
  echo "batch: $((total - failed)) of $total fits succeeded in $out"
  ((failed == 0))
}

# One job: bodies fit SEQ into OUT/NAME (used by parallel below and by batch.slurm).
fit_one() {
  local bodies=$1 out=$2 seq=$3
  shift 3
  local name
  name=$(basename "$seq")
  local status=0
  "$bodies" --quiet fit "$seq" --out "$out/$name" "$@" >"$out/logs/$name.log" 2>&1 || status=$?
  echo "$status" >"$out/status/$name"
  return 0  # a failure is recorded, never stops the batch
}

if [[ "${1:-}" == --summary ]]; then
  [[ $# -eq 2 ]] || usage
  summary "$2"
  exit
fi
if [[ "${1:-}" == --fit-one ]]; then  # internal: one job
  shift
  fit_one "$@"
  exit
fi

jobs=$(nproc)
bodies=${BODIES:-bodies}
while [[ $# -gt 0 && "$1" == --* && "$1" != -- ]]; do
  case $1 in
    --jobs) jobs=$2; shift 2 ;;
    --bodies) bodies=$2; shift 2 ;;
    *) usage ;;
  esac
done
[[ $# -ge 2 ]] || usage
out=$1
shift
sequences=()
while [[ $# -gt 0 && "$1" != -- ]]; do sequences+=("$1"); shift; done
[[ "${1:-}" == -- ]] && shift
fit_options=("$@")
[[ ${#sequences[@]} -gt 0 ]] || usage
command -v parallel >/dev/null || { echo "batch: GNU parallel not found (scripts/setup.sh installs it)" >&2; exit 2; }
command -v "$bodies" >/dev/null || { echo "batch: no bodies program '$bodies' (--bodies EXE)" >&2; exit 2; }
names=$(for seq in "${sequences[@]}"; do basename "$seq"; done | sort)
if [[ -n "$(uniq -d <<<"$names")" ]]; then
  echo "batch: two sequences share a folder name: $(uniq -d <<<"$names" | tr '\n' ' ')" >&2
  exit 2
fi
if [[ " ${fit_options[*]} " != *" --threads "* ]]; then
  fit_options+=(--threads $(( $(nproc) / jobs > 0 ? $(nproc) / jobs : 1 )))
fi

mkdir -p "$out/logs" "$out/status"
rm -f "$out"/status/*
# --halt never: every job runs whatever the others do; each records its own status. --quote: the
# arguments reach the job as they are (no second round of shell splitting).
self=$(realpath "$0")
parallel --will-cite --quote --halt never --jobs "$jobs" bash "$self" --fit-one "$bodies" "$out" {} "${fit_options[@]}" \
  ::: "${sequences[@]}"
summary "$out"
