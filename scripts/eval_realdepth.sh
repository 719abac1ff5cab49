#!/usr/bin/env bash
# The real recordings of ../shared/realdepth through `bodies import` + `bodies fit`, as a user
# would run them, and the checks of scripts/realdepth_check.py (issue 19's measured results):
#   URFD fall-01: the frame the person is found from, the frames whose fitted joints lie inside
#     the person's reference mask, and what the result says about the fall;
#   Skeltrack: the 7 joints of its tests inside the front person's mask, each capture fitted
#     alone, depth only;
#   MSR Action3D: joint error against its skeleton after one fixed offset per joint;
#   PCL five people: which region is taken for the person (bench/person_probe).
#   WORK=/tmp/eval_realdepth BODIES=build/apps/bodies/bodies scripts/eval_realdepth.sh
# Needs Debian's python3-numpy and python3-opencv for the checks.
set -uo pipefail
cd "$(dirname "$0")/.."
SHARED=${BODIES_SHARED_DIR:-../shared}/realdepth
WORK=${WORK:-/tmp/eval_realdepth}
BODIES=${BODIES:-build/apps/bodies/bodies}
MODEL=${MODEL:-makehuman:${BODIES_SHARED_DIR:-../shared}/makehuman}
PY=/usr/bin/python3
rm -rf "$WORK" && mkdir -p "$WORK"
# URFD depth: raw * 6000 / 65535 mm (the dataset's page); intrinsics not stated (Kinect v1).
URFD_SCALE=$(awk 'BEGIN { printf "%.10g", 6 / 65535 }')

echo "== URFD fall-01 (98 frames, depth only) =="
$BODIES import png "$SHARED/urfd_fall01_cam0" --out "$WORK/urfd" --depth-scale "$URFD_SCALE" \
  --intrinsics 525,525,319.5,239.5
$BODIES fit "$WORK/urfd" --out "$WORK/urfd_fit" --model "$MODEL" --basis macro+measure \
  --overlays 10
$PY scripts/realdepth_check.py urfd "$WORK/urfd" "$WORK/urfd_fit"

echo "== Skeltrack (12 captures, each alone, depth only) =="
pairs=()
mkdir -p "$WORK/skel" "$WORK/skel_fit"
for f in "$SHARED"/skeltrack_upperbody/depth-data-*; do
  name=$(basename "$f")
  mkdir -p "$WORK/skel_src/$name" && ln -sf "$(realpath "$f")" "$WORK/skel_src/$name/$name"
  $BODIES import raw "$WORK/skel_src/$name" --out "$WORK/skel/$name" >/dev/null
  $BODIES fit "$WORK/skel/$name" --out "$WORK/skel_fit/$name" --model "$MODEL" --track-only \
    --overlays 1 2>&1 | tail -1
  pairs+=("$WORK/skel/$name" "$WORK/skel_fit/$name")
done
$PY scripts/realdepth_check.py joints "${pairs[@]}"

echo "== MSR Action3D a01_s01_e01 (54 frames, with and without its skeleton) =="
$BODIES import png "$SHARED/msr_action3d_a01_s01_e01/depth" --out "$WORK/msr" --fps 15 \
  --skeleton "$SHARED/msr_action3d_a01_s01_e01/a01_s01_e01_skeleton3D.txt" --skeleton-format msr20
$BODIES fit "$WORK/msr" --out "$WORK/msr_fit" --model "$MODEL" --track-only --overlays 6
$PY scripts/realdepth_check.py msr "$WORK/msr" "$WORK/msr_fit"
$BODIES fit "$WORK/msr" --out "$WORK/msr_fit_depth" --model "$MODEL" --track-only \
  --no-landmarks --overlays 6
$PY scripts/realdepth_check.py msr "$WORK/msr" "$WORK/msr_fit_depth"

echo "== PCL five people (1 frame) =="
$BODIES import pcd "$SHARED/pcl_five_people/five_people.pcd" --out "$WORK/five"
PROBE=$(dirname "$BODIES")/../../bench/person_probe
[ -x "$PROBE" ] && "$PROBE" "$WORK/five" "$WORK/five_probe" --model "$MODEL" | grep -E "frame|chosen"
$BODIES fit "$WORK/five" --out "$WORK/five_fit" --model "$MODEL" --track-only --overlays 1 2>&1 |
  tail -2
