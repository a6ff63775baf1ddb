// An Ouster (OS1-64, OS1-128) driven through a World: each column of the frame measured at its own
// time from the sensor pose of that instant, every pixel along the ray the decoder's look-up table
// gives it (beam azimuth and altitude, the beam origin's offset), packed into the metadata's profile.
#pragma once

#include <cstdint>
#include <functional>
#include <span>

#include <Eigen/Geometry>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/drivers/ouster.hpp"
#include "ndtloc/sim/raycast.hpp"

namespace ndtloc::sim {

struct OusterSimOptions {
  drivers::OusterMetadata metadata;  // e.g. sim::simulated_ouster_metadata("os1-64", 1024, 10)
  Eigen::Isometry3d base_from_sensor = Eigen::Isometry3d::Identity();  // to the sensor frame (os_sensor)
  double max_range = 100;     // metres
  double range_noise = 0.0;   // metres, standard deviation
  double dropout = 0.0;       // probability that a return is lost
  double beam_divergence = 0.0;  // radians, full angle: mixed pixels at depth edges (0: none)
  std::uint64_t seed = 1;
};

// Measures whole frames from t0 (frame 0 starts there) until t1 and calls
// `on_packet(packet, capture_time_ns)` for each lidar packet, in order; the column timestamps are
// nanoseconds since the epoch. Deterministic for a seed, on any number of threads. Throws
// std::invalid_argument when the trajectory does not cover [t0, t1] or the profile is not encoded.
void simulate_ouster(const RayCaster& world, const Trajectory& base, const OusterSimOptions& options, double t0,
                     double t1, const std::function<void(std::span<const std::byte>, std::int64_t)>& on_packet);

}  // namespace ndtloc::sim
