// Multi-resolution NDT and the global search, on the bundled town block and its scan.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "ndtloc/core/global_search.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/score_grid.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

struct Block {
  std::vector<Eigen::Vector3f> map_points, scan;
  NdtPyramid maps;
  ScoreGrid grid;
  Eigen::Isometry3d truth;
};

const Block& block() {
  static const Block b = [] {
    Block out;
    out.map_points = finite_points(testing::make_town_block_cloud());
    VoxelGridOptions f;
    f.leaf = Eigen::Vector3d::Constant(1.0);
    out.scan = voxel_grid(finite_points(testing::make_town_block_scan()), f);
    const std::vector<double> resolutions{4, 2, 1};
    out.maps = NdtPyramid::build(out.map_points, resolutions);
    out.grid = ScoreGrid::build(out.maps.finest());
    const auto p = testing::demo_scan_pose();
    out.truth = pose_from_vector((Vector6d() << p[0], p[1], p[2], p[3], p[4], p[5]).finished());
    return out;
  }();
  return b;
}

// The block's scan, sampled sparser than the town's drives, scores NVTL ~1.27 at its pose.
GlobalSearchOptions block_options(int threads = 0) {
  GlobalSearchOptions o;
  o.min_nvtl = 1.1;
  o.threads = threads;
  return o;
}

double metres(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) { return (a.translation() - b.translation()).norm(); }
double degrees(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() * 180 / M_PI;
}

TEST(NdtPyramid, LevelsAreCoarsestFirstAndDuplicatesGo) {
  const std::vector<double> r{1, 4, 2, 4};
  const NdtPyramid p = NdtPyramid::build(block().map_points, r);
  EXPECT_EQ(p.resolutions(), (std::vector<double>{4, 2, 1}));
  EXPECT_THROW(NdtPyramid::build(block().map_points, std::vector<double>{}), std::invalid_argument);
  EXPECT_THROW(NdtPyramid::build(block().map_points, std::vector<double>{1, -2}), std::invalid_argument);
}

// The basin of the coarse levels, the accuracy of the finest.
TEST(NdtPyramid, CoarseToFineCorrectsWhatTheFineLevelAloneCannot) {
  const Block& b = block();
  const NdtRegistration ndt;
  Eigen::Isometry3d start = b.truth;
  start.translate(Eigen::Vector3d(2.5, -2.0, 0));
  start.rotate(Eigen::AngleAxisd(10 * M_PI / 180, Eigen::Vector3d::UnitZ()));
  const NdtResult fine_only = ndt.align(b.maps.finest(), b.scan, start);
  const NdtResult pyramid = align_coarse_to_fine(ndt, b.maps, b.scan, start);
  EXPECT_GT(metres(fine_only.pose, b.truth), 0.5);
  EXPECT_LT(metres(pyramid.pose, b.truth), 0.05);
  EXPECT_LT(degrees(pyramid.pose, b.truth), 0.2);
  // Near the pose, the finest level decides: the same answer as a single-resolution match.
  Eigen::Isometry3d near = b.truth;
  near.translate(Eigen::Vector3d(0.2, 0.1, 0));
  const NdtResult single = ndt.align(b.maps.finest(), b.scan, near);
  const NdtResult multi = align_coarse_to_fine(ndt, b.maps, b.scan, near);
  EXPECT_LT(metres(single.pose, multi.pose), 0.01);
  EXPECT_GE(multi.iterations, single.iterations);
}

TEST(ScoreGrid, HoldsTheUprightStructureNotTheGround) {
  // A flat ground alone has nothing in the band.
  std::vector<Eigen::Vector3f> ground;
  for (int x = 0; x < 100; ++x)
    for (int y = 0; y < 100; ++y) ground.emplace_back(x * 0.3f, y * 0.3f, 0.01f * static_cast<float>((x * 7 + y * 3) % 5));
  const ScoreGrid flat = ScoreGrid::build(NdtMap::build(ground));
  EXPECT_TRUE(flat.empty());
  const ScoreGrid& g = block().grid;
  ASSERT_FALSE(g.empty());
  EXPECT_GT(g.band_voxels(), 1000u);
  EXPECT_EQ(g.levels(), 7);
  // Each level bounds the one below over its window.
  for (int y = 0; y < g.height(); y += 7)
    for (int x = 0; x < g.width(); x += 5) EXPECT_GE(g.at(3, x, y), g.at(0, x + 5, y + 6));
  // The ground under the scan's pose is the map's.
  const auto z = g.ground(block().truth.translation().head<2>());
  ASSERT_TRUE(z);
  EXPECT_NEAR(*z, 0.0, 0.5);
  EXPECT_THROW(ScoreGrid::build(block().maps.finest(), ScoreGridOptions{.cell = 0}), std::invalid_argument);
}

TEST(GlobalSearch, FindsTheScanWithNoPrior) {
  const Block& b = block();
  const NdtRegistration ndt;
  const GlobalSearchResult r = global_search(b.grid, b.maps, ndt, b.scan, {}, block_options());
  ASSERT_TRUE(r.accepted) << r.reason;
  ASSERT_FALSE(r.hypotheses.empty());
  EXPECT_LT(metres(r.hypotheses[0].pose, b.truth), 0.1);
  EXPECT_LT(degrees(r.hypotheses[0].pose, b.truth), 0.5);
  EXPECT_LE(r.ambiguity, 0.9);
  EXPECT_TRUE(r.complete);
  EXPECT_GT(r.evaluated, 0u);
  EXPECT_GT(r.yaws, 100);
}

