// A LiDAR scan as the localizer takes it (sensor-frame points with their firing times), and the
// decoder that makes scans of any native sensor's packets (Velodyne by product id, Ouster by its
// metadata): packets in, whole scans out.
#pragma once

#include <chrono>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/drivers/ouster.hpp"
#include "ndtloc/drivers/scan_assembler.hpp"
#include "ndtloc/drivers/velodyne.hpp"

namespace ndtloc::drivers {

struct SensorScan {
  std::vector<Eigen::Vector3f> points;  // sensor frame, finite
  std::vector<float> dt;                // firing time of each point less `end`, seconds (<= 0)
  // Per point, for /lidar_points (matching needs neither): Velodyne's calibrated intensity or
  // Ouster's signal, and the ring (laser by elevation, 0 the lowest; Ouster's beam row, 0 the
  // highest, as ouster-ros numbers it). Empty for a scan that came without them.
  std::vector<float> intensity;
  std::vector<std::uint16_t> ring;
  bool base_frame = false;              // the points are in the base frame, cropped (ScanDecoderOptions::to_base)
  double start = 0, end = 0;            // first and last firing, seconds since the epoch
  std::uint64_t sequence = 0;           // scans made by the source so far
  std::chrono::steady_clock::time_point completed;  // when the last packet of it was in
};

// The range crop in the sensor frame and the move into the base frame, one point at a time: the
// decoder's while it fills a scan (ScanDecoderOptions::to_base), runtime::to_base_frame's after.
class BaseFrameCrop {
 public:
  BaseFrameCrop(const Eigen::Isometry3d& base_from_sensor, double min_range, double max_range)
      : extrinsic_(base_from_sensor.cast<float>()), min2_(min_range * min_range), max2_(max_range * max_range) {}
  // False for a point outside [min_range, max_range] of the sensor; else `out` is it in the base frame.
  bool apply(const Eigen::Vector3f& p, Eigen::Vector3f& out) const {
    const double r2 = p.squaredNorm();
    if (r2 < min2_ || r2 > max2_) return false;
    out = extrinsic_ * p;
    return true;
  }

 private:
  Eigen::Isometry3f extrinsic_;
  double min2_, max2_;
};

struct ScanDecoderOptions {
  std::string sensor = "auto";     // auto (Velodyne by product id), vlp16, vlp32c, ..., ouster
  std::string calibration;         // Velodyne calibration YAML (default: the model's built-in one)
  std::string metadata;            // Ouster metadata JSON (required for ouster)
  double cut_azimuth = 0;          // Velodyne: where one rotation ends, degrees
  bool point_fields = true;        // fill SensorScan::intensity and ring (a matcher needs neither)
  // Applied while each scan is filled, so its points are copied once (the daemon's, whose matcher
  // wants base_link points).
  std::optional<BaseFrameCrop> to_base;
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
  void emit(const Scan& scan, std::vector<SensorScan>& done);
  void emit(const OusterFrame& frame, std::vector<SensorScan>& done);
  // One point into the scan being emitted, cropped and moved as the options say.
  void append(SensorScan& s, const Eigen::Vector3f& p, float dt, float intensity, std::uint16_t ring) const;
  void reserve(SensorScan& s, std::size_t n) const;

  ScanDecoderOptions options_;
  std::unique_ptr<VelodyneDecoder> velodyne_;
  std::unique_ptr<OusterDecoder> ouster_;
  ScanAssembler assembler_;
  std::vector<LidarPoint> points_;
  std::vector<Scan> scans_;
  std::vector<OusterFrame> frames_;
  std::map<std::string, std::uint64_t> skipped_;
  std::uint64_t packets_ = 0, sequence_ = 0;
};

}  // namespace ndtloc::drivers
