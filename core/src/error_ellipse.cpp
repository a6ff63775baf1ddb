#include "ndtloc/core/error_ellipse.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace ndtloc {

ErrorEllipse error_ellipse(const Eigen::Matrix<double, 6, 6>& covariance, const Eigen::Isometry3d& pose,
                           double scale) {
  const Eigen::Matrix2d xy = covariance.topLeftCorner<2, 2>();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e(xy);
  ErrorEllipse out;
  if (e.info() != Eigen::Success || !xy.allFinite()) {
    out.long_radius = out.short_radius = out.lateral = INFINITY;
    return out;
  }
  const Eigen::Vector2d lambda = e.eigenvalues();  // ascending
  out.long_radius = scale * std::sqrt(std::max(0.0, lambda(1)));
  out.short_radius = scale * std::sqrt(std::max(0.0, lambda(0)));
  Eigen::Vector2d axis = e.eigenvectors().col(1);
  if (axis.x() < 0 || (axis.x() == 0 && axis.y() < 0)) axis = -axis;
  out.long_axis = std::atan2(axis.y(), axis.x());
  // base_link's y axis on the ground plane: the variance of the position along it.
  Eigen::Vector2d across = pose.linear().col(1).head<2>();
  const double n = across.norm();
  across = n > 1e-9 ? Eigen::Vector2d(across / n) : Eigen::Vector2d::UnitY();
  out.lateral = scale * std::sqrt(std::max(0.0, across.dot(xy * across)));
  return out;
}

}  // namespace ndtloc
