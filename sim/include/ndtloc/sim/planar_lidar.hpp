// A planar LiDAR (one ring: a 2-D laser scanner, as most indoor robots carry) in a simulated world,
// and the world's footprint at the scanner's height as an occupancy grid (what map_server serves).
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/laser_scan.hpp"
#include "ndtloc/core/occupancy_grid.hpp"
#include "ndtloc/sim/raycast.hpp"

namespace ndtloc::sim {

struct PlanarLidarOptions {
  double fov_deg = 360;       // the field of view, centred on the sensor's x axis (270 and 360 are typical)
  int beams = 720;            // readings over the field of view
  double rate_hz = 10;        // rotations a second
  double range_min = 0.1;     // metres
  double range_max = 30;
  double range_noise = 0.01;  // metres, standard deviation
  double dropout = 0;         // probability that a reading is lost (+Inf)
  std::uint64_t seed = 1;     // of the noise: a drive gives each scan its own
};

// One scan, beam i at angle angle_min + i * angle_increment counter-clockwise from the sensor's x axis
// in its x-y plane, measured at stamp + i * time_increment while the sensor moves from `start` to
// `end` (the same pose twice: standing). `time` is the drive's time at the first beam (where the
// moving boxes are). No return: +Inf; closer than range_min: -Inf (REP 117). Throws
// std::invalid_argument for options that make no scan.
LaserScan planar_scan(const RayCaster& world, const Eigen::Isometry3d& start, const Eigen::Isometry3d& end, double stamp,
                      double time, const PlanarLidarOptions& options);

// The world at `height` above its ground (boxes and cylinders there; not the moving boxes, not the
// foliage) as an occupancy grid of `resolution`: 100 for a cell a surface passes through or that lies
// inside, 0 free, covering what stands in the world plus `margin` metres (empty when nothing stands).
OccupancyGrid world_footprint(const World& world, double height, double resolution, double margin = 1.0);

}  // namespace ndtloc::sim
