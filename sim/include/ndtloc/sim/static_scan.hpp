// One scan from a standing vehicle, and poses to take such scans at: what a global localization
// test needs (a car that boots somewhere, not a drive).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/sim/raycast.hpp"

namespace ndtloc::sim {

struct StaticScanOptions {
  drivers::VelodyneModel model = drivers::VelodyneModel::VLP32C;
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  double azimuth_step_deg = 0.2;  // 600 rpm
  double max_range = 100;
  double range_noise = 0.01;
  double min_range = 2.0;         // the car itself is not seen
  std::uint64_t seed = 1;
};

// Every laser at every azimuth step from `map_from_base`, with the moving boxes where they are at
// time 0. The returns in base_link. Throws std::invalid_argument for a model without fixed angles.
std::vector<Eigen::Vector3f> static_scan(const RayCaster& world, const Eigen::Isometry3d& map_from_base,
                                         const StaticScanOptions& options);

// Where a vehicle may stand (on the ground, levelled by its slope, facing any way), drawn with a
// seed: `on_road` of them along `roads` (poses of a drive: a random one of them, turned by a random
// yaw), `off_road` elsewhere in the ground's extent - at least `clearance` metres from every road
// pose, with nothing overhead.
struct StandingPoses {
  std::vector<Eigen::Isometry3d> on_road, off_road;
};
StandingPoses draw_standing_poses(const RayCaster& world, const Trajectory& roads, int on_road, int off_road,
                                  std::uint64_t seed, double clearance = 8.0);

}  // namespace ndtloc::sim
