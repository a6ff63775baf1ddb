#include "ndtloc/runtime/sensor_scan.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <type_traits>

#include "ndtloc/core/voxel_grid.hpp"

namespace ndtloc::runtime {

// A cloud from /lidar_points as a scan: x, y, z and a per-point time field (offset from the header
// stamp, seconds as float or double, or nanoseconds as an integer, as the ROS drivers write it).
std::optional<SensorScan> scan_of_laser_scan(const LaserScan& scan, std::string& error) {
  error = laser_scan_layout_error(scan);
  if (!error.empty()) return std::nullopt;
  std::vector<Eigen::Vector2f> xy;
  std::vector<float> dt;
  const LaserScanCounts counts = laser_scan_points(scan, xy, &dt);
  if (xy.empty()) {
    error = "no valid reading (" + std::to_string(counts.non_finite) + " not finite, " + std::to_string(counts.out_of_range) +
            " out of range)";
    return std::nullopt;
  }
  SensorScan s;
  const double last = static_cast<double>(scan.time_increment) * static_cast<double>(scan.ranges.size() - 1);
  s.start = scan.stamp;
  s.end = scan.stamp + std::max(0.0, last);
  s.points.reserve(xy.size());
  s.dt.reserve(xy.size());
  for (std::size_t i = 0; i < xy.size(); ++i) {
    s.points.emplace_back(xy[i].x(), xy[i].y(), 0.f);
    s.dt.push_back(static_cast<float>(dt[i] - std::max(0.0, last)));
  }
  return s;
}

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
  // The rows finite_points kept, in its order (float32 x, y, z; other clouds get no per-point fields).
  std::vector<std::size_t> kept;
  if (const auto view = PointView::of(cloud)) {
    kept.reserve(xyz.size());
    for (std::size_t k = 0; k < view->size(); ++k)
      if (view->finite(k)) kept.push_back(k);
  }
  if (kept.size() != xyz.size()) kept.clear();
  std::vector<double> t(xyz.size(), 0.0);
  for (std::size_t j = 0; j < kept.size(); ++j) t[j] = offset[kept[j]];
  double last = 0, first = 0;
  for (const double v : t) last = std::max(last, v), first = std::min(first, v);
  if (last > 1e6) {  // absolute stamps: relative to the header
    for (double& v : t) v -= stamp;
    last -= stamp, first = *std::min_element(t.begin(), t.end());
  }
  // Intensity and ring, when the cloud has them (any numeric type), for the kept rows alike.
  auto finite_column = [&](const char* name, auto& out) {
    const int i = cloud.field_index(name);
    if (i < 0 || kept.empty()) return;
    using Out = typename std::decay_t<decltype(out)>::value_type;
    visit_scalar_type(cloud.fields()[static_cast<std::size_t>(i)].type, [&](auto tag) {
      using T = decltype(tag);
      const auto column = cloud.column<T>(name);
      out.reserve(kept.size());
      for (const std::size_t k : kept) out.push_back(static_cast<Out>(column[k]));
    });
  };
  finite_column("intensity", s.intensity);
  finite_column("ring", s.ring);
  s.points = std::move(xyz);
  s.dt.resize(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) s.dt[k] = static_cast<float>(t[k] - last);
  s.start = stamp + first, s.end = stamp + last;
  s.completed = std::chrono::steady_clock::now();
  return s;
}

void to_base_frame(const SensorScan& scan, const Eigen::Isometry3d& base_from_sensor, double min_range, double max_range,
                   std::vector<Eigen::Vector3f>& points, std::vector<float>& dt) {
  const BaseFrameCrop crop(base_from_sensor, min_range, max_range);
  points.clear();
  dt.clear();
  Eigen::Vector3f moved;
  for (std::size_t i = 0; i < scan.points.size(); ++i)
    if (crop.apply(scan.points[i], moved)) points.push_back(moved), dt.push_back(scan.dt[i]);
}

PointCloud cloud_of_scan(const SensorScan& scan) {
  // velodyne_pointcloud's layout (PointXYZIRT): what RViz, Autoware and LIO packages read.
  const std::size_t n = scan.points.size();
  PointCloud c({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1},
                {"intensity", ScalarType::Float32, 1}, {"ring", ScalarType::UInt16, 1}, {"time", ScalarType::Float32, 1}},
               n);
  auto x = c.column<float>("x"), y = c.column<float>("y"), z = c.column<float>("z"), t = c.column<float>("time");
  auto intensity = c.column<float>("intensity");
  auto ring = c.column<std::uint16_t>("ring");
  const bool has_intensity = scan.intensity.size() == n, has_ring = scan.ring.size() == n;
  for (std::size_t i = 0; i < n; ++i) {
    x[i] = scan.points[i].x(), y[i] = scan.points[i].y(), z[i] = scan.points[i].z(), t[i] = scan.dt[i];
    intensity[i] = has_intensity ? scan.intensity[i] : 0.0f;
    ring[i] = has_ring ? scan.ring[i] : 0;
  }
  return c;
}

}  // namespace ndtloc::runtime