TEST(GlobalSearch, SameAnswerForAnyThreadCount) {
  const Block& b = block();
  NdtOptions one;
  one.threads = 1;
  NdtOptions two;
  two.threads = 2;
  const GlobalSearchOptions o1 = block_options(1), o2 = block_options(2);
  const GlobalSearchResult a = global_search(b.grid, b.maps, NdtRegistration(one), b.scan, {}, o1);
  const GlobalSearchResult c = global_search(b.grid, b.maps, NdtRegistration(two), b.scan, {}, o2);
  ASSERT_EQ(a.hypotheses.size(), c.hypotheses.size());
  EXPECT_EQ(a.evaluated, c.evaluated);
  for (std::size_t k = 0; k < a.hypotheses.size(); ++k) {
    EXPECT_EQ(a.hypotheses[k].coarse.matrix(), c.hypotheses[k].coarse.matrix());
    EXPECT_EQ(a.hypotheses[k].score, c.hypotheses[k].score);
    EXPECT_LT(metres(a.hypotheses[k].pose, c.hypotheses[k].pose), 1e-6);
  }
}

TEST(GlobalSearch, APriorNarrowsTheSearch) {
  const Block& b = block();
  const NdtRegistration ndt;
  const GlobalSearchResult open = global_search(b.grid, b.maps, ndt, b.scan, {}, block_options());
  GlobalSearchPrior disk;
  disk.center = b.truth.translation().head<2>() + Eigen::Vector2d(3, -4);
  disk.radius = 10;
  disk.yaw = 25 * M_PI / 180, disk.yaw_tolerance = 20 * M_PI / 180;
  const GlobalSearchResult near = global_search(b.grid, b.maps, ndt, b.scan, disk, block_options());
  ASSERT_TRUE(near.accepted) << near.reason;
  EXPECT_LT(metres(near.hypotheses[0].pose, b.truth), 0.1);
  EXPECT_LT(near.evaluated * 10, open.evaluated);
  EXPECT_LT(near.yaws, open.yaws);
  // A disk where the scan was not taken: nothing there convinces.
  GlobalSearchPrior wrong;
  wrong.center = Eigen::Vector2d(-45, 40), wrong.radius = 4;
  const GlobalSearchResult elsewhere = global_search(b.grid, b.maps, ndt, b.scan, wrong, block_options());
  EXPECT_FALSE(elsewhere.accepted);
  for (const GlobalHypothesis& h : elsewhere.hypotheses) EXPECT_GT(metres(h.pose, b.truth), 1.0);
}

TEST(GlobalSearch, LevellsAScanWithGravity) {
  const Block& b = block();
  // The scan tilted by 8 degrees of roll: up in its frame is then tilted the other way.
  const Eigen::Matrix3f tilt = Eigen::AngleAxisf(8 * static_cast<float>(M_PI) / 180, Eigen::Vector3f::UnitX()).toRotationMatrix();
  std::vector<Eigen::Vector3f> tilted;
  for (const Eigen::Vector3f& p : b.scan) tilted.push_back(tilt * p);
  GlobalSearchPrior prior;
  prior.up = (tilt.cast<double>() * Eigen::Vector3d::UnitZ());
  const GlobalSearchResult r = global_search(b.grid, b.maps, NdtRegistration(), tilted, prior, block_options());
  ASSERT_TRUE(r.accepted) << r.reason;
  const Eigen::Isometry3d expected = b.truth * Eigen::Isometry3d(tilt.cast<double>().transpose());
  EXPECT_LT(metres(r.hypotheses[0].pose, expected), 0.1);
  EXPECT_LT(degrees(r.hypotheses[0].pose, expected), 0.5);
}

TEST(GlobalSearch, BadInputGivesAReasonAndNoHypothesis) {
  const Block& b = block();
  const NdtRegistration ndt;
  GlobalSearchResult r = global_search(b.grid, b.maps, ndt, {}, {});
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "the scan is empty");
  r = global_search(ScoreGrid(), b.maps, ndt, b.scan, {});
  EXPECT_NE(r.reason.find("no upright structure"), std::string::npos);
  GlobalSearchPrior outside;
  outside.center = Eigen::Vector2d(5000, 5000), outside.radius = 10;
  r = global_search(b.grid, b.maps, ndt, b.scan, outside);
  EXPECT_EQ(r.reason, "the search area lies outside the map");
  // Only ground in the scan: nothing upright to search with.
  std::vector<Eigen::Vector3f> ground;
  for (int x = -20; x < 20; ++x)
    for (int y = -20; y < 20; ++y) ground.emplace_back(static_cast<float>(x), static_cast<float>(y), -1.8f);
  r = global_search(b.grid, b.maps, ndt, ground, {});
  EXPECT_FALSE(r.accepted);
  EXPECT_NE(r.reason.find("too few upright points"), std::string::npos);
  // A budget far too short: the best so far (maybe none), flagged as incomplete.
  GlobalSearchOptions quick;
  quick.budget_ms = 1e-3;
  r = global_search(b.grid, b.maps, ndt, b.scan, {}, quick);
  EXPECT_FALSE(r.complete);
}

}  // namespace
}  // namespace ndtloc
