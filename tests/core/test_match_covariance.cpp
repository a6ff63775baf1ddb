// The covariance modes, and the resampled estimate's parts.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ndtloc/core/match_covariance.hpp"
#include "ndtloc/core/pose.hpp"

namespace ndtloc {
namespace {

TEST(MatchCovariance, ModesReadBackByName) {
  for (const CovarianceMode m : {CovarianceMode::Fixed, CovarianceMode::Laplace, CovarianceMode::Resample})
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

}  // namespace
}  // namespace ndtloc
