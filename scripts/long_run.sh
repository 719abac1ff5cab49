#!/usr/bin/env bash
# A long fit with flat memory (issue 23 item 7): simulates LOOP frames of a turn (a whole turn, so
# that its last frame runs on into its first), makes a FRAMES-frame sequence of them whose depth
# images are hard links to the LOOP rendered ones (f mod LOOP; landmarks and gt repeated with
# their indices), fits it with `bodies fit` under GNU time and prints the wall time, the fit's fps
# and the peak resident memory.
#
#   scripts/long_run.sh                       # 18,000 frames (10 minutes at 30 fps), default model
#   FRAMES=3000 scripts/long_run.sh           # shorter
#   MODEL=makehuman:../shared/makehuman scripts/long_run.sh
#
# Environment: BODIES (default build/apps/bodies/bodies), MODEL (default), FRAMES (18000), LOOP
# (300), THREADS (2), FIT_FLAGS (extra flags for fit), WORK (kept output folder; default a
# temporary folder, removed at the end).
set -euo pipefail
cd "$(dirname "$0")/.."

BODIES=${BODIES:-build/apps/bodies/bodies}
MODEL=${MODEL:-default}
FRAMES=${FRAMES:-18000}
LOOP=${LOOP:-300}
THREADS=${THREADS:-2}
FIT_FLAGS=${FIT_FLAGS:-}

[ -x "$BODIES" ] || { echo "long_run: $BODIES: not built (cmake --build build --target bodies)" >&2; exit 2; }
[ -x /usr/bin/time ] || { echo "long_run: /usr/bin/time (Debian package time) is needed" >&2; exit 2; }
command -v python3 >/dev/null || { echo "long_run: python3 is needed to write the JSON" >&2; exit 2; }

if [ -n "${WORK:-}" ]; then
  mkdir -p "$WORK"
else
  WORK=$(mktemp -d -t bodies_long_run.XXXXXX)
  trap 'rm -rf "$WORK"' EXIT
fi

echo "== simulate $LOOP frames ($MODEL)" >&2
"$BODIES" simulate --out "$WORK/loop" --model "$MODEL" --seed 3 --frames "$LOOP" --no-rgb >&2

echo "== a $FRAMES-frame sequence of hard links to them" >&2
python3 - "$WORK/loop" "$WORK/long" "$FRAMES" <<'PY'
import json, os, shutil, sys
loop, long, frames = sys.argv[1], sys.argv[2], int(sys.argv[3])
shutil.rmtree(long, ignore_errors=True)
os.makedirs(os.path.join(long, "depth"))
os.makedirs(os.path.join(long, "gt"))
info = json.load(open(os.path.join(loop, "sequence.json")))
n = info["frames"]
pattern = info["depth"]
for f in range(frames):
    os.link(os.path.join(loop, pattern % (f % n)), os.path.join(long, pattern % f))
info["frames"] = frames
json.dump(info, open(os.path.join(long, "sequence.json"), "w"), indent=1)
if info.get("landmarks"):
    marks = json.load(open(os.path.join(loop, info["landmarks"])))
    by_index = {m["index"]: m for m in marks["frames"]}
    out = []
    for f in range(frames):
        m = by_index.get(f % n)
        if m is not None:
            out.append(dict(m, index=f))
    marks["frames"] = out
    json.dump(marks, open(os.path.join(long, info["landmarks"]), "w"))
gt = json.load(open(os.path.join(loop, "gt", "gt.json")))
gt["frames"] = [dict(gt["frames"][f % n], index=f) for f in range(frames)]
json.dump(gt, open(os.path.join(long, "gt", "gt.json"), "w"))
shutil.copy(os.path.join(loop, "gt", "body_rest.obj"), os.path.join(long, "gt", "body_rest.obj"))
PY
echo "   $(du -sh "$WORK/long" | cut -f1) on disk (the links share $LOOP images)" >&2

echo "== fit $FRAMES frames, $THREADS threads" >&2
# shellcheck disable=SC2086  # FIT_FLAGS are words
/usr/bin/time -f "%e %M" -o "$WORK/time.txt" "$BODIES" fit "$WORK/long" --out "$WORK/fit" \
  --model "$MODEL" --threads "$THREADS" --quiet $FIT_FLAGS >&2
read -r wall kb <"$WORK/time.txt"
python3 - "$WORK/fit/result.json" "$wall" "$kb" "$FRAMES" <<'PY'
import json, sys
r = json.load(open(sys.argv[1]))
wall, kb, frames = float(sys.argv[2]), int(sys.argv[3]), int(sys.argv[4])
t = r["timings_ms"]["frame"]
print(f"frames {frames}  wall {wall:.0f} s  fit fps {r['fps']:.2f}  peak RSS {kb / 1024:.0f} MiB  "
      f"frame ms mean {t['mean']:.1f} p50 {t['p50']:.1f} p99 {t['p99']:.1f} max {t['max']:.1f}  "
      f"used for shape {r['frames_used_for_shape']}  not tracked {r.get('frames_not_tracked', 'n/a')}")
PY
