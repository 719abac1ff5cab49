#!/usr/bin/env bash
# ctest install_consumer_test: installs the build BUILD into a fresh prefix, builds
# tests/consumer against it twice (find_package(bodies CONFIG), then bodies.pc with pkg-config)
# and checks what each prints against the installed program's `bodies model info`.
# Usage: run_consumer_test.sh BUILD CMAKE CXX [FLAGS [COMPILER_LAUNCHER]]
# FLAGS: compile and link flags the build's libraries need in their users (a sanitizer build's).
set -euo pipefail
build=$1 cmake=$2 cxx=$3 extra_flags=${4:-} launcher=${5:-}
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d "$build/install_consumer_test.XXXXXX")
trap 'rm -rf "$work"' EXIT
fail() { echo "install_consumer_test: $*" >&2; exit 1; }

"$cmake" --install "$build" --prefix "$work/prefix" >"$work/install.log" \
  || { cat "$work/install.log" >&2; fail "cmake --install failed"; }
for path in bin/bodies include/bodies/model/body_model.h lib/cmake/bodies/bodiesConfig.cmake \
            lib/pkgconfig/bodies.pc share/doc/bodies/LICENSE; do
  [[ -e "$work/prefix/$path" ]] || fail "not installed: $path"
done
[[ ! -e "$work/prefix/include/bodies/energy/term_checks.h" ]] || fail "test support installed"

# Every installed header finds what it includes in the installed tree: one translation unit
# including them all (a header that needs a file left out of the install fails here).
(cd "$work/prefix/include/bodies" && find . -name '*.h' | sort | sed 's|^\./\(.*\)$|#include "\1"|') \
  >"$work/all_headers.cc"
headers=$(wc -l <"$work/all_headers.cc")
((headers >= 70)) || fail "only $headers headers installed"
pc_cflags=$(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags bodies)
# shellcheck disable=SC2086  # the flags are words
"$cxx" -std=c++20 -fsyntax-only $extra_flags $pc_cflags "$work/all_headers.cc" \
  || fail "the $headers installed headers do not compile together"

# The installed program: its version and the model's sizes.
version=$("$work/prefix/bin/bodies" --version)
info=$("$work/prefix/bin/bodies" model info)
vertices=$(sed -n 's/^  "vertices": \([0-9]*\),\{0,1\}$/\1/p' <<<"$info")
[[ -n "$vertices" ]] || fail "no vertex count in 'bodies model info'"

check() {  # check OUTPUT HOW
  local out=$1 how=$2
  grep -qx "vertices $vertices" <<<"$out" || fail "$how: expected 'vertices $vertices' in: $out"
  grep -qx "blendshapes [1-9][0-9]*" <<<"$out" || fail "$how: no blendshapes in: $out"
  local height
  height=$(sed -n 's/^height_cm //p' <<<"$out")
  # The default model is of median-adult proportions (default_model.h): 150-200 cm.
  awk -v h="$height" 'BEGIN { exit !(h > 150 && h < 200) }' || fail "$how: height '$height' cm"
  echo "$how: $(tr '\n' ' ' <<<"$out")"
}

launcher_arg=()
[[ -n "$launcher" ]] && launcher_arg=(-DCMAKE_CXX_COMPILER_LAUNCHER="$launcher")
"$cmake" -S "$here" -B "$work/cmake_build" -DCMAKE_BUILD_TYPE=Release \
  -DCMAKE_CXX_COMPILER="$cxx" "${launcher_arg[@]}" -DCMAKE_PREFIX_PATH="$work/prefix" \
  -DCMAKE_CXX_FLAGS="$extra_flags" -DCMAKE_EXE_LINKER_FLAGS="$extra_flags" \
  -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON >"$work/configure.log" 2>&1 \
  || { cat "$work/configure.log" >&2; fail "consumer configure failed"; }
"$cmake" --build "$work/cmake_build" >"$work/build.log" 2>&1 \
  || { cat "$work/build.log" >&2; fail "consumer build failed"; }
out=$("$work/cmake_build/bodies_consumer")
check "$out" "find_package"
grep -qx "package ${version#bodies }" <<<"$out" || fail "package version is not '$version'"

flags=$(PKG_CONFIG_PATH="$work/prefix/lib/pkgconfig" pkg-config --cflags --libs bodies) \
  || fail "pkg-config bodies failed"
# shellcheck disable=SC2086  # the flags are words
${launcher:+"$launcher"} "$cxx" -std=c++20 -O1 $extra_flags "$here/main.cc" -o "$work/pc_consumer" $flags \
  || fail "consumer build with pkg-config failed (flags: $flags)"
check "$("$work/pc_consumer")" "pkg-config"
