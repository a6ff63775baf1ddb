#include <gtest/gtest.h>

#include <cmath>
#include <map>
#include <random>
#include <tuple>

#include <tbb/task_arena.h>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

// Brute force: centroids keyed by voxel index, in double.
std::map<std::tuple<long, long, long>, std::pair<Eigen::Vector3d, int>> brute_force(
    const std::vector<Eigen::Vector3f>& pts, double leaf) {
  std::map<std::tuple<long, long, long>, std::pair<Eigen::Vector3d, int>> m;
  for (const auto& p : pts) {
    if (!p.allFinite()) continue;
    auto& [sum, n] = m[{std::lround(std::floor(p.x() / leaf)), std::lround(std::floor(p.y() / leaf)),
                        std::lround(std::floor(p.z() / leaf))}];
    if (n == 0) sum.setZero();
    sum += p.cast<double>();
    ++n;
  }
  return m;
}

std::vector<Eigen::Vector3f> random_points(std::size_t n, float extent, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-extent, extent);
  std::vector<Eigen::Vector3f> pts(n);
  for (auto& p : pts) p = {u(rng), u(rng), u(rng) * 0.2f};
  return pts;
}

TEST(VoxelGrid, CentroidsMatchBruteForceInKeyOrder) {
  auto pts = random_points(20000, 10.f, 1);
  pts[17] = {NAN, 0, 0};
  pts[99] = {0, INFINITY, 0};
  VoxelGridOptions o;
  o.leaf = Eigen::Vector3d::Constant(0.5);
  const auto out = voxel_grid(pts, o);
  const auto expected = brute_force(pts, 0.5);
  ASSERT_EQ(out.size(), expected.size());
  std::size_t i = 0;
  for (const auto& [key, value] : expected) {  // std::map orders like our keys: x, then y, then z
    const Eigen::Vector3d c = value.first / value.second;
    EXPECT_NEAR(out[i].x(), c.x(), 1e-5);
    EXPECT_NEAR(out[i].y(), c.y(), 1e-5);
    EXPECT_NEAR(out[i].z(), c.z(), 1e-5);
    ++i;
  }
}

TEST(VoxelGrid, IndependentOfThreadCount) {
  const PointCloud cloud = testing::make_xyzi_cloud(100000, 5);
  VoxelGridOptions o;
  o.leaf = {0.7, 0.9, 0.3};
  PointCloud one, two;
  tbb::task_arena(1).execute([&] { one = voxel_grid(cloud, o); });
  tbb::task_arena(2).execute([&] { two = voxel_grid(cloud, o); });
  ASSERT_EQ(one.size(), two.size());
  ASSERT_TRUE(one.has_field("intensity"));
  for (std::size_t f = 0; f < one.fields().size(); ++f)
    EXPECT_TRUE(std::equal(one.column_bytes(f).begin(), one.column_bytes(f).end(), two.column_bytes(f).begin()));
}

TEST(VoxelGrid, MinPointsAndRangeCrop) {
  std::vector<Eigen::Vector3f> pts;
  for (int k = 0; k < 5; ++k) pts.push_back({0.05f + 0.01f * k, 0.05f, 0.05f});  // 5 points in one voxel
  pts.push_back({1.05f, 0.05f, 0.05f});                                          // 1 point in another
  pts.push_back({50.05f, 0.05f, 0.05f});                                         // far
  VoxelGridOptions o;
  o.leaf = Eigen::Vector3d::Constant(0.1);
  EXPECT_EQ(voxel_grid(pts, o).size(), 3u);
  o.min_points = 2;
  const auto dense = voxel_grid(pts, o);
  ASSERT_EQ(dense.size(), 1u);
  EXPECT_NEAR(dense[0].x(), 0.07f, 1e-6);
  o.min_points = 1;
  o.max_range = 10;
  EXPECT_EQ(voxel_grid(pts, o).size(), 2u);
  o.min_range = 0.5;
  EXPECT_EQ(voxel_grid(pts, o).size(), 1u);
}

// The grid's origin moves where its cells cut the points; the range crop stays about the sensor.
TEST(VoxelGrid, AnOriginShiftsTheCells) {
  const std::vector<Eigen::Vector3f> pts = {{0.4f, 0.2f, 0.2f}, {0.6f, 0.2f, 0.2f}};
  VoxelGridOptions o;
  o.leaf = Eigen::Vector3d::Constant(1.0);
  ASSERT_EQ(voxel_grid(pts, o).size(), 1u);
  EXPECT_NEAR(voxel_grid(pts, o)[0].x(), 0.5f, 1e-6);
  o.origin = Eigen::Vector3d(0.5, 0, 0);
  const auto split = voxel_grid(pts, o);
  ASSERT_EQ(split.size(), 2u);
  EXPECT_NEAR(split[0].x(), 0.4f, 1e-6);
  EXPECT_NEAR(split[1].x(), 0.6f, 1e-6);
  o.max_range = 0.5;
  EXPECT_EQ(voxel_grid(pts, o).size(), 1u);
}

TEST(VoxelGrid, CityScaleCoordinatesDoNotOverflow) {
  // 40 km from the origin at a 5 cm leaf: PCL's int32 bounding-box index would overflow here.
  std::vector<Eigen::Vector3f> pts = {{-40000.f, -40000.f, 0.01f}, {40000.f, 40000.f, 0.01f}, {40000.02f, 40000.f, 0.01f}};
  VoxelGridOptions o;
  o.leaf = Eigen::Vector3d::Constant(0.05);
  const auto out = voxel_grid(pts, o);
  ASSERT_EQ(out.size(), 2u);
  EXPECT_FLOAT_EQ(out[0].x(), -40000.f);
  EXPECT_NEAR(out[1].x(), 40000.01f, 0.01);
  // Beyond the key range (+-52 km at 5 cm) points are dropped, not wrapped onto others.
  pts.push_back({60000.f, 0.f, 0.f});
  EXPECT_EQ(voxel_grid(pts, o).size(), 2u);
}

TEST(VoxelGrid, RejectsBadInput) {
  VoxelGridOptions o;
  o.leaf = {0.1, 0.0, 0.1};
  EXPECT_THROW(voxel_grid(std::vector<Eigen::Vector3f>{{0, 0, 0}}, o), std::invalid_argument);
  PointCloud no_xyz({{"a", ScalarType::Float32, 1}}, 3);
  EXPECT_THROW(voxel_grid(no_xyz, VoxelGridOptions{}), std::invalid_argument);
  EXPECT_TRUE(voxel_grid(std::vector<Eigen::Vector3f>{}, VoxelGridOptions{}).empty());
}

TEST(VoxelGrid, RealTargetAtTenCentimetres) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const PointCloud cloud = io::read_pcd((data / "pcd/ndt-pair/251370668.pcd").string());
  VoxelGridOptions o;
  o.leaf = Eigen::Vector3d::Constant(0.1);
  const PointCloud out = voxel_grid(cloud, o);
  // Brute force over the same file agrees on the voxel count.
  EXPECT_EQ(out.size(), brute_force(finite_points(cloud), 0.1).size());
  EXPECT_GT(out.size(), 15000u);
  EXPECT_LT(out.size(), 17000u);
}

}  // namespace
}  // namespace ndtloc
