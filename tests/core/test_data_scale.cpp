#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ndtloc/core/data_scale.hpp"

namespace ndtloc {
namespace {

// Points on the walls and floor of a box room (x, y in [-h, h], z in [0, 2.5]), `spacing` apart.
std::vector<Eigen::Vector3f> room(float h, float spacing) {
  std::vector<Eigen::Vector3f> pts;
  for (float a = -h; a <= h; a += spacing)
    for (float z = 0; z <= 2.5f; z += spacing) {
      pts.emplace_back(a, -h, z), pts.emplace_back(a, h, z), pts.emplace_back(-h, a, z), pts.emplace_back(h, a, z);
    }
  for (float x = -h; x <= h; x += spacing)
    for (float y = -h; y <= h; y += spacing) pts.emplace_back(x, y, 0.0f);
  return pts;
}

// A ring of returns at `reach` metres around the origin, 2 m up.
std::vector<Eigen::Vector3f> ring(float reach, int n) {
  std::vector<Eigen::Vector3f> pts;
  for (int i = 0; i < n; ++i) {
    const double a = 2 * M_PI * i / n;
    pts.emplace_back(static_cast<float>(reach * std::cos(a)), static_cast<float>(reach * std::sin(a)), 2.0f);
  }
  return pts;
}

TEST(DataScale, ARoomsScanGetsWhatItsMapCarriesAStreetsAHundredthOfItsReach) {
  // A room 12 m across, its map at a 0.2 m leaf: the reach (~8.5 m) asks for a tenth of a metre, the
  // floor of 0.25; at 0.25 m a voxel holds one or two map points, at 0.5 m six to nine.
  const std::vector<Eigen::Vector3f> indoor = room(6.0f, 0.2f);
  const DataScale in = data_scale(room(6.0f, 0.1f), indoor);
  EXPECT_GT(in.scan_reach, 8.0);  // towards the corners, 8.49 m
  EXPECT_LE(in.scan_reach, 6 * std::sqrt(2.0));
  EXPECT_EQ(in.from_reach, kMinDataScale);
  EXPECT_EQ(in.resolution, 0.5);
  EXPECT_GE(in.map_share, 2.0 / 3.0);
  EXPECT_LT(share_in_gaussians(indoor, 0.25, 6), 2.0 / 3.0);

  // A scan reaching 100 m over a map that carries 1 m voxels: 1 m; reaching 140 m (a hundredth
  // 1.4 m, 1 m in logarithms) still 1 m, 300 m 2 m.
  const std::vector<Eigen::Vector3f> street = room(60.0f, 0.2f);
  EXPECT_EQ(data_scale(ring(100.0f, 1000), street).resolution, 1.0);
  EXPECT_EQ(data_scale(ring(140.0f, 1000), street).resolution, 1.0);
  EXPECT_EQ(data_scale(ring(300.0f, 1000), street).resolution, 2.0);
  // The 99th percentile: a hundredth of the returns far off do not set the reach.
  std::vector<Eigen::Vector3f> scan = ring(100.0f, 1000);
  for (int i = 0; i < 5; ++i) scan.emplace_back(900.0f, 0.0f, 0.0f);
  EXPECT_NEAR(data_scale(scan, street).scan_reach, 100.0, 0.01);
}

TEST(DataScale, ASparseMapIsMatchedNoFinerThanItCarriesAndNothingGivesTheDefault) {
  // Map points 1 m apart: no voxel up to 2 m gathers six on most surfaces; 2 m is the coarsest.
  const DataScale sparse = data_scale(ring(100.0f, 1000), room(60.0f, 1.0f));
  EXPECT_EQ(sparse.from_reach, 1.0);
  EXPECT_EQ(sparse.resolution, kMaxDataScale);
  EXPECT_EQ(data_scale({}, room(6.0f, 0.2f)).resolution, 1.0);
  EXPECT_EQ(data_scale(ring(50.0f, 100), std::vector<Eigen::Vector3f>{}).resolution, 1.0);
}

}  // namespace
}  // namespace ndtloc
