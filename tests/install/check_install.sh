#!/usr/bin/env bash
# `cmake --install` into a staging root (DESTDIR), then what the systemd unit relies on: its
# ExecStart names an installed, runnable ndtloc and the installed configuration, which reads (the
# daemon then stops on the missing map, naming it). Usage: check_install.sh BUILD_DIR
set -euo pipefail
build=$1
stage=$(mktemp -d)
trap 'rm -rf "$stage"' EXIT
DESTDIR="$stage" cmake --install "$build" > /dev/null
unit=$(find "$stage" -path '*/systemd/system/ndtloc.service')
[[ -n "$unit" ]] || { echo "no ndtloc.service installed"; exit 1; }
exec_start=$(sed -n 's/^ExecStart=//p' "$unit")
read -r binary run config_flag config rest <<< "$exec_start"
[[ "$run" == run && "$config_flag" == --config ]] || { echo "unexpected ExecStart: $exec_start"; exit 1; }
for f in "$binary" "$(dirname "$binary")"/{lidar_driver,pointcloud_map_loader,voxel_filter,ndt_scanmatcher,localization_monitor}; do
  [[ -x "$stage$f" ]] || { echo "not installed: $f"; exit 1; }
done
[[ -f "$stage$config" ]] || { echo "the unit's configuration is not installed: $config"; exit 1; }
grep -q 'LimitMEMLOCK' "$unit" && { echo "the unit sets a memlock limit nothing uses"; exit 1; }
# The installed configuration reads; without a map the daemon refuses to start and says why.
set +e
out=$("$stage$binary" run --config "$stage$config" --no-dds 2>&1)
status=$?
set -e
[[ $status -ne 0 && "$out" == */var/lib/ndtloc/map.pcd* ]] || { echo "unexpected: status $status: $out"; exit 1; }
echo "installed: $binary, $config, $(basename "$unit"); the configuration reads (no map yet: '${out##*: }')"
