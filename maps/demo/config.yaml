# The demo: `ndtloc run --config maps/demo/config.yaml` localizes a simulated 60 s VLP-32C drive
# through the demo town (world.yaml, route.yaml) in its survey map, replayed at real time through
# the native Velodyne driver, publishing over DDS on the default domain (ROS_DOMAIN_ID honoured).
# scripts/demo.sh simulates the map and the drive into build/demo/ the first time (`ndtloc sim`,
# about 25 s).
# Relative paths are relative to this file.

map:
  pcd: ../../build/demo/map.pcd
  resolution: 1.0          # NDT voxel edge, metres
  resolutions: [4, 2, 1]   # a failed match, and every search, go coarse to fine: the 4 m basin, the 1 m accuracy
  display_leaf: 0.5        # /map is published at this spacing

source:
  type: pcap               # pcap | udp (live sensor) | topic (PointCloud2 with per-point time)
  pcap: ../../build/demo/drive/packets.pcap
  sensor: auto             # Velodyne model by the packets' product id
  speed: 1.0               # 1 = real time; 0 = as fast as possible (nothing dropped)
  # loop: true             # again from the start when it ends (the clock goes back; scripts/soak.sh)

frames:                    # REP-105
  map: map
  base_link: base_link
  extrinsics: ../../build/demo/drive/extrinsics.yaml   # base_link -> sensor (the drive's mount);
                           # or urdf: ../../build/demo/drive/robot.urdf (its fixed joints, all
                           # republished on /tf_static), or extrinsics_from: tf (from /tf_static)
  publish_tf: map_to_base_link   # or map_to_odom, when odometry owns odom -> base_link (odom: odom)

ground_truth: ../../build/demo/drive/ground_truth.tum  # per-scan errors and the final report
initial_pose: search        # found in the map from the first scans (global search), no pose given;
                            # or ground_truth; or [x, y, z, roll, pitch, yaw] (m, degrees); or gnss:
# initial_pose: gnss        # from the fixes below and the map's datum (map.datum.yaml beside map.pcd)
# gnss:
#   csv: ../../build/demo/drive/gnss.csv   # or topic: /fix (sensor_msgs/NavSatFix)

global_search:              # the whole map searched for x, y, yaw (branch and bound, then NDT)
  budget_ms: 1500           # the best so far when the budget runs out
  after_lost_s: 10          # lost this long: search the whole map (or the GNSS disk)
  min_radius: 5             # /initialpose (RViz's 2D Pose Estimate) searched within max(3 sigma, this) m
  min_yaw_deg: 30           # ... and degrees

odometry:                  # wheel odometry predicts and deskews (1 % scale error and noise in the demo)
  csv: ../../build/demo/drive/odom.csv   # or topic: /odom (nav_msgs/Odometry), or tf: true (odom -> base_link)
imu:                       # a gyro gives the rotation (with or without odometry)
  csv: ../../build/demo/drive/imu.csv  # or topic: /imu (sensor_msgs/Imu); frame: imu_link if not base_link
# fusion:                  # robot_localization's filters in this process (or: ndtloc run --fusion FILE)
#   params_file: fusion.param.yaml   # or filters inline: ekf_local: {frequency: 50, odom0: /odom, ...}

filter:
  leaf: 1.0                # downsampling of each scan, metres
  min_range: 2.0           # the car itself
  max_range: 80.0
  deskew: true

ndt:
  step_size: 0.1
  trans_epsilon: 0.01
  max_iterations: 30
  threads: 2

localizer:
  # What a match must show to be believed, the same on every sensor (README, "What the localizer's
  # decisions mean"): the defaults, written out.
  min_fit: 0.4             # NVTL against the map's own points' (right matches 0.4-1.2, wrong ones 0.2-0.66)
  min_relative_fit: 0.6    # ... and against this session's good matches' (a moving average)
  min_sharpness: 0.8       # share of the score a one-voxel move along the weakest axis costs (a corridor: ~0.1)
  max_weak_share: 0.25     # the match's sigma along that axis against the motion model's over one scan interval
  jump_gate: 4.0           # standard deviations of the prediction a tracked match may move off it
  covariance: resample     # reported: Laplace widened by a match of the scan on a grid shifted half a leaf
                           # (or laplace, fixed, multi_ndt, multi_ndt_score: README)
  odometry_drift: 0.02     # of the distance: the prediction's, the gate's and the deskew's odometry error
  search_iterations: 40    # a re-localization search's step (Newton iterations); it goes on at the next lost scan
  background_search: true  # search off the matching path at low priority, publishing the prediction
                           # meanwhile; a replay at speed 0 has no deadline and searches inline

realtime:
  queue: 2
  deadline_ms: 100         # a match taking longer warns on /diagnostics

diagnostics:               # /diagnostics (and /ndt_status): OK, WARN or ERROR for each scan (README)
  ellipse_warn: 1.2        # the covariance's error ellipse at 3 sigmas: its long radius, metres (Autoware's)
  ellipse_error: 1.5
  ellipse_lateral_warn: 0.25   # ... and its extent across the car
  ellipse_lateral_error: 0.3
  instability_window: 1.0  # seconds of the wheels' dead reckoning each pose is checked against
  instability_warn_sigmas: 3   # the difference as unlikely as 3 (5) sigmas of one dimension
  instability_error_sigmas: 5

output:
  trajectory: ../../build/demo/estimate.tum
  report_json: ../../build/demo/report.json

viewer:                    # the browser viewer: open http://127.0.0.1:8765/ (over SSH: ssh -L 8765:127.0.0.1:8765 HOST)
  listen: 127.0.0.1:8765   # loopback only; 0.0.0.0:8765 opens it to the network. Foxglove/Lichtblick: ws://127.0.0.1:8765
  map_leaf: 0.5            # the map sent to the page, thinned to one point a voxel of this edge
