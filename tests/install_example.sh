#!/usr/bin/env bash
# The outside example project against the INSTALLED package, as a user would build it:
# install this build tree into a fresh prefix, configure experiments/examples/cpp_plant in a
# clean build folder with find_package(syntune), build it and run it. The example tunes its
# C++ plant through syntune::tuner and exits 1 unless the tuned cost beats the start and the
# exported gains, replayed through the library, give the same cost bit for bit.
#
# Usage: install_example.sh BUILD_DIR SOURCE_DIR WORK_DIR (WORK_DIR is emptied first).
set -euo pipefail
build=$1 src=$2 work=$3
rm -rf "$work"
mkdir -p "$work"
echo "+ cmake --install $build --prefix $work/prefix"
cmake --install "$build" --prefix "$work/prefix" >"$work/install.log"
generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
echo "+ cmake -S $src/experiments/examples/cpp_plant -B $work/build -DCMAKE_PREFIX_PATH=$work/prefix"
cmake -S "$src/experiments/examples/cpp_plant" -B "$work/build" "${generator[@]}" \
  -DCMAKE_BUILD_TYPE=Release -DCMAKE_PREFIX_PATH="$work/prefix" >"$work/configure.log" ||
  { cat "$work/configure.log"; exit 1; }
echo "+ cmake --build $work/build"
cmake --build "$work/build" >"$work/build.log" || { cat "$work/build.log"; exit 1; }
echo "+ $work/build/tune_dc_motor $work/out"
"$work/build/tune_dc_motor" "$work/out"
