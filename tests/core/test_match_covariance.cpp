// The covariance modes, and the resampled estimate's parts.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ndtloc/core/match_covariance.hpp"
#include "ndtloc/core/pose.hpp"

namespace ndtloc {
namespace {

TEST(MatchCovariance, ModesReadBackByName) {
  for (const CovarianceMode m : {CovarianceMode::Fixed, CovarianceMode::Laplace, CovarianceMode::Resample,
                                 CovarianceMode::MultiNdt, CovarianceMode::MultiNdtScore})
    EXPECT_EQ(parse_covariance_mode(to_string(m)), m);
  EXPECT_FALSE(parse_covariance_mode("sandwich"));
}

TEST(MatchCovariance, PoseDifferenceIsTheMoveAndTheTurnInTheMapsAxes) {
  const Eigen::Isometry3d a = pose_from_vector((Vector6d() << 10, -4, 1, 0.02, -0.01, 1.3).finished());
  Eigen::Isometry3d b = a;
  b.translation() += Eigen::Vector3d(0.03, -0.02, 0.01);
  b.linear() = Eigen::AngleAxisd(0.004, Eigen::Vector3d::UnitZ()).toRotationMatrix() * a.linear();
  const Vector6d d = pose_difference(a, b);
  EXPECT_LT((d.head<3>() - Eigen::Vector3d(0.03, -0.02, 0.01)).norm(), 1e-12);
  EXPECT_LT((d.tail<3>() - Eigen::Vector3d(0, 0, 0.004)).norm(), 1e-12);
  EXPECT_LT(pose_difference(a, a).norm(), 1e-12);
}

// Two draws of an error of covariance S differ by one of 2 S: half the outer product is added.
TEST(MatchCovariance, TheResampledOptimumWidensTheLaplaceCovarianceAlongItsMove) {
  NdtResult match;
  match.reason = StopReason::Converged;
  match.covariance = Matrix6d::Identity() * 1e-6;
  match.covariance_valid = true;
  Eigen::Isometry3d again = match.pose;
  again.translation() = Eigen::Vector3d(0.004, 0.003, 0);
  const Matrix6d c = resampled_covariance(match, again);
  EXPECT_NEAR(c(0, 0), 1e-6 + 0.5 * 0.004 * 0.004, 1e-15);
  EXPECT_NEAR(c(0, 1), 0.5 * 0.004 * 0.003, 1e-15);
  EXPECT_NEAR(c(1, 1), 1e-6 + 0.5 * 0.003 * 0.003, 1e-15);
  EXPECT_NEAR(c(5, 5), 1e-6, 1e-15);
  // A match without a valid covariance keeps what it has.
  match.covariance_valid = false;
  EXPECT_EQ(resampled_covariance(match, again), match.covariance);
}

// Autoware's starts lie along the Laplace ellipse's axes: a covariance long along the map's y axis
// puts the +-0.5 and +-1 m starts on y, the short ones on x.
TEST(MatchCovariance, MultiNdtStartsFollowTheEllipsesAxes) {
  NdtResult match;
  match.pose.translation() = Eigen::Vector3d(10, 20, 0);
  match.covariance = Matrix6d::Identity() * 1e-4;
  match.covariance(1, 1) = 4e-4;
  match.covariance_valid = true;
  const auto starts = multi_ndt_starts(match);
  for (const Eigen::Vector2d& s : starts) {
    const Eigen::Vector2d d = s - Eigen::Vector2d(10, 20);
    EXPECT_NEAR(std::min(std::abs(d.x()), std::abs(d.y())), 0.0, 1e-12);
  }
  EXPECT_NEAR(std::abs((starts[4] - Eigen::Vector2d(10, 20)).y()), 1.0, 1e-12);  // (1, 0) on the long axis
  EXPECT_NEAR(std::abs((starts[0] - Eigen::Vector2d(10, 20)).x()), 0.5, 1e-12);  // (0, 0.5) on the short one
}

TEST(MatchCovariance, MultiNdtSpreadAndScoreWeightsAreTheirSecondMoments) {
  // Matches that all came back to the pose: no spread; two that stayed 1 m off along x: some.
  std::vector<Eigen::Vector2d> found(7, Eigen::Vector2d(1, 2));
  EXPECT_NEAR(spread_of(found).norm(), 0.0, 1e-12);
  found[0].x() += 1, found[1].x() -= 1;
  const Eigen::Matrix2d s = spread_of(found);
  EXPECT_NEAR(s(0, 0), 2.0 / 6, 1e-12);
  EXPECT_NEAR(s(1, 1), 0.0, 1e-12);
  // Starts scoring as well as the match weigh as much as it does; a start that scores nothing
  // (temperature 0.1: exp(-10)) barely counts.
  const Eigen::Vector2d at(0, 0);
  const std::vector<Eigen::Vector2d> starts = {{1, 0}, {0, 1}};
  const std::vector<double> as_good = {5, 5}, one_poor = {5, 0};
  const Eigen::Matrix2d even = score_weighted_spread(at, starts, as_good, 5, 0.1);
  EXPECT_NEAR(even(0, 0), 1.0 / 3, 1e-12);
  EXPECT_NEAR(even(1, 1), 1.0 / 3, 1e-12);
  const Eigen::Matrix2d poor = score_weighted_spread(at, starts, one_poor, 5, 0.1);
  EXPECT_NEAR(poor(0, 0), 0.5, 1e-4);
  EXPECT_LT(poor(1, 1), 1e-4);
  // The horizontal block replaced, its cross terms with the rest dropped.
  Matrix6d c = Matrix6d::Constant(0.01) + Matrix6d::Identity();
  const Matrix6d h = with_horizontal(c, even);
  EXPECT_EQ(Eigen::Matrix2d(h.topLeftCorner<2, 2>()), even);
  EXPECT_EQ(h(0, 5), 0.0);
  EXPECT_EQ(h(5, 5), c(5, 5));
}

}  // namespace
}  // namespace ndtloc
