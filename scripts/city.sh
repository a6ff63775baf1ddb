#!/usr/bin/env bash
# The large-map run: the 1.2 km x 1.2 km city (maps/city) surveyed, cut into 20 m tiles, compiled,
# and a 2 km drive localized in the tiles loaded around the car (maps/city/config.yaml). The data are
# made into build/city the first time (about 2 minutes on 2 cores: the survey ~11 s, the drive ~75 s).
#   scripts/city.sh            real time, tiled (extra arguments go to ndtloc run, e.g. --speed 0)
# Needs a build (scripts/demo.sh or cmake --build build).
set -euo pipefail
cd "$(dirname "$0")/.."
bin=build/bin/ndtloc
out=build/city
mkdir -p "$out"
if [[ ! -f $out/map.pcd ]]; then
  $bin sim map --world maps/city/world.yaml --spacing 0.4 --out $out/map.pcd
fi
if [[ ! -f $out/tiles/pointcloud_map_metadata.yaml ]]; then
  $bin map tile $out/map.pcd --size 20 --out $out/tiles
fi
if [[ ! -f $out/map.ndt ]]; then
  # Tiles compile independently: on a bigger machine, parts in parallel and merged, e.g.
  #   seq 1 8 | xargs -P 8 -I{} $bin map compile $out/tiles --resolutions 4,2,1 --part {}/8 --out $out/part{}.ndt
  #   $bin map merge $out/part*.ndt --out $out/map.ndt
  $bin map compile $out/tiles --resolutions 4,2,1 --out $out/map.ndt
fi
if [[ ! -f $out/drive/packets.pcap ]]; then
  $bin sim drive --world maps/city/world.yaml --route maps/city/route.yaml --sensor vlp32c \
    --duration 215 --seed 1 --out $out/drive
fi
$bin run --config maps/city/config.yaml "$@"
