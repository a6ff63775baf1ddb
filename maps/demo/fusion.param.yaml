# robot_localization's two filters for the demo car, in robot_localization's own format: ekf_node
# and ukf_node read this file as it is, and `ndtloc run --config maps/demo/config.yaml --fusion
# maps/demo/fusion.param.yaml` runs both in the daemon's process (REP-105):
#   ekf_local  (world_frame odom): wheel odometry + the gyro -> odom -> base_link at 50 Hz, smooth,
#              drifting;
#   ekf_global (world_frame map):  the same + the NDT pose (/localized_pose, its Laplace covariance)
#              -> map -> odom, the drift taken out.
# In the daemon an input's topic names its source: /localized_pose the NDT pose (good matches), the
# odometry and imu sections' topics (a CSV reads as /odom and /imu), or a topic of the replayed bag.
# Keys not robot_localization's (odometry_topic, trajectory) are ours; ekf_node lists them as unknown.
ekf_local:
  ros__parameters:
    frequency: 50.0
    two_d_mode: true
    # Live, a reading arrives after the filter has moved past its stamp (transport, the NDT's own
    # latency): fused at its stamp by rewinding, not dropped as too old.
    smooth_lagged_data: true
    history_length: 1.0
    world_frame: odom
    odom_frame: odom
    base_link_frame: base_link
    publish_tf: true
    odom0: /odom
    odom0_config: [false, false, false,  false, false, false,
                   true,  true,  false,  false, false, true,
                   false, false, false]
    imu0: /imu
    imu0_config: [false, false, false,  false, false, false,
                  false, false, false,  false, false, true,
                  false, false, false]
    trajectory: ../../build/demo/fused_local.tum

ekf_global:
  ros__parameters:
    frequency: 50.0
    two_d_mode: false
    smooth_lagged_data: true
    history_length: 1.0
    world_frame: map
    map_frame: map
    odom_frame: odom
    base_link_frame: base_link
    publish_tf: true
    odom0: /odom
    odom0_config: [false, false, false,  false, false, false,
                   true,  true,  true,   false, false, true,
                   false, false, false]
    imu0: /imu
    imu0_config: [false, false, false,  false, false, false,
                  false, false, false,  true,  true,  true,
                  false, false, false]
    pose0: /localized_pose
    pose0_config: [true,  true,  true,   true,  true,  true,
                   false, false, false,  false, false, false,
                   false, false, false]
    # robot_localization's default process noise, roll, pitch and yaw 100x lower: the gyro knows the
    # rotation well, and between NDT poses (or through an outage) nothing else observes the angles.
    process_noise_covariance: [0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.05, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.06, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0003, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0003, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0006, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.025, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.025, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.04, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.02, 0.0, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.01, 0.0,
                               0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.015]
    odometry_topic: /odometry/global
    trajectory: ../../build/demo/fused_global.tum
