#!/usr/bin/env bash
# Tracking in the situations of real recordings (DESIGN.md "Real recordings") that the simulator
# reproduces: the turn started facing away, a wall 0.3 m behind the person (behind the farthest
# their arms reach), furniture beside them, a second person behind,
# background removed by the sensor SDK, upper-body framing at 0.7-1.2 m, the T, A and Psi
# scanning poses held while turning, loose clothing, the subject walking out of view and back
# (leave), a second person crossing in front (crossing); plus the plain turn for reference.
# Each situation is one simulated sequence (seed 7), tracked by `bodies fit --track-only` (the
# true shape held fixed) with and without landmarks; each row gives the mean and p95 3D joint
# error (`bodies eval`) and the lost frames (a frame's mean joint error above 5 cm,
# scripts/frame_errors.py). A fit that fails is reported as such, and the table goes on.
#
#   scripts/eval_situations.sh                          # default model, 120 frames each
#   FRAMES=60 scripts/eval_situations.sh                # shorter
#   MODEL=makehuman:../shared/makehuman scripts/eval_situations.sh
#
# Environment: BODIES (the binary; default build/apps/bodies/bodies), MODEL (default), FRAMES
# (120), SEED (7), THREADS (0 = all), SITUATIONS (names from the list below, default all),
# WORK (kept output folder; default a temporary folder, removed at the end).
set -euo pipefail
cd "$(dirname "$0")/.."

BODIES=${BODIES:-build/apps/bodies/bodies}
MODEL=${MODEL:-default}
FRAMES=${FRAMES:-120}
SEED=${SEED:-7}
THREADS=${THREADS:-0}

[ -x "$BODIES" ] || { echo "eval_situations: $BODIES: not built (cmake --build build --target bodies)" >&2; exit 2; }
command -v python3 >/dev/null || { echo "eval_situations: python3 is needed to read the JSON" >&2; exit 2; }

if [ -n "${WORK:-}" ]; then
  mkdir -p "$WORK"
else
  WORK=$(mktemp -d -t bodies_eval_situations.XXXXXX)
  trap 'rm -rf "$WORK"' EXIT
fi

# name: simulate flags
declare -A FLAGS=(
  [turn]=""
  [away]="--start-yaw 180"
  [wall]="--wall-distance 0.3"
  [furniture]="--furniture 2"
  [second_person]="--second-person"
  [no_background]="--remove-background"
  [upper_body]="--framing upper"
  [tpose]="--motion tpose"
  [apose]="--motion apose"
  [psi]="--motion psi"
  [loose]="--clothing loose"
  [leave]="--leave-view 20"
  [crossing]="--crossing 30"
)
# Situations that need more frames than FRAMES: the walk out (2.5 m at 1.4 m/s), 1 s away and
# back takes about 140 frames.
declare -A MIN_FRAMES=([leave]=170 [crossing]=120)
SITUATIONS=${SITUATIONS:-turn away wall furniture second_person no_background upper_body tpose apose psi loose leave crossing}

ROWS="$WORK/rows.txt"
: >"$ROWS"
for name in $SITUATIONS; do
  [ -n "${FLAGS[$name]+set}" ] || { echo "eval_situations: unknown situation '$name'" >&2; exit 2; }
  seq="$WORK/$name/seq"
  mkdir -p "$WORK/$name"
  frames=$FRAMES
  [ -n "${MIN_FRAMES[$name]+set}" ] && [ "${MIN_FRAMES[$name]}" -gt "$frames" ] && frames=${MIN_FRAMES[$name]}
  echo "== simulate $name (${FLAGS[$name]:-turn}, seed $SEED, $frames frames)" >&2
  # shellcheck disable=SC2086  # the flags are words
  "$BODIES" simulate --out "$seq" --model "$MODEL" --seed "$SEED" --frames "$frames" --no-rgb \
    ${FLAGS[$name]} >&2
  for landmarks in yes no; do
    out="$WORK/$name/fit-landmarks-$landmarks"
    flags=()
    [ "$landmarks" = no ] && flags+=(--no-landmarks)
    echo "== fit $name landmarks=$landmarks" >&2
    status=0
    "$BODIES" fit "$seq" --out "$out" --model "$MODEL" --track-only --threads "$THREADS" \
      "${flags[@]}" >"$WORK/$name/fit-$landmarks.log" 2>&1 || status=$?
    if [ "$status" -ne 0 ]; then
      # The error's last line without "bodies: FILE: " (the sequence's path).
      reason=$(tail -n 1 "$WORK/$name/fit-$landmarks.log" | sed 's|^bodies: [^ ]*: ||' | cut -c1-90)
      printf '%-14s %-9s fit failed (exit %d): %s\n' "$name" "$landmarks" "$status" "$reason" >>"$ROWS"
      continue
    fi
    "$BODIES" eval "$out" "$seq" --json-only --out "$out/eval.json" >/dev/null
    read -r frames _ lost _ < <(python3 scripts/frame_errors.py "$out/result.json" "$seq/gt/gt.json")
    python3 - "$out/eval.json" "$name" "$landmarks" "$frames" "$lost" >>"$ROWS" <<'PY'
import json, sys
evaluation = json.load(open(sys.argv[1]))
joints = evaluation["joints_cm"]
name, landmarks, frames, lost = sys.argv[2:6]
row = f"{name:<14} {landmarks:<9} {frames:>6} {joints['mean']:>8.2f} {joints['p95']:>8.2f} {lost:>6}"
presence = evaluation["sequences"][0].get("presence")
if presence:
    back = ",".join(str(n) if n >= 0 else "never" for n in presence["reacquire_frames"]) or "-"
    row += (f"   absent {presence['absent_frames']}: {presence['absent_reported_lost']} reported"
            f" lost, back after {back} frames")
print(row)
PY
  done
done

echo
echo "3D joint error (cm) of bodies fit --track-only against gt, model $MODEL, seed $SEED"
echo "(lost = frames whose mean joint error is above 5 cm; leave and crossing: joint errors over"
echo "the frames with the subject in view, absent = frames with less than a quarter of them in"
echo "view, back after = frames from their return until one is tracked within 5 cm)"
printf '%-14s %-9s %6s %8s %8s %6s\n' situation landmarks frames mean p95 lost
cat "$ROWS"
