#!/usr/bin/env bash
# Accuracy of `bodies fit-scan` on simulated fused scans (issue 22 item 3): simulates SUBJECTS
# MakeHuman `macro+measure` subjects (seeds FIRST_SUBJECT, FIRST_SUBJECT + 1, ...), each standing
# in the A-pose on a turntable seen by the simulated Kinect v1 from VIEWS views, fused into one
# cloud (`bodies simulate --scan`), fits each scan with `bodies fit-scan` (unchanged settings),
# and prints `bodies eval` over all of them (per scan: truth, fit, error; over scans: the mean
# error with its 95 % interval and the ISO 20685-1 verdict) and each fit's wall time.
#
#   scripts/eval_scan.sh                      # held-out subjects 21-24 (no setting chosen on them)
#   FIRST_SUBJECT=1 SUBJECTS=5 scripts/eval_scan.sh   # the tuning subjects of the settings
#   SIM_FLAGS="--max-incidence 90 --edge-margin 0" scripts/eval_scan.sh   # raw concatenation
#
# Environment: BODIES (default build/apps/bodies/bodies), BODIES_SHARED_DIR (default ../shared:
# makehuman/), SUBJECTS (4), FIRST_SUBJECT (21), VIEWS (12), SIM_FLAGS (extra `simulate` flags),
# FLAGS (extra `fit-scan` flags), WORK (kept folder; default a temporary one).
set -euo pipefail
cd "$(dirname "$0")/.."

BODIES=${BODIES:-build/apps/bodies/bodies}
SHARED=${BODIES_SHARED_DIR:-../shared}
SUBJECTS=${SUBJECTS:-4}
FIRST_SUBJECT=${FIRST_SUBJECT:-21}
VIEWS=${VIEWS:-12}
read -r -a SIMULATE_FLAGS <<<"${SIM_FLAGS:-}"
read -r -a FIT_FLAGS <<<"${FLAGS:-}"

[ -x "$BODIES" ] || { echo "eval_scan: $BODIES: not built (cmake --build build --target bodies)" >&2; exit 2; }
[ -d "$SHARED/makehuman" ] || { echo "eval_scan: $SHARED/makehuman missing: nothing to fit" >&2; exit 2; }
SPEC="makehuman:$(realpath "$SHARED/makehuman")"
if [ -n "${WORK:-}" ]; then
  mkdir -p "$WORK"
else
  WORK=$(mktemp -d)
  trap 'rm -rf "$WORK"' EXIT
fi

pairs=()
for ((k = 0; k < SUBJECTS; ++k)); do
  seed=$((FIRST_SUBJECT + k))
  scan="$WORK/scan_$seed"
  "$BODIES" --quiet simulate --scan --out "$scan" --seed "$seed" --views "$VIEWS" \
    --model "$SPEC" --basis macro+measure "${SIMULATE_FLAGS[@]}" >/dev/null
  start=$(date +%s%N)
  "$BODIES" --quiet fit-scan "$scan/scan.ply" --out "$scan/fit" --model "$SPEC" \
    --basis macro+measure "${FIT_FLAGS[@]}" | head -1
  ms=$((($(date +%s%N) - start) / 1000000))
  printf 'subject %d: fit-scan wall time %d.%03d s\n' "$seed" $((ms / 1000)) $((ms % 1000))
  pairs+=("$scan/fit" "$scan")
done
"$BODIES" eval "${pairs[@]}"
