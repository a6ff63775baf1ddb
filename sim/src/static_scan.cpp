#include "ndtloc/sim/static_scan.hpp"

#include <cmath>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "measurement.hpp"

namespace ndtloc::sim {
using detail::mix;
using detail::unit;

namespace {

// The rosette's beam at `t` seconds, in the sensor's frame: each prism deflects it by a quarter of
// the field of view, the two turning at rates whose ratio is no simple fraction.
Eigen::Vector3d rosette_beam(const RosettePattern& r, double t) {
  constexpr double kRate1 = 2 * M_PI * 113.7, kRate2 = -2 * M_PI * 71.3;  // rad/s
  const double deflection = r.fov_deg * M_PI / 180 / 4;
  const double az = deflection * (std::cos(kRate1 * t) + std::cos(kRate2 * t));
  const double el = deflection * (std::sin(kRate1 * t) + std::sin(kRate2 * t));
  return {std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el)};
}

// Each beam of a scan, and the key of its random stream.
struct Beam {
  Eigen::Vector3d direction;
  std::uint64_t key;
};

std::vector<Beam> beams_of(const StaticScanOptions& o) {
  std::vector<Beam> beams;
  if (o.rosette) {
    const auto n = static_cast<std::size_t>(std::lround(o.rosette->points_per_s * o.rosette->frame_s));
    beams.reserve(n);
    for (std::size_t i = 0; i < n; ++i)
      beams.push_back({rosette_beam(*o.rosette, o.time + static_cast<double>(i) / o.rosette->points_per_s), mix(o.seed ^ (std::uint64_t{i} << 8))});
    return beams;
  }
  const auto calibration = drivers::default_velodyne_calibration(o.model);
  if (!calibration) throw std::invalid_argument("static scan: " + std::string(drivers::to_string(o.model)) + " has no fixed angles");
  const auto steps = static_cast<std::size_t>(std::lround(360.0 / o.azimuth_step_deg));
  beams.reserve(steps * calibration->lasers.size());
  for (std::size_t k = 0; k < steps; ++k) {
    const double alpha = static_cast<double>(k) * o.azimuth_step_deg * M_PI / 180;
    for (std::size_t j = 0; j < calibration->lasers.size(); ++j) {
      const drivers::VelodyneLaser& l = calibration->lasers[j];
      beams.push_back({{l.cos_vertical * std::cos(alpha), -l.cos_vertical * std::sin(alpha), l.sin_vertical},
                       mix(o.seed ^ (std::uint64_t{k} << 8) ^ j)});
    }
  }
  return beams;
}

}  // namespace

std::vector<Eigen::Vector3f> static_scan(const RayCaster& world, const Eigen::Isometry3d& map_from_base,
                                         const StaticScanOptions& o) {
  const std::vector<Beam> beams = beams_of(o);
  const Eigen::Isometry3d sensor = map_from_base * o.base_from_sensor;
  const detail::ReturnModel returns{o.max_range, o.range_noise, o.dropout, o.beam_divergence};
  std::vector<Eigen::Vector3f> hits(beams.size(), Eigen::Vector3f::Constant(NAN));
  tbb::parallel_for(std::size_t{0}, beams.size(), [&](std::size_t i) {
    const Eigen::Vector3d& beam = beams[i].direction;
    if (const auto r = detail::measure(world, sensor.translation(), sensor.linear() * beam, returns, beams[i].key, o.time);
        r && r->range >= o.min_range)
      hits[i] = (o.base_from_sensor * (beam * r->range)).cast<float>();
  });
  std::vector<Eigen::Vector3f> out;
  for (const Eigen::Vector3f& p : hits)
    if (p.allFinite()) out.push_back(p);
  return out;
}

namespace {

// base_link on the ground at (x, y) facing `yaw`, pitched and rolled by the slope under it.
Eigen::Isometry3d standing(const World& world, double x, double y, double yaw) {
  constexpr double h = 1.0;  // metres over which the slope is taken
  const Ground& g = world.ground;
  const Eigen::Vector3d dx(2 * h, 0, g.height(x + h, y) - g.height(x - h, y));
  const Eigen::Vector3d dy(0, 2 * h, g.height(x, y + h) - g.height(x, y - h));
  const Eigen::Vector3d up = dx.cross(dy).normalized();
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), up).toRotationMatrix() *
                  Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  pose.translation() = Eigen::Vector3d(x, y, g.height(x, y));
  return pose;
}

}  // namespace

StandingPoses draw_standing_poses(const RayCaster& world, const Trajectory& roads, int on_road, int off_road,
                                  std::uint64_t seed, double clearance) {
  if (roads.poses.empty() && on_road > 0) throw std::invalid_argument("standing poses: no road poses to draw from");
  StandingPoses out;
  std::uint64_t key = mix(seed);
  const auto uniform = [&] { return unit(key++); };
  for (int i = 0; i < on_road; ++i) {
    const auto k = static_cast<std::size_t>(uniform() * static_cast<double>(roads.poses.size()));
    const Eigen::Vector3d p = roads.poses[std::min(k, roads.poses.size() - 1)].pose.translation();
    out.on_road.push_back(standing(world.world(), p.x(), p.y(), (2 * uniform() - 1) * M_PI));
  }
  const Ground& g = world.world().ground;
  for (int tries = 0; static_cast<int>(out.off_road.size()) < off_road; ++tries) {
    if (tries > 100000) throw std::invalid_argument("standing poses: no room off the roads");
    const double x = g.min.x() + 5 + uniform() * (g.max.x() - g.min.x() - 10);
    const double y = g.min.y() + 5 + uniform() * (g.max.y() - g.min.y() - 10);
    const double yaw = (2 * uniform() - 1) * M_PI;
    bool near_road = false;
    for (const StampedPose& r : roads.poses)
      if ((r.pose.translation().head<2>() - Eigen::Vector2d(x, y)).norm() < clearance) {
        near_road = true;
        break;
      }
    if (near_road) continue;
    // Nothing overhead or around: the first thing a ray from above meets is the ground, and so for
    // rays from 3 m up to 2.5 m around.
    const double z = g.height(x, y);
    const auto down = world.cast(Eigen::Vector3d(x, y, z + 60), -Eigen::Vector3d::UnitZ(), 100);
    if (!down || down->surface != Hit::Ground) continue;
    bool clear = true;
    for (int a = 0; a < 8 && clear; ++a) {
      const Eigen::Vector3d d(std::cos(a * M_PI / 4), std::sin(a * M_PI / 4), 0);
      if (world.cast(Eigen::Vector3d(x, y, z + 1.0), d, 2.5)) clear = false;
    }
    if (clear) out.off_road.push_back(standing(world.world(), x, y, yaw));
  }
  return out;
}

}  // namespace ndtloc::sim
