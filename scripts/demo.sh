#!/usr/bin/env bash
# Installs the dependencies, builds ndtloc and runs the main job on the bundled demo.
# Until the localization daemon exists that is: inspect the map, round-trip it through every PCD
# encoding byte for byte, then localize the bundled scan in the map with NDT from a guess 0.5 m and
# 3 degrees off, and check the result against the pose the scan was taken at.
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
  echo "demo: the map survived ascii and binary byte for byte"
else
  echo "demo: FAILED, the round-tripped map differs from $map" >&2
  exit 1
fi

echo
echo "== NDT: localize maps/demo/scan.pcd in the map"
truth=4,-6,0.1,0.00872665,-0.00523599,0.523599   # where the scan was taken (metres, radians)
guess=4.4,-6.3,0.2,0.0261799,-0.0226893,0.575959  # 0.5 m and 3 degrees off
"$ndtloc" align --target "$map" --source maps/demo/scan.pcd --leaf 0.2 --init "$guess" --reference "$truth" --repeat 5
result=$("$ndtloc" align --target "$map" --source maps/demo/scan.pcd --leaf 0.2 --init "$guess" --reference "$truth" --json)
error_m=$(sed -n 's/.*"error_m":\([-0-9.e]*\).*/\1/p' <<<"$result")
converged=$(sed -n 's/.*"converged":\([a-z]*\).*/\1/p' <<<"$result")
if [[ "$converged" == true ]] && awk -v e="$error_m" 'BEGIN { exit !(e < 0.05) }'; then
  echo "demo: OK, localized to ${error_m} m of the true pose"
else
  echo "demo: FAILED, converged=$converged, error ${error_m} m" >&2
  exit 1
fi
