#!/usr/bin/env bash
# Tracking accuracy on simulated sequences: simulates `turn` seed 7, `turn` seed 11 and the CMU
# walk clip 12_02 (674 frames at 120 Hz, in place), each with the embedded default model and the
# MakeHuman model, tracks every sequence with `bodies fit --track-only` (the true shape held
# fixed) with and without landmarks, and prints the mean / p95 / max 3D joint error of each run
# (`bodies eval`) and the tracking speed.
#
#   scripts/eval_tracking.sh                       # 300 frames per sequence, every run
#   FRAMES=60 THREADS=2 scripts/eval_tracking.sh   # shorter sequences
#
# Environment: BODIES (the binary; default build/apps/bodies/bodies), BODIES_SHARED_DIR (default
# ../shared: makehuman/ and mocap/cmu/), FRAMES (per sequence; the clip is 168 frames at 30 fps
# and its last pose is held beyond that), THREADS (0 = all), MODELS ("default makehuman"),
# WORK (kept output folder; default a temporary folder, removed at the end).
#
# Without landmarks each sequence is tracked twice: with the neutral prior of Eq. (7) and, when
# ../shared/mocap/cmu is there, with a prior trained on it (`bodies train-prior`, `fit --prior`).
# A frame counts as lost when the mean error of its 15 joints exceeds 5 cm.
set -euo pipefail
cd "$(dirname "$0")/.."

BODIES=${BODIES:-build/apps/bodies/bodies}
SHARED=${BODIES_SHARED_DIR:-../shared}
FRAMES=${FRAMES:-300}
THREADS=${THREADS:-0}
MODELS=${MODELS:-default makehuman}
CLIP=${CLIP:-$SHARED/mocap/cmu/12_02.bvh}

[ -x "$BODIES" ] || { echo "eval_tracking: $BODIES: not built (cmake --build build --target bodies)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "eval_tracking: python3 is needed to read the JSON" >&2; exit 2; }

if [ -n "${WORK:-}" ]; then
  mkdir -p "$WORK"
else
  WORK=$(mktemp -d -t bodies_eval_tracking.XXXXXX)
  trap 'rm -rf "$WORK"' EXIT
fi

# name motion seed
SEQUENCES=("turn7 turn 7" "turn11 turn 11")
if [ -f "$CLIP" ]; then
  SEQUENCES+=("$(basename "$CLIP" .bvh) bvh:$CLIP 7")
else
  echo "eval_tracking: $CLIP missing: the BVH run is skipped" >&2
fi

PRIOR_BVH=${PRIOR_BVH:-$SHARED/mocap/cmu}
ROWS="$WORK/rows.txt"
: >"$ROWS"
for model in $MODELS; do
  case $model in
    default) spec=default ;;
    makehuman)
      if [ ! -d "$SHARED/makehuman" ]; then
        echo "eval_tracking: $SHARED/makehuman missing: the MakeHuman runs are skipped" >&2
        continue
      fi
      spec="makehuman:$SHARED/makehuman" ;;
    *) echo "eval_tracking: unknown model '$model' (default or makehuman)" >&2; exit 2 ;;
  esac
  modes="yes no"
  if [ -d "$PRIOR_BVH" ]; then
    "$BODIES" train-prior --bvh "$PRIOR_BVH" --model "$spec" --out "$WORK/$model-prior.json" >&2
    modes="yes no prior"
  else
    echo "eval_tracking: $PRIOR_BVH missing: no run with a trained prior" >&2
  fi
  for s in "${SEQUENCES[@]}"; do
    read -r name motion seed <<<"$s"
    seq="$WORK/$model-$name/seq"
    mkdir -p "$(dirname "$seq")"
    echo "== simulate $model $name ($motion, seed $seed, $FRAMES frames)" >&2
    "$BODIES" simulate --out "$seq" --model "$spec" --seed "$seed" --motion "$motion" \
      --frames "$FRAMES" --no-rgb >&2
    for landmarks in $modes; do
      out="$WORK/$model-$name/fit-landmarks-$landmarks"
      flags=()
      [ "$landmarks" != yes ] && flags+=(--no-landmarks)
      [ "$landmarks" = prior ] && flags+=(--prior "$WORK/$model-prior.json")
      echo "== fit $model $name landmarks=$landmarks" >&2
      "$BODIES" fit "$seq" --out "$out" --track-only --threads "$THREADS" "${flags[@]}" >&2
      "$BODIES" eval "$out" "$seq" --json-only --out "$out/eval.json" >/dev/null
      python3 - "$out/eval.json" "$out/result.json" "$seq/gt/gt.json" "$model" "$name" \
        "$landmarks" >>"$ROWS" <<'EOF'
import json, sys
sys.path.insert(0, "scripts")
from frame_errors import LOST_CM, per_frame_errors
evaluation, result, truth = (json.load(open(p)) for p in sys.argv[1:4])
joints = evaluation["joints_cm"]
frames = result["frames"]
recoveries = sum(1 for f in frames if f.get("recovery"))
per_frame = [error for _, error in per_frame_errors(result, truth)]
lost = sum(1 for e in per_frame if e > LOST_CM)
print(f"{sys.argv[4]:<10} {sys.argv[5]:<8} {sys.argv[6]:<9} {len(frames):>6} "
      f"{joints['mean']:>8.2f} {joints['p95']:>8.2f} {joints['max']:>8.2f} "
      f"{max(per_frame):>8.2f} {lost:>6} {recoveries:>10} {result.get('fps', 0):>6.2f}")
EOF
    done
  done
done

echo
echo "3D joint error (cm) of bodies fit --track-only against gt (shape from gt; landmarks: yes,"
echo "no = depth only with the neutral prior, prior = depth only with the CMU-trained prior;"
echo "worst = the worst frame's mean over its joints; lost = frames whose mean is above 5 cm)"
printf '%-10s %-8s %-9s %6s %8s %8s %8s %8s %6s %10s %6s\n' model sequence landmarks frames mean \
  p95 max worst lost recoveries fps
cat "$ROWS"
