#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <vector>

#include "ndtloc/core/match_quality.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/ndt_score.hpp"
#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/prediction_uncertainty.hpp"
#include "ndtloc/core/scan_matcher.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

TEST(MatchQuality, OwnPointsNvtlIsTheMeanScoreOfPointsDrawnFromTheGaussians) {
  // E[exp(-d2/2 m)] for m ~ chi-square(D) is (1 + d2)^(-D/2): checked against a sample.
  const NdtConstants k = ndt_constants(1.0, 0.55);
  std::mt19937 rng(7);
  std::chi_squared_distribution<double> chi3(3.0);
  double sum = 0;
  const int n = 200000;
  for (int i = 0; i < n; ++i) sum += -k.d1 * std::exp(-0.5 * k.d2 * chi3(rng));
  EXPECT_NEAR(own_points_nvtl(k, 3), sum / n, 0.01);
  EXPECT_NEAR(own_points_nvtl(k, 3), 1.293, 0.001);  // at 1 m voxels, outlier ratio 0.55
  // The 2-D cells' own scale.
  EXPECT_NEAR(own_points_nvtl(ndt_constants(0.5, 0.55, 2), 2), 0.677, 0.001);
}

TEST(MatchQuality, AScanOfTheMapFitsAboutOneAndIsSharpAtItsPoseNotOffIt) {
  const std::vector<Eigen::Vector3f> world = finite_points(testing::make_town_block_cloud());
  NdtMapOptions m;
  m.resolution = 1.0;
  const NdtPyramid maps = NdtPyramid::of(NdtMap::build(world, m));
  VoxelGridOptions f;
  f.leaf = Eigen::Vector3d::Constant(0.5);
  const std::vector<Eigen::Vector3f> scan = voxel_grid(world, f);
  const NdtRegistration ndt;
  NdtResult right = ndt.align(maps.finest(), scan, Eigen::Isometry3d::Identity());
  EXPECT_GT(right.fit, 0.8);
  EXPECT_LT(right.fit, 1.4);
  EXPECT_GT(right.sharpness, 0.8);
  const ScanMatcher matcher(ndt, maps);
  matcher.rate_contrast(scan, right);
  EXPECT_GT(right.contrast, 0.05);
  // The same scan held 3 m off (one evaluation, no ascent): it fits clearly worse (0.60 against 0.99
  // here: the ground still lies on the ground).
  NdtOptions still;
  still.max_iterations = 0;
  const NdtResult off = NdtRegistration(still).align(maps.finest(), scan, pose_from_vector((Vector6d() << 3, 0, 0, 0, 0, 0).finished()));
  EXPECT_LT(off.fit, 0.7 * right.fit);
}

TEST(PredictionUncertainty, GrowsWithTimeAndWithWhatTheMotionModelDoesNotKnow) {
  const MotionNoise n;
  const PredictionSigma at0 = prediction_sigma(n, MotionSource::ConstantVelocity, 0, 0.1);
  EXPECT_DOUBLE_EQ(at0.position, n.match_sigma);
  EXPECT_DOUBLE_EQ(at0.yaw, n.match_sigma_yaw);
  double previous = 0;
  for (double t : {0.1, 0.5, 1.0, 5.0}) {
    const double odometry = prediction_sigma(n, MotionSource::Odometry, t, 0.1).position;
    const double velocity = prediction_sigma(n, MotionSource::ConstantVelocity, t, 0.1).position;
    const double none = prediction_sigma(n, MotionSource::None, t, 0).position;
    EXPECT_LT(odometry, velocity) << t;
    EXPECT_LT(velocity, none) << t;
    EXPECT_GT(velocity, previous) << t;
    previous = velocity;
    EXPECT_LT(prediction_sigma(n, MotionSource::ConstantVelocity, t, 0.1).vertical, velocity) << t;
  }
  // A velocity from matches a second apart knows less of the acceleration since.
  EXPECT_GT(prediction_sigma(n, MotionSource::ConstantVelocity, 0.5, 1.0).position,
            prediction_sigma(n, MotionSource::ConstantVelocity, 0.5, 0.1).position);
  // The extrapolation stops where the position's sigma reaches the limit.
  for (const MotionSource s : {MotionSource::Odometry, MotionSource::ConstantVelocity, MotionSource::None}) {
    const double t = extrapolation_limit(n, s, 0.1, 10.0);
    EXPECT_NEAR(prediction_sigma(n, s, t, 0.1).position, 10.0, 1e-9);
  }
}

}  // namespace
}  // namespace ndtloc
