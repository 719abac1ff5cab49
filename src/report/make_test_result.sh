#!/usr/bin/env bash
# CTest fixture of the browser and glTF validator tests: a short simulated turn of the default
# model and its fit (with RGB, so the result is textured, and two contour overlays), in OUT_DIR;
# a fit of an upper-body framing (a measurement n/a);
# and the glb exports of the default model and, when SHARED_DIR has it, of MakeHuman.
#   make_test_result.sh BODIES_EXE OUT_DIR [SHARED_DIR]
set -euo pipefail
bodies="$1"
out="$2"
shared="${3:-}"
rm -rf "$out"
mkdir -p "$out"
"$bodies" simulate --out "$out/sequence" --seed 3 --frames 40 --motion turn > "$out/simulate.log"
"$bodies" fit "$out/sequence" --out "$out/result" --overlays 2 > "$out/fit.log"
test -s "$out/result/report.html"
# Upper-body framing: the soles never in view, so height is n/a with its reason on the page.
"$bodies" simulate --out "$out/upper_sequence" --seed 4 --frames 16 --framing upper \
  > "$out/simulate_upper.log"
"$bodies" fit "$out/upper_sequence" --out "$out/upper_result" > "$out/fit_upper.log" 2>&1
"$bodies" model export --model default --out "$out/default.glb" > /dev/null
if [ -n "$shared" ] && [ -d "$shared/makehuman" ]; then
  "$bodies" model export --model "makehuman:$shared/makehuman" --basis macro+measure \
    --out "$out/makehuman.glb" > /dev/null
fi
echo "fixture: $out/result ($(stat -c %s "$out/result/report.html") bytes of report.html)"
