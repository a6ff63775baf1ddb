#!/usr/bin/env bash
# Installs the dependencies, builds ndtloc and runs the main job on the bundled demo map.
# Today that is the PCD pipeline: inspect the map, convert it through every encoding and check that the
# round trip gives back the original file byte for byte.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target ndtloc

ndtloc=build/bin/ndtloc
map=maps/demo/block.pcd
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT

echo "== the bundled map"
"$ndtloc" pcd info "$map"

echo
echo "== binary_compressed -> ascii -> binary -> binary_compressed"
time_it() {
  local start end
  start=$(date +%s%N)
  "$@"
  end=$(date +%s%N)
  echo "   $(( (end - start) / 1000000 )) ms"
}
time_it "$ndtloc" pcd convert "$map" "$work/map_ascii.pcd" --data ascii
time_it "$ndtloc" pcd convert "$work/map_ascii.pcd" "$work/map_binary.pcd" --data binary
time_it "$ndtloc" pcd convert "$work/map_binary.pcd" "$work/map_compressed.pcd" --data binary_compressed
ls -l "$work"

echo
echo "== the round trip"
"$ndtloc" pcd info --json "$work/map_binary.pcd"
if cmp -s "$map" "$work/map_compressed.pcd"; then
  echo "demo: OK, the map survived ascii and binary byte for byte"
else
  echo "demo: FAILED, the round-tripped map differs from $map" >&2
  exit 1
fi
