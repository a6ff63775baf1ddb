#include "ndtloc/core/match_covariance.hpp"

#include <Eigen/Geometry>


namespace ndtloc {

std::string_view to_string(CovarianceMode mode) {
  switch (mode) {
    case CovarianceMode::Fixed: return "fixed";
    case CovarianceMode::Laplace: return "laplace";
    case CovarianceMode::Resample: return "resample";
  }
  return "?";
}

std::optional<CovarianceMode> parse_covariance_mode(std::string_view name) {
  for (const CovarianceMode m : {CovarianceMode::Fixed, CovarianceMode::Laplace, CovarianceMode::Resample})
    if (name == to_string(m)) return m;
  return std::nullopt;
}

Vector6d pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd turn(b.linear() * a.linear().transpose());
  Vector6d d;
  d << b.translation() - a.translation(), turn.angle() * turn.axis();
  return d;
}

Matrix6d resampled_covariance(const NdtResult& match, const Eigen::Isometry3d& resampled) {
  if (!match.covariance_valid) return match.covariance;
  const Vector6d d = pose_difference(match.pose, resampled);
  if (!d.allFinite()) return match.covariance;
  return match.covariance + 0.5 * d * d.transpose();
}

}  // namespace ndtloc
