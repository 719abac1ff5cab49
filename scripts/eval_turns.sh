#!/usr/bin/env bash
# Depth-only tracking through many scanning turns: simulates the `turn` motion with several
# seeds (each seed draws its own subject, arm raises and sensor noise) for the embedded default
# model and the MakeHuman model, tracks each with `bodies fit --track-only --no-landmarks` (the
# true shape held fixed), and prints per sequence the mean joint error and the lost frames (mean
# error of the 15 joints above 5 cm) with their runs, then the totals. The side views, where one
# arm hides behind the body and the other points at the camera, are where depth-only tracking
# loses frames; two seeds (eval_tracking.sh) are too few to tell a fix from luck.
#
#   scripts/eval_turns.sh                            # neutral prior
#   PRIOR=1 WORK=/tmp/turns scripts/eval_turns.sh    # a prior trained on ../shared/mocap/cmu
#
# Environment: BODIES (default build/apps/bodies/bodies), BODIES_SHARED_DIR (default ../shared),
# DEFAULT_SEEDS ("3 5 7 11 13 17 19 23"), MAKEHUMAN_SEEDS ("3 5 7 11"; skipped without
# ../shared/makehuman), FRAMES (300), LANES (parallel fits, 2), CONFIG (a `fit --config` file),
# PRIOR (non-empty: train and use the CMU prior), WORK (kept folder; sequences are simulated
# once and reused; default a temporary folder, removed at the end).
set -euo pipefail
cd "$(dirname "$0")/.."

BODIES=${BODIES:-build/apps/bodies/bodies}
SHARED=${BODIES_SHARED_DIR:-../shared}
DEFAULT_SEEDS=${DEFAULT_SEEDS:-3 5 7 11 13 17 19 23}
MAKEHUMAN_SEEDS=${MAKEHUMAN_SEEDS:-3 5 7 11}
FRAMES=${FRAMES:-300}
LANES=${LANES:-2}
BODIES=$(realpath "$BODIES" 2>/dev/null || echo "$BODIES")

[ -x "$BODIES" ] || { echo "eval_turns: $BODIES: not built (cmake --build build --target bodies)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "eval_turns: python3 is needed to read the JSON" >&2; exit 2; }
if [ -n "${PRIOR:-}" ] && [ ! -d "$SHARED/mocap/cmu" ]; then
  echo "eval_turns: PRIOR set but $SHARED/mocap/cmu is missing" >&2
  exit 2
fi
if [ -n "${WORK:-}" ]; then
  mkdir -p "$WORK"
else
  WORK=$(mktemp -d -t bodies_eval_turns.XXXXXX)
  trap 'rm -rf "$WORK"' EXIT
fi
WORK=$(realpath "$WORK")
fit_flags=(--track-only --no-landmarks --threads 1)
[ -n "${CONFIG:-}" ] && fit_flags+=(--config "$(realpath "$CONFIG")")
tag=${PRIOR:+prior}
tag=${tag:-neutral}

# "model spec seed" per sequence
jobs=()
for seed in $DEFAULT_SEEDS; do jobs+=("default default $seed"); done
if [ -d "$SHARED/makehuman" ]; then
  for seed in $MAKEHUMAN_SEEDS; do jobs+=("makehuman makehuman:$(realpath "$SHARED/makehuman") $seed"); done
else
  echo "eval_turns: $SHARED/makehuman missing: the MakeHuman turns are skipped" >&2
fi
if [ -n "${PRIOR:-}" ]; then
  for model in default makehuman; do
    [ "$model" = makehuman ] && [ ! -d "$SHARED/makehuman" ] && continue
    spec=default
    [ "$model" = makehuman ] && spec="makehuman:$(realpath "$SHARED/makehuman")"
    [ -f "$WORK/$model-prior.json" ] ||
      "$BODIES" train-prior --bvh "$SHARED/mocap/cmu" --model "$spec" --out "$WORK/$model-prior.json" >&2
  done
fi

run_one() {
  local model=$1 spec=$2 seed=$3
  local seq="$WORK/$model-turn$seed/seq" out="$WORK/$model-turn$seed/fit-$tag"
  if [ ! -f "$seq/sequence.json" ]; then
    rm -rf "$seq"
    mkdir -p "$(dirname "$seq")"
    "$BODIES" simulate --out "$seq" --model "$spec" --seed "$seed" --motion turn \
      --frames "$FRAMES" --no-rgb >/dev/null
  fi
  local prior=()
  [ -n "${PRIOR:-}" ] && prior=(--prior "$WORK/$model-prior.json")
  rm -rf "$out"
  "$BODIES" fit "$seq" --out "$out" "${fit_flags[@]}" "${prior[@]}" >"$out.log" 2>&1 ||
    { echo "$model turn$seed: fit failed (see $out.log)"; return; }
  read -r frames mean lost runs < <(python3 scripts/frame_errors.py "$out/result.json" "$seq/gt/gt.json")
  printf '%-9s %-7s %6d %8.2f %5d  %s\n' "$model" "turn$seed" "$frames" "$mean" "$lost" "$runs"
}

rows="$WORK/rows-$tag.txt"
: >"$rows"
lane() {
  local k=0
  for job in "${jobs[@]}"; do
    if [ $((k % LANES)) -eq "$1" ]; then
      read -r model spec seed <<<"$job"
      run_one "$model" "$spec" "$seed" >>"$rows.$1"
    fi
    k=$((k + 1))
  done
}
for ((l = 0; l < LANES; l++)); do
  : >"$rows.$l"
  lane "$l" &
done
wait
for ((l = 0; l < LANES; l++)); do cat "$rows.$l" >>"$rows"; rm -f "$rows.$l"; done
echo "Depth-only turns ($tag prior): mean 3D joint error (cm) and lost frames (mean above 5 cm)"
echo "model     seq     frames     mean  lost  lost runs"
sort "$rows"
awk '$3 ~ /^[0-9]+$/ { frames += $3; sum += $3 * $4; lost += $5 } END {
  if (frames > 0) printf "total     %d sequences, %d frames: mean %.2f cm, %d lost\n", NR, frames, sum / frames, lost }' "$rows"
