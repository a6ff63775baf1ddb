// A LiDAR scan as the localizer takes it: sensor-frame points with their firing times, from any of
// the native drivers (Velodyne, Ouster) or a PointCloud2. Packets in, whole scans out.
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

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/drivers/ouster.hpp"
#include "ndtloc/drivers/scan_assembler.hpp"
#include "ndtloc/drivers/velodyne.hpp"

namespace ndtloc::runtime {

// Stamps as messages carry them (integer nanoseconds) and as the pipeline computes with them
// (seconds). The daemon rounds its own stamps through these as a message would, so that the same
// data through the node processes gives the same numbers bit for bit.
inline std::int64_t to_ns(double seconds) { return static_cast<std::int64_t>(std::llround(seconds * 1e9)); }
inline double from_ns(std::int64_t ns) { return static_cast<double>(ns) * 1e-9; }
inline double as_message_time(double seconds) { return from_ns(to_ns(seconds)); }

struct SensorScan {
  std::vector<Eigen::Vector3f> points;  // sensor frame, finite
  std::vector<float> dt;                // firing time of each point less `end`, seconds (<= 0)
  double start = 0, end = 0;            // first and last firing, seconds since the epoch
  std::uint64_t sequence = 0;           // scans made by the source so far
  std::chrono::steady_clock::time_point completed;  // when the last packet of it was in
};

// A cloud (from /lidar_points) as a scan: x, y, z and a per-point time field ("time", "t",
// "timestamp": offsets from `stamp` in seconds as float or double, or nanoseconds as an integer, as
// the ROS drivers write them; absolute seconds are recognised). nullopt and `error` for a cloud
// without finite points.
std::optional<SensorScan> scan_of_cloud(const PointCloud& cloud, double stamp, std::string& error);
// The scan as a cloud of x, y, z and "time" (float32 seconds from `end`, <= 0), for /lidar_points
// stamped at the scan's end.
PointCloud cloud_of_scan(const SensorScan& scan);

// The scan's points within [min_range, max_range] of the sensor, in the base frame, with their times.
void to_base_frame(const SensorScan& scan, const Eigen::Isometry3d& base_from_sensor, double min_range, double max_range,
                   std::vector<Eigen::Vector3f>& points, std::vector<float>& dt);

struct ScanDecoderOptions {
  std::string sensor = "auto";     // auto (Velodyne by product id), vlp16, vlp32c, ..., ouster
  std::string calibration;         // Velodyne calibration YAML (default: the model's built-in one)
  std::string metadata;            // Ouster metadata JSON (required for ouster)
  double cut_azimuth = 0;          // Velodyne: where one rotation ends, degrees
};

// Decodes packets into scans. Bad packets are counted by reason and skipped, never thrown.
class ScanDecoder {
 public:
  // Throws std::runtime_error for a configuration it cannot work with (no metadata for Ouster, an
  // unknown sensor name, an unreadable calibration file).
  explicit ScanDecoder(ScanDecoderOptions options);
  ~ScanDecoder();

  bool ouster() const { return ouster_ != nullptr; }
  // The UDP port the sensor sends lidar packets to (2368 or the metadata's).
  std::uint16_t lidar_port() const;
  // Adds one UDP payload received at capture_ns; scans it completes are appended to `done`.
  void add(std::span<const std::byte> payload, std::int64_t capture_ns, std::vector<SensorScan>& done);
  // The scan in progress, when it is at least half a rotation (the end of a capture).
  std::optional<SensorScan> flush();
  const std::map<std::string, std::uint64_t>& skipped() const { return skipped_; }
  std::uint64_t packets() const { return packets_; }

 private:
  void emit(const drivers::Scan& scan, std::vector<SensorScan>& done);
  void emit(const drivers::OusterFrame& frame, std::vector<SensorScan>& done);

  ScanDecoderOptions options_;
  std::unique_ptr<drivers::VelodyneDecoder> velodyne_;
  std::unique_ptr<drivers::OusterDecoder> ouster_;
  drivers::ScanAssembler assembler_;
  std::vector<drivers::LidarPoint> points_;
  std::vector<drivers::Scan> scans_;
  std::vector<drivers::OusterFrame> frames_;
  std::map<std::string, std::uint64_t> skipped_;
  std::uint64_t packets_ = 0, sequence_ = 0;
};

}  // namespace ndtloc::runtime
