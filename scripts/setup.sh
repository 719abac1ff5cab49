#!/usr/bin/env bash
# Installs every Debian 12 package bodies needs (only those missing; safe to re-run, as root or
# with sudo), then configures and builds the Release build in build/.
#   scripts/setup.sh            install + build
#   scripts/setup.sh --no-build install only
set -euo pipefail
cd "$(dirname "$0")/.."

PACKAGES=(
  cmake g++ make pkg-config          # toolchain (CMake >= 3.25)
  libeigen3-dev                      # linear algebra
  libtbb-dev                         # parallel loops
  nlohmann-json3-dev libcli11-dev    # JSON, command line
  libopencv-core-dev libopencv-imgproc-dev libopencv-imgcodecs-dev  # images, PNG I/O
  libtinygltf-dev libstb-dev         # glTF writing/reading
  libgtest-dev libgmock-dev libbenchmark-dev  # tests and benchmarks
  clang-format                       # format check in the test script
  clang libclang-rt-14-dev llvm      # sanitizer build, libFuzzer, symbolized reports
  chromium                           # report.html's browser test (headless)
  parallel                           # scripts/batch.sh: many fits, each its own job
  time                               # scripts/long_run.sh: GNU time (peak memory)
  libfreenect-dev libfreenect-bin    # bodies capture / fit --live: Kinect v1; the fake device (tests)
  libopenni2-dev                     # the same through OpenNI2: Asus Xtion, .oni files
)
# Node.js bundles report.html's three.js viewer at build time and runs the browser and glTF
# validator tests; any Node.js >= 18 will do, so one already installed is kept.
command -v node > /dev/null || PACKAGES+=(nodejs npm)

missing=()
for p in "${PACKAGES[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  SUDO=""
  [ "$(id -u)" -eq 0 ] || SUDO="sudo"
  echo "setup: installing ${missing[*]}"
  $SUDO apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

# The npm packages of package-lock.json (three, esbuild, playwright-core, gltf-validator), again
# only when the lock file changed since the last install.
if [ ! -f node_modules/.package-lock.json ] || [ package-lock.json -nt node_modules/.package-lock.json ]; then
  echo "setup: npm ci"
  npm ci --no-audit --no-fund
fi

if [ "${1:-}" != "--no-build" ]; then
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release ${BODIES_CMAKE_ARGS:-}
  cmake --build build -j"$(nproc)"
fi
