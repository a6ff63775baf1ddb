# The city (1.2 km x 1.2 km, world.yaml) and a 2 km drive through it (route.yaml), localized in a
# compiled map's tiles loaded around the car within a memory budget. scripts/city.sh makes the
# data into build/city/ (the survey map, its 20 m tiles, MAP.ndt, the drive) and runs this.
# Relative paths are relative to this file.

map:
  path: ../../build/city/map.ndt   # compiled: ndtloc map compile build/city/tiles --resolutions 4,2,1
  tiles:
    radius_m: 150            # tiles whose square comes this close to the car (or to where it will be)
    update_distance_m: 20    # a new set once the car has moved this far from the last one's centre
    prefetch_s: 3            # also the tiles around where the car will be in this time
  max_memory_mb: 256         # the loader's maps stay below this; the farthest tiles go first
  display_leaf: 0            # /map: the held voxels' means
source:
  type: pcap
  pcap: ../../build/city/drive/packets.pcap
  sensor: auto
  speed: 1.0                 # real time; 0 = as fast as possible (then each new set is waited for)
frames:
  extrinsics: ../../build/city/drive/extrinsics.yaml
ground_truth: ../../build/city/drive/ground_truth.tum
initial_pose: ground_truth   # the first set is loaded around it before the first scan
odometry:
  csv: ../../build/city/drive/odom.csv
imu:
  csv: ../../build/city/drive/imu.csv
filter: {leaf: 1.0, min_range: 2.0, max_range: 80.0}
ndt: {threads: 2}
realtime: {queue: 2, deadline_ms: 100}
output:
  trajectory: ../../build/city/estimate.tum
  report_json: ../../build/city/report.json
