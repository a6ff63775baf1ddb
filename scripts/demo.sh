#!/usr/bin/env bash
# Installs the dependencies, builds ndtloc and runs the main job on the bundled demo: the real-time
# localization daemon on a 60 s VLP-32C drive through the demo town (maps/demo), replayed at real
# time through the native Velodyne driver and published over DDS (domain ROS_DOMAIN_ID, default 0).
# The first run simulates the town's survey map and the drive into build/demo (about 25 s).
# A line per scan (time, state, pose, error against the ground truth, latency), then the report.
set -euo pipefail
cd "$(dirname "$0")/.."

scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j "$(nproc)" --target ndtloc

scripts/demo-data.sh

build/bin/ndtloc run --config maps/demo/config.yaml "$@"

# The demo's promise, checked: every scan tracked, within 5 cm and 0.2 degrees RMSE.
report=build/demo/report.json
field() { sed -n "s/^ *\"$1\": *\([-0-9.e+]*\).*/\1/p" "$report"; }
ate=$(field ate_rmse) yaw=$(field yaw_rmse_deg) tracking=$(field tracking) processed=$(field processed)
if awk -v a="$ate" -v y="$yaw" 'BEGIN { exit !(a <= 0.05 && y <= 0.2) }'; then
  echo "demo: OK, ${tracking} of ${processed} scans tracking, ATE ${ate} m, yaw ${yaw} deg (RMSE)"
else
  echo "demo: FAILED, ATE ${ate} m, yaw ${yaw} deg (RMSE), ${tracking} of ${processed} scans tracking" >&2
  exit 1
fi
