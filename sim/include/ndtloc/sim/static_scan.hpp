// One scan from a standing vehicle, and poses to take such scans at: what a global localization
// test needs (a car that boots somewhere, not a drive).
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/sim/raycast.hpp"

namespace ndtloc::sim {

// A narrow-field solid-state scanner (as Livox's Avia): two wedge prisms turning at rates with no
// common period (Risley prisms) steer one beam along a rosette that never repeats, covering a cone
// about the sensor's x axis more densely the longer it integrates.
struct RosettePattern {
  double fov_deg = 70.4;          // the cone's full angle
  double points_per_s = 240000;
  double frame_s = 0.1;           // a scan's integration time
};

struct StaticScanOptions {
  drivers::VelodyneModel model = drivers::VelodyneModel::VLP32C;
  std::optional<RosettePattern> rosette;  // instead of the model's spinning lasers
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();
  double azimuth_step_deg = 0.2;  // 600 rpm
  double max_range = 100;
  double range_noise = 0.01;
  double dropout = 0;             // probability that a return is lost
  double beam_divergence = 0;     // radians, full angle: mixed pixels at depth edges (0: none)
  double min_range = 2.0;         // the car itself is not seen
  double time = 0;                // seconds into the world's motion: the movers' places, the prisms' phase
  std::uint64_t seed = 1;
};

// Every laser at every azimuth step (or the rosette's frame) from `map_from_base`, with the moving
// boxes where they are at `time`. The returns in base_link. Throws std::invalid_argument for a model
// without fixed angles.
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
