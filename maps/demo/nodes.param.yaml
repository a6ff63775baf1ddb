# The demo as separate processes (ROS 2 parameter file: each node reads its own section; relative
# paths are relative to this file). scripts/run-nodes.sh starts them; the daemon (config.yaml) is
# the same pipeline in one process, and with these settings gives the same poses.
lidar_driver:
  ros__parameters:
    pcap: ../../build/demo/drive/packets.pcap
    sensor: auto
    speed: 1.0
    # loop: true             # the capture again from its start when it ends (scripts/soak.sh)
    frame_id: velodyne
    odometry_csv: ../../build/demo/drive/odom.csv   # replayed on /odom
    wait_for_subscribers: 1          # the voxel_filter
    wait_for_odometry_subscribers: 2 # the voxel_filter and the ndt_scanmatcher
    reliable: true           # a replay loses nothing (a live sensor would use the sensor-data QoS)

pointcloud_map_loader:
  ros__parameters:
    pcd_paths: [../../build/demo/map.pcd]
    frame_id: map
    display_leaf: 0.0        # /map as loaded: the scan matcher builds its NDT map from it
    # A tile directory (ndtloc map tile MAP.pcd --size 20 --out DIR) in pcd_paths is also served on
    # Autoware's /map/get_partial_pointcloud_map and /map/get_differential_pointcloud_map:
    # enable_partial_load: true    # (the default for a tile directory)
    # enable_whole_load: false     # no /map: clients load what is around them

voxel_filter:
  ros__parameters:
    input_topic: /lidar_points
    output_topic: /downsampled_pointcloud
    leaf_size: [1.0, 1.0, 1.0]
    min_range: 2.0
    max_range: 80.0
    base_frame: base_link
    extrinsics: ../../build/demo/drive/extrinsics.yaml
    odometry_topic: /odom    # deskew with the wheels' motion
    reliable: true           # as the driver publishes
    queue_size: 50

ndt_scanmatcher:
  ros__parameters:
    # The daemon's sections and names (config.yaml), nested under ros__parameters (dotted ROS
    # parameter names: ndt.step_size, ...). The clouds come downsampled and deskewed: no filter here.
    input_topic: /downsampled_pointcloud
    reliable: true           # as the voxel_filter publishes
    max_rate_hz: 0.0
    map: {resolution: 1.0}
    frames: {map: map, base_link: base_link}
    odometry: {topic: /odom}
    ground_truth: ../../build/demo/drive/ground_truth.tum
    initial_pose: ground_truth   # or search, gnss, [x, y, z, roll, pitch, yaw] (m, degrees); /initialpose at any time
    ndt: {step_size: 0.1, trans_epsilon: 0.01, max_iterations: 30, threads: 2}
    output: {trajectory: ../../build/demo/nodes_estimate.tum}
    # The map from a differential map service (our pointcloud_map_loader on a tile directory, or
    # Autoware's map_loader) instead of /map: the tiles within radius_m of the vehicle.
    # dynamic_map_loading: true
    # dynamic_map: {service: /map/get_differential_pointcloud_map, radius_m: 150.0, update_distance_m: 20.0, timeout_s: 10.0}
