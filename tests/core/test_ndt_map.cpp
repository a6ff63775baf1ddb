#include <gtest/gtest.h>

#include <limits>
#include <random>

#include <Eigen/Eigenvalues>

#include "ndtloc/core/line_search.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/point_view.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

TEST(NdtMap, GaussiansAndEigenvalueFloor) {
  // A flat patch in voxel (0,0,0): z constant, so the covariance is singular until eq. 6.11 lifts it.
  std::vector<Eigen::Vector3f> pts;
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.1f, 0.9f);
  for (int i = 0; i < 200; ++i) pts.push_back({u(rng), u(rng), 0.5f});
  for (int i = 0; i < 5; ++i) pts.push_back({3.5f, 3.5f, 3.5f + 0.01f * i});  // too few points
  const NdtMap map = NdtMap::build(pts);
  ASSERT_EQ(map.size(), 1u);
  EXPECT_EQ(map.point_count(0), 200u);
  EXPECT_EQ(map.coord(0), (VoxelCoord{0, 0, 0}));
  EXPECT_NEAR(map.voxel(0).mean.z(), 0.5, 1e-7);
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(map.covariance(0));
  EXPECT_NEAR(eig.eigenvalues()[0], 0.01 * eig.eigenvalues()[2], 1e-12);
  EXPECT_LT((map.covariance(0) * map.voxel(0).inverse_covariance - Eigen::Matrix3d::Identity()).norm(), 1e-9);
  EXPECT_GE(map.find(voxel_key(0, 0, 0)), 0);
  EXPECT_EQ(map.find(voxel_key(3, 3, 3)), -1);
  EXPECT_GT(map.bytes_per_voxel(), sizeof(NdtVoxel));
}

TEST(NdtMap, NeighbourSearchModes) {
  // A 5x5x5 block of voxels, each with a Gaussian.
  std::vector<Eigen::Vector3f> pts;
  std::mt19937 rng(4);
  std::uniform_real_distribution<float> u(0.05f, 0.95f);
  for (int x = 0; x < 5; ++x)
    for (int y = 0; y < 5; ++y)
      for (int z = 0; z < 5; ++z)
        for (int k = 0; k < 10; ++k) pts.push_back({x + u(rng), y + u(rng), z + u(rng)});
  const NdtMap map = NdtMap::build(pts);
  ASSERT_EQ(map.size(), 125u);
  const Eigen::Vector3d centre(2.5, 2.5, 2.5), corner(0.5, 0.5, 0.5);
  auto count = [&](const Eigen::Vector3d& p, NeighbourSearch s) {
    int n = 0;
    map.for_each_neighbour(p, s, [&](const NdtVoxel&) { ++n; });
    return n;
  };
  EXPECT_EQ(count(centre, NeighbourSearch::Direct1), 1);
  EXPECT_EQ(count(centre, NeighbourSearch::Direct7), 7);
  EXPECT_EQ(count(centre, NeighbourSearch::Direct27), 27);
  EXPECT_EQ(count(corner, NeighbourSearch::Direct7), 4);
  EXPECT_EQ(count(corner, NeighbourSearch::Direct27), 8);
  // RADIUS: every mean within one resolution.
  int within = 0;
  for (std::size_t i = 0; i < map.size(); ++i) within += (map.voxel(i).mean - centre).norm() < 1.0;
  EXPECT_EQ(count(centre, NeighbourSearch::Radius), within);
  EXPECT_EQ(count(Eigen::Vector3d(NAN, 0, 0), NeighbourSearch::Direct7), 0);
  EXPECT_EQ(count(Eigen::Vector3d(1e12, 0, 0), NeighbourSearch::Direct27), 0);
  EXPECT_EQ(count(Eigen::Vector3d(NAN, 0, 0), NeighbourSearch::Radius), 0);
}

