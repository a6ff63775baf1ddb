#!/usr/bin/env bash
# The demo as separate processes: pointcloud_map_loader, voxel_filter and ndt_scanmatcher with
# maps/demo/nodes.param.yaml, fed by lidar_driver replaying the demo drive (run scripts/demo.sh
# once first: it makes the drive). The estimate goes to build/demo/nodes_estimate.tum.
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin
params=maps/demo/nodes.param.yaml
"$bin/pointcloud_map_loader" --params-file "$params" & map=$!
"$bin/voxel_filter" --params-file "$params" & filter=$!
"$bin/ndt_scanmatcher" --params-file "$params" & matcher=$!
trap 'kill -INT $map $filter $matcher 2>/dev/null || true; wait' EXIT
sleep 3
"$bin/lidar_driver" --params-file "$params"
sleep 2
kill -INT "$matcher" "$filter" "$map"
wait
trap - EXIT
"$bin/ndtloc" eval --estimate build/demo/nodes_estimate.tum --reference build/demo/drive/ground_truth.tum
