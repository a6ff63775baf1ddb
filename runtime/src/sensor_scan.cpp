#include "ndtloc/runtime/sensor_scan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "ndtloc/core/voxel_grid.hpp"

namespace ndtloc::runtime {

// A cloud from /lidar_points as a scan: x, y, z and a per-point time field (offset from the header
// stamp, seconds as float or double, or nanoseconds as an integer, as the ROS drivers write it).
std::optional<SensorScan> scan_of_cloud(const PointCloud& cloud, double stamp, std::string& error) {
  std::vector<Eigen::Vector3f> xyz = finite_points(cloud);
  if (xyz.empty()) {
    error = "a cloud without finite x, y, z points";
    return std::nullopt;
  }
  SensorScan s;
  std::vector<double> offset(cloud.size(), 0.0);
  for (const char* name : {"time", "t", "timestamp", "time_stamp"}) {
    const int i = cloud.field_index(name);
    if (i < 0) continue;
    const ScalarType type = cloud.fields()[static_cast<std::size_t>(i)].type;
    visit_scalar_type(type, [&](auto tag) {
      using T = decltype(tag);
      const auto column = cloud.column<T>(name);
      const double scale = std::is_floating_point_v<T> ? 1.0 : 1e-9;
      for (std::size_t k = 0; k < cloud.size(); ++k) offset[k] = static_cast<double>(column[k]) * scale;
    });
    break;
  }
  // Keep the times of the finite points only, in the same order as finite_points.
  const auto x = cloud.column<float>("x"), y = cloud.column<float>("y"), z = cloud.column<float>("z");
  std::vector<double> t;
  t.reserve(xyz.size());
  if (!x.empty()) {
    for (std::size_t k = 0; k < cloud.size(); ++k)
      if (std::isfinite(x[k]) && std::isfinite(y[k]) && std::isfinite(z[k])) t.push_back(offset[k]);
  } else {
    t.assign(xyz.size(), 0.0);
  }
  if (t.size() != xyz.size()) t.assign(xyz.size(), 0.0);
  double last = 0, first = 0;
  for (const double v : t) last = std::max(last, v), first = std::min(first, v);
  if (last > 1e6) {  // absolute stamps: relative to the header
    for (double& v : t) v -= stamp;
    last -= stamp, first = *std::min_element(t.begin(), t.end());
  }
  s.points = std::move(xyz);
  s.dt.resize(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) s.dt[k] = static_cast<float>(t[k] - last);
  s.start = stamp + first, s.end = stamp + last;
  s.completed = std::chrono::steady_clock::now();
  return s;
}

void to_base_frame(const SensorScan& scan, const Eigen::Isometry3d& base_from_sensor, double min_range, double max_range,
                   std::vector<Eigen::Vector3f>& points, std::vector<float>& dt) {
  const Eigen::Isometry3f extrinsic = base_from_sensor.cast<float>();
  const double min2 = min_range * min_range, max2 = max_range * max_range;
  points.clear();
  dt.clear();
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    const double r2 = scan.points[i].squaredNorm();
    if (r2 < min2 || r2 > max2) continue;
    points.push_back(extrinsic * scan.points[i]);
    dt.push_back(scan.dt[i]);
  }
}

PointCloud cloud_of_scan(const SensorScan& scan) {
  PointCloud c({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1},
                {"time", ScalarType::Float32, 1}},
               scan.points.size());
  auto x = c.column<float>("x"), y = c.column<float>("y"), z = c.column<float>("z"), t = c.column<float>("time");
  for (std::size_t i = 0; i < scan.points.size(); ++i)
    x[i] = scan.points[i].x(), y[i] = scan.points[i].y(), z[i] = scan.points[i].z(), t[i] = scan.dt[i];
  return c;
}

ScanDecoder::ScanDecoder(ScanDecoderOptions options) : options_(std::move(options)), assembler_(options_.cut_azimuth) {
  if (options_.sensor == "ouster" || !options_.metadata.empty()) {
    if (options_.metadata.empty()) throw std::runtime_error("an Ouster source needs its metadata JSON");
    ouster_ = std::make_unique<drivers::OusterDecoder>(drivers::read_ouster_metadata(options_.metadata));
  } else if (options_.sensor != "auto" && !drivers::parse_velodyne_model(options_.sensor)) {
    throw std::runtime_error("sensor '" + options_.sensor + "': not a model ndtloc decodes");
  }
}

