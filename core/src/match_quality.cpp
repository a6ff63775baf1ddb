#include "ndtloc/core/match_quality.hpp"

#include <algorithm>
#include <cmath>

#include <Eigen/Eigenvalues>

namespace ndtloc {

double own_points_nvtl(const NdtConstants& constants, int dimensions) {
  return -constants.d1 * std::pow(1.0 + constants.d2, -0.5 * dimensions);
}

double coverage(const NdtResult& r) {
  return r.source_points ? static_cast<double>(r.matched_points) / static_cast<double>(r.source_points) : 0.0;
}

void rate_match(NdtResult& r, const NdtConstants& constants, double resolution, int dimensions) {
  const double own = own_points_nvtl(constants, dimensions);
  r.fit = own > 0 ? r.nvtl / own : 0.0;
  r.sharpness = 0;
  r.weak_axis = Eigen::Vector2d::UnitX();
  const double score = r.transform_probability * static_cast<double>(r.source_points);
  if (!r.covariance_valid || !(score > 0)) return;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e(r.covariance.topLeftCorner<2, 2>());
  const double longest = e.eigenvalues()(1);  // ascending: the weakest axis's variance
  if (!(longest > 0)) return;
  r.weak_axis = e.eigenvectors().col(1);
  // The score falls by 1/2 x' H x along x; along the weakest axis H's curvature is 1/variance.
  r.sharpness = 0.5 * resolution * resolution / longest / score;
}

}  // namespace ndtloc
