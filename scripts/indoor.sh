#!/usr/bin/env bash
# The planar demo: a robot with a 270-degree planar LiDAR (sensor_msgs/LaserScan) driving through the
# flat of maps/indoor, localized with the 2-D NDT in the flat's occupancy map (map_server YAML + PGM)
# by the daemon, replayed at real time. The first run simulates the drive and the map into
# build/indoor (`ndtloc sim drive2d`, a few seconds). Installs and builds as demo.sh does.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target ndtloc

if [[ ! -f build/indoor/scans.mcap ]]; then
  build/bin/ndtloc sim drive2d --world maps/indoor/world.yaml --route maps/indoor/route.yaml --out build/indoor
fi
build/bin/ndtloc run --config maps/indoor/config.yaml "$@"

report=build/indoor/report.json
field() { sed -n "s/^ *\"$1\": *\([-0-9.e+]*\).*/\1/p" "$report"; }
ate=$(field ate_rmse) tracking=$(field tracking) processed=$(field processed)
if awk -v a="$ate" -v t="$tracking" -v p="$processed" 'BEGIN { exit !(a <= 0.05 && t == p) }'; then
  echo "indoor: OK, ${tracking} of ${processed} scans tracking, ATE ${ate} m (RMSE)"
else
  echo "indoor: FAILED, ATE ${ate} m (RMSE), ${tracking} of ${processed} scans tracking" >&2
  exit 1
fi
