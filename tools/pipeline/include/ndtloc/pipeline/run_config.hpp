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
#include "ndtloc/pipeline/sensor_scan.hpp"

namespace ndtloc::pipeline {

// A simulated drive to make when the map or the capture is not there yet (the bundled demo).
struct GenerateConfig {
  bool enabled = false;
  std::string world, route;
  std::string sensor = "vlp32c";
  double duration = 60, map_spacing = 0.2;
  std::uint64_t seed = 1;
  std::string drive_dir;  // where packets.pcap, ground_truth.tum, extrinsics.yaml go
};

struct RunConfig {
  std::string file;  // this configuration's path

  std::string map_pcd;
  NdtMapOptions map;
  double map_display_leaf = 0.5;  // /map is published downsampled to this (0: as loaded)
  GenerateConfig generate;

  std::string source = "pcap";    // pcap | udp | topic
  std::string pcap;
  double speed = 1.0;             // pcap: factor of real time; 0 = as fast as possible (nothing dropped)
  std::uint16_t port = 0;         // udp: 0 = the sensor's default
  std::string lidar_topic = "/lidar_points";  // topic: PointCloud2 with a per-point time field
  bool reliable = false;          // topic: reliable, deep history (a replay that must lose nothing);
                                  // else sensor-data QoS (best effort), as ROS drivers publish
  ScanDecoderOptions decoder;

  // REP-105 frames. base_link -> sensor comes from one of: base_to_sensor, an extrinsics file, a
  // URDF's fixed joints (all of which the daemon then publishes on /tf_static), or /tf_static.
  std::string map_frame = "map", odom_frame = "odom", base_frame = "base_link", sensor_frame = "velodyne";
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  std::string extrinsics_file;      // read when the daemon starts (it may be generated first)
  std::string urdf_file;
  bool extrinsics_from_tf = false;
  // /tf carries map -> odom instead of map -> base_link: an odometry source owns odom -> base_link.
  bool publish_map_to_odom = false;

  std::string odometry_csv;              // t,speed,yaw_rate (as `ndtloc sim drive` writes): replayed
  std::string odometry_topic;            // nav_msgs/Odometry (twist in base_link): live
  bool odometry_from_tf = false;         // odom -> base_link on /tf (a wheel-odometry node's)
  double odometry_wait_ms = 50;          // live odometry: how long a scan waits for the samples covering it
  // A gyro: its angular velocity over each scan predicts and deskews the rotation (the linear part
  // stays the wheel odometry's, or the constant-velocity model's).
  std::string imu_csv;                   // as `ndtloc sim drive` writes it: replayed
  std::string imu_topic;                 // sensor_msgs/Imu: live
  std::string imu_frame;                 // the gyro's frame (default base_link); else from the URDF or /tf_static

  std::optional<Vector6d> initial_pose;  // x y z (m) roll pitch yaw (rad)
  bool initial_pose_from_ground_truth = false;
  std::string ground_truth;              // TUM, to report errors against (optional)

  VoxelGridOptions filter;               // leaf, range crop (in the sensor frame)
  LocalizerOptions localizer;
  bool deskew = true;

  std::size_t queue = 2;                 // scans waiting for the matcher; the oldest goes when full
  double deadline_ms = 100;              // a scan whose match finishes later is counted late
  int threads = 2;                       // NDT threads

  std::string trajectory_out;            // TUM with latency_ms, iterations, nvtl, state columns
  std::string report_json;               // `ndtloc eval --json` of the estimate (needs ground_truth)
  bool print_scans = true;

  bool dds = true;
  std::string node_name = "ndtloc";
};

// Throws std::runtime_error naming the file and the key that is wrong.
RunConfig read_run_config(const std::string& path);

// [x, y, z, roll, pitch, yaw] in metres and degrees, as configuration files and the command line
// write poses, to the engine's metres and radians. `v` holds six numbers.
Vector6d pose_vector_from_degrees(std::span<const double> v);

// base_link -> sensor from an extrinsics file as `ndtloc sim drive` writes it (x y z in metres,
// roll pitch yaw in degrees; child_frame). Throws std::runtime_error naming the file.
Eigen::Isometry3d read_extrinsics(const std::string& path, std::string* child_frame = nullptr);

}  // namespace ndtloc::pipeline
