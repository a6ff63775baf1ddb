// Scans as the runtime passes them on: message stamps, a PointCloud2 as a scan and back, a scan in
// the base frame. (Packets to scans: drivers/scan_decoder.hpp.)
#pragma once

#include <chrono>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/laser_scan.hpp"
#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/core/stamp.hpp"
#include "ndtloc/drivers/scan_decoder.hpp"

namespace ndtloc::runtime {

using ndtloc::as_message_time;
using ndtloc::from_ns;
using ndtloc::to_ns;

// Scans and their decoding are the drivers': the runtime's names for them.
using drivers::BaseFrameCrop;
using drivers::ScanDecoder;
using drivers::ScanDecoderOptions;
using drivers::SensorScan;

// A cloud (from /lidar_points) as a scan: x, y, z and a per-point time field ("time", "t",
// "timestamp": offsets from `stamp` in seconds as float or double, or nanoseconds as an integer, as
// the ROS drivers write them; absolute seconds are recognised). nullopt and `error` for a cloud
// without finite points.
std::optional<SensorScan> scan_of_cloud(const PointCloud& cloud, double stamp, std::string& error);
// A planar scanner's sweep (sensor_msgs/LaserScan) as a scan: its valid readings as points (x, y, 0)
// in the scanner's frame, each timed from its beam (stamp + i * time_increment), the scan ending at
// its last beam. nullopt and `error` for a malformed layout (core's laser_scan_layout_error) or a
// sweep without a valid reading.
std::optional<SensorScan> scan_of_laser_scan(const LaserScan& scan, std::string& error);
// The scan as a cloud for /lidar_points stamped at the scan's end: x, y, z, intensity (float32),
// ring (uint16) and time (float32 seconds from `end`, <= 0), velodyne_pointcloud's PointXYZIRT
// layout (zeros where the scan has no intensity or ring). scan_of_cloud reads intensity and ring back.
PointCloud cloud_of_scan(const SensorScan& scan);

// The scan's points within [min_range, max_range] of the sensor, in the base frame, with their times.
void to_base_frame(const SensorScan& scan, const Eigen::Isometry3d& base_from_sensor, double min_range, double max_range,
                   std::vector<Eigen::Vector3f>& points, std::vector<float>& dt);

}  // namespace ndtloc::runtime
