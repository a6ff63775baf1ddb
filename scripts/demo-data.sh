#!/usr/bin/env bash
# The demo's data, simulated once into build/demo (about 25 s): the town's survey map and the 60 s
# VLP-32C drive (packets, ground truth, wheel odometry, IMU, GNSS, the mount; 2 cm range noise, 5 % of
# the returns lost, mixed pixels at depth edges as a 3 mrad beam makes them), as
# maps/demo/config.yaml names them. Needs build/bin/ndtloc. Used by demo.sh and soak.sh.
set -euo pipefail
cd "$(dirname "$0")/.."
if [[ ! -f build/demo/map.pcd ]]; then
  build/bin/ndtloc sim map --world maps/demo/world.yaml --spacing 0.2 --out build/demo/map.pcd
fi
if [[ ! -f build/demo/drive/packets.pcap ]]; then
  build/bin/ndtloc sim drive --world maps/demo/world.yaml --route maps/demo/route.yaml --sensor vlp32c \
    --duration 60 --seed 1 --noise 0.02 --dropout 0.05 --beam-divergence 3 --out build/demo/drive
fi