TEST(NdtMap, BuildIsDeterministicAndRejectsBadResolution) {
  std::vector<Eigen::Vector3f> pts;
  std::mt19937 rng(9);
  std::uniform_real_distribution<float> u(-20, 20);
  for (int i = 0; i < 50000; ++i) pts.push_back({u(rng), u(rng), u(rng) * 0.1f});
  const NdtMap a = NdtMap::build(pts), b = NdtMap::build(pts);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a.voxel(i).mean, b.voxel(i).mean);
    EXPECT_EQ(a.voxel(i).inverse_covariance, b.voxel(i).inverse_covariance);
  }
  NdtMapOptions o;
  o.resolution = 0;
  EXPECT_THROW(NdtMap::build(pts, o), std::invalid_argument);
  EXPECT_TRUE(NdtMap::build({}).empty());
}

// Moré & Thuente's first test function, phi(a) = -a / (a^2 + beta), minimum at sqrt(beta).
TEST(LineSearch, FindsAStrongWolfeStep) {
  const double beta = 2.0;
  auto phi = [&](double a) {
    return LineSearchSample{-a / (a * a + beta), (a * a - beta) / ((a * a + beta) * (a * a + beta))};
  };
  LineSearchOptions o;
  o.step_max = 10;
  o.ftol = 1e-3;
  o.gtol = 0.1;
  for (double start : {1e-3, 1e-1, 1.0, 10.0}) {
    double last = -1;
    const LineSearchResult r = more_thuente([&](double a) { last = a; return phi(a); }, start, phi(0), o);
    EXPECT_TRUE(r.wolfe) << start;
    EXPECT_EQ(last, r.step);
    EXPECT_LE(r.evaluations, 10);
    EXPECT_LE(std::abs(phi(r.step).df), o.gtol * std::abs(phi(0).df));
    // From 10 the first trial already satisfies both conditions (as in Moré & Thuente's table 1).
    if (start <= 1.0) { EXPECT_NEAR(r.step, std::sqrt(beta), 0.5); }
  }
}

}  // namespace
}  // namespace ndtloc

namespace ndtloc {
namespace {

// A cloud's own float columns, NaN rows and all, give the map and the voxel grid that its finite
// points copied out give - bit for bit: the rows left out are the non-finite ones, the rest are
// summed in the same order.
TEST(PointView, ColumnsOfACloudBuildWhatItsFinitePointsBuild) {
  PointCloud cloud = testing::make_town_block_cloud();
  auto x = cloud.column<float>("x");
  for (std::size_t i = 0; i < cloud.size(); i += 97) x[i] = std::numeric_limits<float>::quiet_NaN();
  const std::vector<Eigen::Vector3f> finite = finite_points(cloud);
  const auto view = PointView::of(cloud);
  ASSERT_TRUE(view);
  ASSERT_GT(view->size(), finite.size());
  NdtMapOptions m;
  m.resolution = 1.0;
  const NdtMap from_view = NdtMap::build(*view, m), from_points = NdtMap::build(finite, m);
  ASSERT_EQ(from_view.size(), from_points.size());
  ASSERT_GT(from_view.size(), 1000u);
  for (std::size_t v = 0; v < from_view.size(); ++v) {
    ASSERT_EQ(from_view.voxel(v).mean, from_points.voxel(v).mean) << v;
    ASSERT_EQ(from_view.covariance(v), from_points.covariance(v)) << v;
  }
  VoxelGridOptions g;
  g.leaf = Eigen::Vector3d::Constant(0.5);
  EXPECT_EQ(voxel_grid(*view, g), voxel_grid(finite, g));
  // A view of a Vector3f array reads the same points as the array.
  const PointView strided(finite);
  ASSERT_EQ(strided.size(), finite.size());
  for (std::size_t i = 0; i < finite.size(); i += 1000) EXPECT_EQ(strided[i], finite[i]);
  // Not float32: no view (finite_points converts).
  PointCloud doubles({{"x", ScalarType::Float64, 1}, {"y", ScalarType::Float64, 1}, {"z", ScalarType::Float64, 1}}, 3);
  EXPECT_FALSE(PointView::of(doubles));
}

}  // namespace
}  // namespace ndtloc
