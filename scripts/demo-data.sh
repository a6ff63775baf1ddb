#!/usr/bin/env bash
# The demo's data, simulated once into build/demo (about 25 s): the town's survey map and the 60 s
# VLP-32C drive (packets, ground truth, wheel odometry, IMU, GNSS, the mount), as
# maps/demo/config.yaml names them. Needs build/bin/ndtloc. Used by demo.sh and soak.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build/demo/map.pcd ]]; then
  build/bin/ndtloc sim map --world maps/demo/world.yaml --spacing 0.2 --out build/demo/map.pcd
fi
if [[ ! -f build/demo/drive/packets.pcap ]]; then
  build/bin/ndtloc sim drive --world maps/demo/world.yaml --route maps/demo/route.yaml --sensor vlp32c \
    --duration 60 --seed 1 --out build/demo/drive
fi
