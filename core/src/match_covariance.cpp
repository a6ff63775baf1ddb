#include "ndtloc/core/match_covariance.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>


namespace ndtloc {

std::string_view to_string(CovarianceMode mode) {
  switch (mode) {
    case CovarianceMode::Fixed: return "fixed";
    case CovarianceMode::Laplace: return "laplace";
    case CovarianceMode::Resample: return "resample";
    case CovarianceMode::MultiNdt: return "multi_ndt";
    case CovarianceMode::MultiNdtScore: return "multi_ndt_score";
  }
  return "?";
}

std::optional<CovarianceMode> parse_covariance_mode(std::string_view name) {
  for (const CovarianceMode m : {CovarianceMode::Fixed, CovarianceMode::Laplace, CovarianceMode::Resample,
                                 CovarianceMode::MultiNdt, CovarianceMode::MultiNdtScore})
    if (name == to_string(m)) return m;
  return std::nullopt;
}

Vector6d pose_difference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::AngleAxisd turn(b.linear() * a.linear().transpose());
  Vector6d d;
  d << b.translation() - a.translation(), turn.angle() * turn.axis();
  return d;
}

std::array<Eigen::Vector2d, 6> multi_ndt_starts(const NdtResult& match) {
  Eigen::Matrix2d axes = Eigen::Matrix2d::Identity();
  const Eigen::Matrix2d xy = match.covariance.topLeftCorner<2, 2>();
  if (match.covariance_valid && xy.allFinite()) {
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e(xy);
    axes.col(0) = e.eigenvectors().col(1), axes.col(1) = e.eigenvectors().col(0);  // long, then short
  }
  const Eigen::Vector2d here = match.pose.translation().head<2>();
  const double offsets[6][2] = {{0, 0.5}, {0, -0.5}, {0.5, 0}, {-0.5, 0}, {1, 0}, {-1, 0}};
  std::array<Eigen::Vector2d, 6> starts;
  for (std::size_t i = 0; i < starts.size(); ++i) starts[i] = here + axes * Eigen::Vector2d(offsets[i][0], offsets[i][1]);
  return starts;
}

Eigen::Matrix2d spread_of(std::span<const Eigen::Vector2d> positions) {
  if (positions.size() < 2) return Eigen::Matrix2d::Zero();
  Eigen::Vector2d mean = Eigen::Vector2d::Zero();
  for (const Eigen::Vector2d& p : positions) mean += p;
  mean /= static_cast<double>(positions.size());
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (const Eigen::Vector2d& p : positions) c += (p - mean) * (p - mean).transpose();
  return c / static_cast<double>(positions.size() - 1);
}

Eigen::Matrix2d score_weighted_spread(const Eigen::Vector2d& at, std::span<const Eigen::Vector2d> starts,
                                      std::span<const double> scores, double score_at_match, double temperature) {
  if (!(score_at_match > 0) || !(temperature > 0)) return Eigen::Matrix2d::Zero();
  double total = 1;  // the match itself: exp(0), at zero offset
  Eigen::Matrix2d c = Eigen::Matrix2d::Zero();
  for (std::size_t i = 0; i < starts.size() && i < scores.size(); ++i) {
    const double w = std::exp((scores[i] / score_at_match - 1) / temperature);
    const Eigen::Vector2d d = starts[i] - at;
    c += w * d * d.transpose(), total += w;
  }
  return c / total;
}

Matrix6d with_horizontal(const Matrix6d& covariance, const Eigen::Matrix2d& xy) {
  Matrix6d c = covariance;
  c.topRows<2>().setZero(), c.leftCols<2>().setZero();
  c.topLeftCorner<2, 2>() = xy;
  return c;
}

Matrix6d resampled_covariance(const NdtResult& match, const Eigen::Isometry3d& resampled) {
  if (!match.covariance_valid) return match.covariance;
  const Vector6d d = pose_difference(match.pose, resampled);
  if (!d.allFinite()) return match.covariance;
  return match.covariance + 0.5 * d * d.transpose();
}

}  // namespace ndtloc
