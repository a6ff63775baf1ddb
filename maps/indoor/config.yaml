# The planar demo: `ndtloc run --config maps/indoor/config.yaml` localizes a robot with a 270-degree
# planar LiDAR (sensor_msgs/LaserScan, 1081 beams at 10 Hz, 0.3 m above the floor) driving through
# the flat of world.yaml along route.yaml, in the flat's occupancy map (map_server YAML + PGM), with
# the 2-D NDT of Biber and Strasser. scripts/indoor.sh simulates the drive and the map into
# build/indoor/ the first time (`ndtloc sim drive2d`, a few seconds).
# Relative paths are relative to this file.

map:
  path: ../../build/indoor/map.yaml  # an occupancy map; or a 3-D PCD, sliced at z_min .. z_max
  cell: 0.5                # 2-D NDT cell edge, metres
  overlapping: true        # four grids shifted by half a cell (Biber and Strasser; the default)
  # cells: [4, 2, 1, 0.5]  # the levels a failed match and a search go through (default: 8, 4, 2 x cell)
  # z_min: 0.2             # a 3-D map's slice: the points at the scanner's height
  # z_max: 0.4

source:
  type: bag                # a recording (MCAP, rosbag2, ROS 1 bag) of sensor_msgs/LaserScan
  bag: ../../build/indoor/scans.mcap
  cloud_topic: /scan
  speed: 1.0               # 1 = real time; 0 = as fast as possible
  # or type: topic, topic: /scan - a live LaserScan topic over DDS

frames:
  map: map
  base_link: base_link
  extrinsics: ../../build/indoor/extrinsics.yaml   # base_link -> laser

ground_truth: ../../build/indoor/ground_truth.tum
initial_pose: ground_truth # or [x, y, z, roll, pitch, yaw]; /initialpose (RViz's 2D Pose Estimate) too

odometry:
  csv: ../../build/indoor/odom.csv

filter:
  leaf: 0                  # 1081 readings: matched as they are
  min_range: 0.1
  max_range: 30.0
  deskew: true

ndt:
  mode: 2d
  step_size: 0.1
  trans_epsilon: 0.005
  max_iterations: 30
  threads: 2

localizer:
  max_jump: 0.5
  max_jump_deg: 5.0

output:
  trajectory: ../../build/indoor/estimate.tum
  report_json: ../../build/indoor/report.json
