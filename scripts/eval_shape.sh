#!/usr/bin/env bash
# Shape accuracy on simulated sequences (issue 6, the paper's Table 1): simulates SUBJECTS
# MakeHuman `macro+measure` subjects (subject seeds 11, 12, ...; FIRST_SUBJECT), each turning in
# SEQUENCES sequences (seeds 1, 2, ...) with 6 non-blendshape bumps (so the truth is outside the
# basis) and Kinect v1 noise, fits every sequence with `bodies fit`, and prints `bodies eval`
# over all of them: per measurement the mean error with its 95 % interval, the ISO 20685-1
# verdict and the per-subject repeatability.
#
#   scripts/eval_shape.sh                          # 4 x 4 sequences, landmarks
#   FLAGS=--no-landmarks scripts/eval_shape.sh     # depth only
#   CONFIG=my.json WORK=/tmp/shape scripts/eval_shape.sh
#   SIM_FLAGS="--clothing loose" TRUTH=outer scripts/eval_shape.sh   # over clothes (issue 19)
#
# Environment: BODIES (the binary; default build/apps/bodies/bodies), BODIES_SHARED_DIR (default
# ../shared: makehuman/), SUBJECTS (4), FIRST_SUBJECT (11: a held-out set, e.g. 21, checks a
# setting chosen on the usual one), SEQUENCES (4), FRAMES (300), LANES (parallel fits, 2),
# THREADS (per fit, 1), FLAGS (extra `fit` flags), CONFIG (a `fit --config` file), NAME (the fit
# folder's name inside each sequence folder, default "fit"), WORK (kept folder; the sequences
# are simulated once and reused by later runs with the same WORK; default a temporary folder),
# SIM_FLAGS (extra `simulate` flags), TRUTH (`eval --truth`: body, or outer for a loose layer).
set -euo pipefail
cd "$(dirname "$0")/.."

BODIES=${BODIES:-build/apps/bodies/bodies}
SHARED=${BODIES_SHARED_DIR:-../shared}
SUBJECTS=${SUBJECTS:-4}
FIRST_SUBJECT=${FIRST_SUBJECT:-11}
SEQUENCES=${SEQUENCES:-4}
FRAMES=${FRAMES:-300}
LANES=${LANES:-2}
THREADS=${THREADS:-1}
NAME=${NAME:-fit}
read -r -a FIT_FLAGS <<<"${FLAGS:-}"
read -r -a SIMULATE_FLAGS <<<"${SIM_FLAGS:-}"
TRUTH=${TRUTH:-body}
[ -n "${CONFIG:-}" ] && FIT_FLAGS+=(--config "$(realpath "$CONFIG")")

[ -x "$BODIES" ] || { echo "eval_shape: $BODIES: not built (cmake --build build --target bodies)" >&2; exit 2; }
[ -d "$SHARED/makehuman" ] || { echo "eval_shape: $SHARED/makehuman missing: nothing to fit" >&2; exit 2; }
SPEC="makehuman:$(realpath "$SHARED/makehuman")"

if [ -n "${WORK:-}" ]; then
  mkdir -p "$WORK"
else
  WORK=$(mktemp -d -t bodies_eval_shape.XXXXXX)
  trap 'rm -rf "$WORK"' EXIT
fi

jobs=()
for ((s = 0; s < SUBJECTS; ++s)); do
  for ((k = 1; k <= SEQUENCES; ++k)); do
    jobs+=("$((FIRST_SUBJECT + s)) $k")
  done
done

# One lane fits every LANES-th sequence, simulating it first when WORK does not hold it yet.
lane() {
  local first=$1
  for ((i = first; i < ${#jobs[@]}; i += LANES)); do
    read -r subject seed <<<"${jobs[$i]}"
    local dir="$WORK/seq_${subject}_$seed"
    mkdir -p "$dir"
    if [ ! -f "$dir/seq/gt/gt.json" ]; then
      rm -rf "$dir/seq"
      "$BODIES" simulate --out "$dir/seq" --model "$SPEC" --basis macro+measure \
        --subject-seed "$subject" --seed "$seed" --frames "$FRAMES" --displacement 6 \
        --no-rgb "${SIMULATE_FLAGS[@]}" >"$dir.simulate.log" 2>&1 ||
        { echo "eval_shape: simulate $dir failed (see $dir.simulate.log)" >&2; return 1; }
    fi
    "$BODIES" fit "$dir/seq" --out "$dir/$NAME" --model "$SPEC" --basis macro+measure \
      --threads "$THREADS" "${FIT_FLAGS[@]}" >"$dir/$NAME.log" 2>&1 ||
      { echo "eval_shape: fit $dir failed (see $dir/$NAME.log)" >&2; return 1; }
    echo "eval_shape: $dir/$NAME done" >&2
  done
}

for ((l = 0; l < LANES; ++l)); do
  lane "$l" &
done
failed=0
for ((l = 0; l < LANES; ++l)); do
  wait -n || failed=1
done
((failed == 0)) || exit 1

pairs=()
for j in "${jobs[@]}"; do
  read -r subject seed <<<"$j"
  pairs+=("$WORK/seq_${subject}_$seed/$NAME" "$WORK/seq_${subject}_$seed/seq")
done
"$BODIES" eval "${pairs[@]}" --truth "$TRUTH" --out "$WORK/$NAME.eval.json"
