#include "ndtloc/sim/planar_lidar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "measurement.hpp"
#include "ndtloc/core/pose.hpp"

namespace ndtloc::sim {

LaserScan planar_scan(const RayCaster& world, const Eigen::Isometry3d& start, const Eigen::Isometry3d& end, double stamp,
                      double time, const PlanarLidarOptions& o) {
  if (!(o.fov_deg > 0 && o.fov_deg <= 360) || o.beams < 2 || !(o.rate_hz > 0) || !(o.range_max > o.range_min) ||
      o.range_min < 0)
    throw std::invalid_argument("planar lidar: fov in (0, 360] degrees, at least 2 beams, a positive rate and range_min < range_max");
  LaserScan s;
  s.stamp = stamp;
  const double fov = o.fov_deg * M_PI / 180;
  const bool full = o.fov_deg == 360;
  // A full turn does not measure its first angle twice.
  const double increment = full ? fov / o.beams : fov / (o.beams - 1);
  s.angle_min = static_cast<float>(-fov / 2);
  s.angle_increment = static_cast<float>(increment);
  s.angle_max = static_cast<float>(-fov / 2 + (o.beams - 1) * increment);
  s.scan_time = static_cast<float>(1 / o.rate_hz);
  s.time_increment = static_cast<float>(increment / (2 * M_PI) / o.rate_hz);
  s.range_min = static_cast<float>(o.range_min);
  s.range_max = static_cast<float>(o.range_max);
  s.ranges.resize(static_cast<std::size_t>(o.beams));
  s.intensities.resize(s.ranges.size());
  const double sweep = (o.beams - 1) * static_cast<double>(s.time_increment);
  const detail::ReturnModel model{o.range_max, o.range_noise, o.dropout};
  for (int i = 0; i < o.beams; ++i) {
    const double dt = i * static_cast<double>(s.time_increment);
    const Eigen::Isometry3d sensor = sweep > 0 ? interpolate(start, end, dt / sweep) : start;
    const double a = s.angle_min + i * increment;
    const Eigen::Vector3d beam(std::cos(a), std::sin(a), 0);
    const auto r = detail::measure(world, sensor.translation(), sensor.linear() * beam, model,
                                   detail::mix(detail::mix(o.seed) ^ static_cast<std::uint64_t>(i)),
                                   time + dt);
    float& range = s.ranges[static_cast<std::size_t>(i)];
    if (!r) range = std::numeric_limits<float>::infinity();
    else if (r->range < o.range_min) range = -std::numeric_limits<float>::infinity();
    else range = static_cast<float>(std::min(r->range, o.range_max));
    s.intensities[static_cast<std::size_t>(i)] = r ? static_cast<float>(r->intensity) : 0.0f;
  }
  return s;
}

OccupancyGrid world_footprint(const World& world, double height, double resolution, double margin) {
  if (!(resolution > 0)) throw std::invalid_argument("world footprint: the resolution must be positive");
  // The extent of what stands in the world.
  Eigen::Vector2d lo = Eigen::Vector2d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  auto extend = [&](const Eigen::Vector2d& c, double r) {
    lo = lo.cwiseMin(c - Eigen::Vector2d::Constant(r)), hi = hi.cwiseMax(c + Eigen::Vector2d::Constant(r));
  };
  for (const Box& b : world.boxes)
    if (!b.moving) extend(b.center, 0.5 * b.size.head<2>().norm());
  for (const Cylinder& c : world.cylinders) extend(c.center, c.radius);
  OccupancyGrid f;
  f.resolution = resolution;
  if (!(lo.x() <= hi.x())) return f;  // nothing stands there
  f.origin = lo - Eigen::Vector2d::Constant(margin);
  f.width = static_cast<int>(std::ceil((hi.x() - lo.x() + 2 * margin) / resolution));
  f.height = static_cast<int>(std::ceil((hi.y() - lo.y() + 2 * margin) / resolution));
  if (static_cast<double>(f.width) * f.height > 4e8) throw std::invalid_argument("world footprint: more than 4e8 cells; a coarser resolution");
  f.cells.assign(static_cast<std::size_t>(f.width) * f.height, 0);
  // Each primitive's bounding cells, each cell centre tested against it at the scan height, the
  // primitive grown by half a cell: a cell its surface passes through is occupied, as a SLAM map marks
  // the cell a beam ends in (the cells of a face then have their centres within half a cell of it).
  auto fill = [&](const Eigen::Vector2d& c, double r, auto&& inside) {
    const int x0 = std::max(0, static_cast<int>(std::floor((c.x() - r - f.origin.x()) / resolution)));
    const int x1 = std::min(f.width - 1, static_cast<int>(std::floor((c.x() + r - f.origin.x()) / resolution)));
    const int y0 = std::max(0, static_cast<int>(std::floor((c.y() - r - f.origin.y()) / resolution)));
    const int y1 = std::min(f.height - 1, static_cast<int>(std::floor((c.y() + r - f.origin.y()) / resolution)));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d p = f.origin + resolution * Eigen::Vector2d(x + 0.5, y + 0.5);
        if (inside(p, world.ground.height(p.x(), p.y()) + height)) f.cells[static_cast<std::size_t>(y) * f.width + x] = 100;
      }
  };
  for (const Box& b : world.boxes) {
    if (b.moving) continue;
    const double base = world.ground.height(b.center.x(), b.center.y()) + b.lift;
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    fill(b.center, 0.5 * b.size.head<2>().norm() + resolution, [&](const Eigen::Vector2d& p, double z) {
      const Eigen::Vector2d d = p - b.center;
      const double u = c * d.x() + s * d.y(), v = -s * d.x() + c * d.y();
      return std::abs(u) <= 0.5 * (b.size.x() + resolution) && std::abs(v) <= 0.5 * (b.size.y() + resolution) && z >= base &&
             z <= base + b.size.z();
    });
  }
  for (const Cylinder& cyl : world.cylinders) {
    const double base = world.ground.height(cyl.center.x(), cyl.center.y());
    fill(cyl.center, cyl.radius + resolution, [&](const Eigen::Vector2d& p, double z) {
      return (p - cyl.center).norm() <= cyl.radius + 0.5 * resolution && z >= base && z <= base + cyl.height;
    });
  }
  return f;
}

}  // namespace ndtloc::sim
