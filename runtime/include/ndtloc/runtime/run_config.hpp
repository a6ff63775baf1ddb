// The daemon's configuration (`ndtloc run --config FILE`), one YAML file: the map, the packet source,
// frames and extrinsics, the initial pose, filtering, NDT and the localizer's checks, real-time limits,
// outputs. Relative paths are relative to the file's directory.
#pragma once

#include <cstdint>
#include <optional>
#include <span>
#include <string>

#include <Eigen/Geometry>

#include "ndtloc/core/localizer.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/runtime/fusion_config.hpp"
#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/runtime/session_options.hpp"
#include "ndtloc/runtime/tile_loader.hpp"

namespace ndtloc::runtime {

// A filter of the daemon's fusion section: robot_localization's keys (an instance inline, or every
// filter section of a ROS 2 parameter file), and where its estimate goes.
struct DaemonFusionConfig {
  std::string name;  // the section's (ekf_local, ...): names its diagnostics
  FusionConfig config;
  std::string odometry_topic = "/odometry/filtered", acceleration_topic = "/accel/filtered";
  // TUM of every estimate published (world_frame <- base_link), streamed, with the standard
  // deviations sd_x, sd_y, sd_z (m) and sd_yaw (rad) of its covariance.
  std::string trajectory;
};

// Every filter section of a robot_localization parameter file (ekf_node's, ukf_node's), with our
// keys odometry_topic, acceleration_topic and trajectory taken out of the unknown ones. Throws
// std::runtime_error naming the file when it has none.
std::vector<DaemonFusionConfig> read_fusion_parameter_file(const std::string& file);

// The daemon's configuration: a matcher session's options and what only the daemon has (the map
// file, the packet source, the mount, outputs and DDS).
struct RunConfig : SessionOptions {
  std::string file;  // this configuration's path

  std::string map_pcd;             // map.pcd (or map.path): a PCD, a tiled map's directory or a compiled MAP.ndt
  double map_display_leaf = 0.5;  // /map is published downsampled to this (0: as loaded)
  // map.tiles: a compiled map's tiles loaded around the car (absent: the whole map at once).
  std::optional<TileLoadOptions> map_tiles;

  std::string source = "pcap";    // pcap | udp | topic | scans | bag
  std::string pcap;
  std::string scans, scan_times;  // scans: a folder of .pcd / KITTI .bin and its times ("": its times.txt)
  std::string bag, bag_topic;     // bag: a recording and its cloud or packet topic
  double speed = 1.0;             // pcap, scans, bag: factor of real time; 0 = as fast as possible (nothing dropped)
  bool loop = false;              // pcap: again from the start when it ends, until stopped (the clock goes back: a soak)
  std::uint16_t port = 0;         // udp: 0 = the sensor's default
  std::string lidar_topic = "/lidar_points";  // topic: PointCloud2 with a per-point time field
  bool reliable = false;          // topic: reliable, deep history (a replay that must lose nothing);
                                  // else sensor-data QoS (best effort), as ROS drivers publish
  ScanDecoderOptions decoder;

  // base_link -> sensor comes from one of: base_to_sensor, an extrinsics file, a URDF's fixed joints
  // (all of which the daemon then publishes on /tf_static), or /tf_static.
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  std::string extrinsics_file;      // read when the daemon starts (it may be generated first)
  std::string urdf_file;
  bool extrinsics_from_tf = false;

  VoxelGridOptions filter;               // leaf, range crop (in the sensor frame)
  // map.resolution(s) or filter.leaf given: `localize` derives neither from the data (data_scale.hpp).
  bool scale_given = false;
  bool deskew = true;

  // The fusion section: filters fed in-process by the NDT pose (its topic, /localized_pose), the
  // odometry and IMU sources above (by their topics; a CSV reads as /odom and /imu) and, replaying a
  // bag, its other topics. Readings without a covariance (the CSVs) get these standard deviations.
  std::vector<DaemonFusionConfig> fusion;
  io::CsvStddev csv_stddev;  // odometry.speed_stddev, yaw_rate_stddev; imu.gyro_stddev, accel_stddev

  std::string report_json;               // `ndtloc eval --json` of the estimate (needs ground_truth)
  bool print_scans = true;

  bool dds = true;
  std::string node_name = "ndtloc";

  // The browser viewer (and Foxglove's WebSocket) on one port, fed from the daemon's own topics:
  // on when the `viewer` section is there (viewer.enabled: false turns it off). Needs dds.
  bool viewer = false;
  std::string viewer_listen = "127.0.0.1:8765";  // viewer.listen: loopback unless the user opens it
  double viewer_map_leaf = 0.5;                 // viewer.map_leaf: /map thinned for the page, metres
  double viewer_score_resolution = 1.0;         // viewer.score_resolution: the NDT voxels the scan is coloured by

  // A recording replayed (which may then run as fast as possible) rather than a live sensor.
  bool replays() const { return source == "pcap" || source == "scans" || source == "bag"; }
};

// Throws std::runtime_error naming the file and the key that is wrong. Without `need_source` the
// file may leave out the map and the source (`ndtloc localize` gives them on its command line).
RunConfig read_run_config(const std::string& path, bool need_source = true);
// A node's session options from its ROS parameters (the same sections and names as the daemon's
// file). Throws std::runtime_error naming the file, the node and the parameter.
class RosParameters;
SessionOptions read_session_options(const RosParameters& parameters);

// [x, y, z, roll, pitch, yaw] in metres and degrees, as configuration files and the command line
// write poses, to the engine's metres and radians. `v` holds six numbers.
Vector6d pose_vector_from_degrees(std::span<const double> v);

// base_link -> sensor from an extrinsics file as `ndtloc sim drive` writes it (x y z in metres,
// roll pitch yaw in degrees; child_frame). Throws std::runtime_error naming the file.
Eigen::Isometry3d read_extrinsics(const std::string& path, std::string* child_frame = nullptr);

}  // namespace ndtloc::runtime
