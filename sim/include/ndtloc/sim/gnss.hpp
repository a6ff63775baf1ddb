// What a GNSS receiver would have reported along a trajectory: fixes of the antenna (at base_link)
// in the world's frame, with white noise, a slowly wandering bias (atmosphere, orbits), outages
// (no fix) and multipath jumps (a wrong position whose reported accuracy stays as good, the trap a
// filter's gate must catch). Deterministic by seed. Positions only: the tools turn them into
// latitude and longitude with the world's datum.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/trajectory.hpp"

namespace ndtloc::sim {

struct GnssSample {
  double t = 0;
  Eigen::Vector3d position{0, 0, 0};  // world frame (ENU at the datum), m
  int status = 0;                     // 0 fix, -1 no fix (sensor_msgs/NavSatStatus)
  double sigma_horizontal = 0, sigma_vertical = 0;  // what the receiver reports (1 sigma, m)
  bool multipath = false;             // the position is off by a jump (the report does not say so)
};

struct GnssNoise {
  double rate = 5;                                // fixes a second
  double sigma_horizontal = 0.5, sigma_vertical = 1.0;
  double bias_walk = 0.02;                        // m per sqrt(s), per axis
  double outage_every_s = 0, outage_s = 0;        // an outage of outage_s every outage_every_s (0: none)
  double multipath_per_minute = 0;                // jumps a minute
  double multipath_m = 6, multipath_s = 3;        // how far and how long
};

// Fixes at `rate` over the trajectory's span.
std::vector<GnssSample> simulate_gnss(const Trajectory& base, const GnssNoise& noise, std::uint64_t seed);

}  // namespace ndtloc::sim
