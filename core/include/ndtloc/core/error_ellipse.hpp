// What the pose's covariance says of its horizontal error, as Autoware's localization_error_monitor
// reads it: the ellipse `scale` standard deviations out (3 there), its long radius and its extent
// across the vehicle (base_link's y axis: the lateral position a lane keeper needs), and the
// direction of its long axis - the weak direction of a degenerate view (a corridor's length), which a
// filter can take from odometry instead.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ndtloc {

struct ErrorEllipse {
  double long_radius = 0;   // metres: scale * sqrt(largest eigenvalue of the (x, y) block)
  double short_radius = 0;  // metres: scale * sqrt(smallest)
  double lateral = 0;       // metres: scale * the standard deviation along base_link's y axis
  double long_axis = 0;     // radians: the long axis's direction in the map, in (-pi/2, pi/2]
};

// From a covariance over (x, y, z, rotations) and the pose it belongs to (its heading sets the
// lateral direction).
ErrorEllipse error_ellipse(const Eigen::Matrix<double, 6, 6>& covariance, const Eigen::Isometry3d& pose,
                           double scale = 3.0);

}  // namespace ndtloc