ScanDecoder::~ScanDecoder() = default;

std::uint16_t ScanDecoder::lidar_port() const { return ouster_ ? ouster_->metadata().udp_port_lidar : 2368; }

void ScanDecoder::add(std::span<const std::byte> payload, std::int64_t capture_ns, std::vector<SensorScan>& done) {
  ++packets_;
  if (ouster_) {
    frames_.clear();
    const auto e = ouster_->add(payload, frames_);
    if (e != drivers::OusterPacketError::kNone) ++skipped_[std::string(to_string(e))];
    for (auto& f : frames_) {
      emit(f, done);
      ouster_->recycle(std::move(f));
    }
    return;
  }
  const auto info = drivers::VelodyneDecoder::info(payload);
  if (!info) {
    ++skipped_[std::string(to_string(drivers::PacketError::kWrongSize))];
    return;
  }
  if (!velodyne_) {
    const auto model = drivers::velodyne_model_for(options_.sensor, info->product_id);
    if (!model) {
      ++skipped_["unknown_product_id"];
      return;
    }
    velodyne_ = std::make_unique<drivers::VelodyneDecoder>(
        *model, drivers::velodyne_calibration_for(*model, options_.calibration), drivers::ReturnSelection::Strongest);
  }
  points_.clear();
  const double hour = drivers::velodyne_hour_base(static_cast<double>(capture_ns) * 1e-9, info->top_of_hour_us);
  const auto e = velodyne_->decode(payload, hour, points_);
  if (e != drivers::PacketError::kNone) {
    ++skipped_[std::string(to_string(e))];
    return;
  }
  scans_.clear();
  assembler_.add(points_, scans_);
  for (const auto& s : scans_) emit(s, done);
}

void ScanDecoder::emit(const drivers::Scan& scan, std::vector<SensorScan>& done) {
  if (scan.partial || scan.points.empty()) return;  // a stream's first, cut-short rotation
  SensorScan& s = done.emplace_back();
  s.start = scan.start, s.end = scan.end;
  s.points.reserve(scan.points.size());
  s.dt.reserve(scan.points.size());
  for (const auto& p : scan.points) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z) || p.distance <= 0) continue;
    s.points.emplace_back(p.x, p.y, p.z);
    s.dt.push_back(static_cast<float>(p.stamp - scan.end));
  }
  s.sequence = sequence_++;
  s.completed = std::chrono::steady_clock::now();
}

void ScanDecoder::emit(const drivers::OusterFrame& f, std::vector<SensorScan>& done) {
  if (f.columns_received < f.width / 2) return;  // too little of a frame to match
  SensorScan& s = done.emplace_back();
  std::uint64_t first = 0, last = 0;
  for (const std::uint64_t t : f.timestamp)
    if (t) first = first ? std::min(first, t) : t, last = std::max(last, t);
  s.start = static_cast<double>(first) * 1e-9, s.end = static_cast<double>(last) * 1e-9;
  s.points.reserve(f.width * f.height);
  s.dt.reserve(f.width * f.height);
  for (std::size_t u = 0; u < f.height; ++u)
    for (std::size_t v = 0; v < f.width; ++v) {
      const std::uint32_t r = f.range[u * f.width + v];
      if (r == 0 || f.timestamp[v] == 0) continue;
      const auto p = ouster_->xyz(u, v, r);
      s.points.emplace_back(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2]));
      s.dt.push_back(static_cast<float>(static_cast<double>(static_cast<std::int64_t>(f.timestamp[v] - last)) * 1e-9));
    }
  s.sequence = sequence_++;
  s.completed = std::chrono::steady_clock::now();
}

std::optional<SensorScan> ScanDecoder::flush() {
  std::vector<SensorScan> done;
  if (ouster_) {
    if (auto f = ouster_->flush()) emit(*f, done);
  } else if (auto s = assembler_.flush()) {
    // The end of a capture: keep the last rotation if it is most of one.
    if (s->end - s->start > 0.05) {
      s->partial = false;
      emit(*s, done);
    }
  }
  if (done.empty()) return std::nullopt;
  return std::move(done.front());
}

}  // namespace ndtloc::runtime
