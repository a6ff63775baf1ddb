// A vehicle driving a route of waypoints: the path with its corners rounded into arcs, a speed profile
// that accelerates, brakes and slows for turns within set limits, and the base_link pose on the
// ground (its height, and pitch and roll from the ground's slope under it).
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/sim/world.hpp"

namespace ndtloc::sim {

struct RouteOptions {
  double speed = 8.0;               // m/s, cruising
  double acceleration = 1.5;        // m/s^2, both ways
  double lateral_acceleration = 2;  // m/s^2 in turns
  double corner_radius = 8;         // m, at most (less where segments are short)
  double rate = 200;                // poses per second in the trajectory
  double start_time = 0;            // seconds
};

// Throws std::invalid_argument for fewer than two distinct waypoints or non-positive limits. The
// drive stops at the last waypoint, or at `duration` seconds if that comes first (0: no limit).
Trajectory drive_route(const World& world, const std::vector<Eigen::Vector2d>& waypoints, const RouteOptions& options,
                       double duration = 0);

// A route file's waypoints (`waypoints: [[x, y], ...]`), and its speed, acceleration,
// lateral_acceleration and corner_radius into `options` where it gives them. Throws
// std::runtime_error naming the file and the entry that is wrong.
std::vector<Eigen::Vector2d> read_route(const std::string& path, RouteOptions& options);

}  // namespace ndtloc::sim
