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
#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/runtime/session_options.hpp"

namespace ndtloc::runtime {

// The daemon's configuration: a matcher session's options and what only the daemon has (the map
// file, the packet source, the mount, outputs and DDS).
struct RunConfig : SessionOptions {
  std::string file;  // this configuration's path

  std::string map_pcd;
  double map_display_leaf = 0.5;  // /map is published downsampled to this (0: as loaded)

  std::string source = "pcap";    // pcap | udp | topic | scans | bag
  std::string pcap;
  std::string scans, scan_times;  // scans: a folder of .pcd / KITTI .bin and its times ("": its times.txt)
  std::string bag, bag_topic;     // bag: a recording and its cloud or packet topic
  double speed = 1.0;             // pcap, scans, bag: factor of real time; 0 = as fast as possible (nothing dropped)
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
  bool deskew = true;

  std::string report_json;               // `ndtloc eval --json` of the estimate (needs ground_truth)
  bool print_scans = true;

  bool dds = true;
  std::string node_name = "ndtloc";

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
