// The rigid planar transform (yaw and translation, no scale) that best lays one track on another in
// least squares: the heading between a map's frame and an earth frame from the vehicle's estimated
// track and its GNSS fixes, so that no magnetometer is needed. Closed form (the 2-D case of
// Umeyama 1991, eq. 39-42: the rotation from the cross-covariance of the centred points).
#pragma once

#include <span>

#include <Eigen/Geometry>

namespace ndtloc::fusion {

struct PlanarAlignment {
  double yaw = 0;                                     // to_from = Rz(yaw) from + translation
  Eigen::Vector2d translation = Eigen::Vector2d::Zero();
  double rms = 0;                                     // of the residuals after alignment
  double extent = 0;                                  // largest distance of a `from` point from their centroid
  int pairs = 0;
  Eigen::Isometry3d transform(double z = 0) const;    // as a 3-D transform (z offset `z`)
};

// from[i] and to[i] are the same place in two frames. Fewer than two pairs: yaw 0, translation of
// the centroids.
PlanarAlignment align_tracks(std::span<const Eigen::Vector2d> from, std::span<const Eigen::Vector2d> to);

}  // namespace ndtloc::fusion
