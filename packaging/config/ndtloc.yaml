# ndtloc on a vehicle: `ndtloc run` as the systemd unit starts it. A live Velodyne on UDP, a map
# built beforehand, poses to the ROS 2 graph over DDS (ROS_DOMAIN_ID from the unit). Edit the map,
# the sensor's mount and, if you know it, the start pose; every key is explained in the example
# maps/demo/config.yaml of the source tree. Relative paths are relative to this file.

map:
  pcd: /var/lib/ndtloc/map.pcd   # the point-cloud map (PCD: ascii, binary or binary_compressed)
  resolution: 1.0                # NDT voxel edge, metres
  display_leaf: 0.5              # /map is published at this spacing

source:
  type: udp                      # the sensor's packets on its port (2368 for Velodyne)
  sensor: auto                   # Velodyne model by the packets' product id; ouster needs metadata:
  # metadata: /etc/ndtloc/ouster_metadata.json

frames:                          # REP-105
  map: map
  base_link: base_link
  sensor: velodyne
  base_to_sensor: [0.0, 0.0, 1.8, 0.0, 0.0, 0.0]   # x y z (m) roll pitch yaw (deg): the mount
  # urdf: /etc/ndtloc/robot.urdf                   # or the robot's description
  # publish_tf: map_to_odom                        # when an odometry node owns odom -> base_link

# No initial_pose: the daemon waits for /initialpose (RViz's "2D Pose Estimate", or a GNSS node).
# initial_pose: [x, y, z, roll, pitch, yaw]

# odometry:                      # wheel odometry predicts and deskews
#   topic: /odom                 # nav_msgs/Odometry; or tf: true (odom -> base_link on /tf)
# imu:
#   topic: /imu                  # sensor_msgs/Imu; frame: imu_link if not base_link

filter:
  leaf: 1.0
  min_range: 2.0                 # the vehicle itself
  max_range: 80.0

ndt:
  threads: 2
  # simd: auto                   # the score kernel's instruction set: auto (the best this CPU has),
  #                              # baseline, avx2 or avx512 (never above what the CPU has)

realtime:
  queue: 2
  deadline_ms: 100
