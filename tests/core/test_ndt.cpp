// NDT engine: derivatives against finite differences, synthetic and real alignments, thread-count
// independence and degenerate input.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <fstream>
#include <random>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/ndt_score.hpp"
#include "ndtloc/core/simd.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

constexpr double kDeg = M_PI / 180.0;

struct Scene {
  std::vector<Eigen::Vector3f> map_points;
  NdtMap map;
  std::vector<Eigen::Vector3f> scan;  // in the map frame
};

const Scene& town_scene(double resolution) {
  static std::map<double, Scene> scenes;
  auto [it, fresh] = scenes.try_emplace(resolution);
  Scene& s = it->second;
  if (fresh) {
    s.map_points = finite_points(testing::make_town_block_cloud());
    NdtMapOptions o;
    o.resolution = resolution;
    s.map = NdtMap::build(s.map_points, o);
    // A "scan": the map within 35 m of a vehicle at (4, -6), thinned as a LiDAR scan would be.
    std::vector<Eigen::Vector3f> near;
    for (const auto& p : s.map_points)
      if ((p.head<2>() - Eigen::Vector2f(4, -6)).norm() < 35) near.push_back(p);
    VoxelGridOptions vg;
    vg.leaf = Eigen::Vector3d::Constant(0.3);
    s.scan = voxel_grid(near, vg);
  }
  return s;
}

// The scan as the sensor at `truth` sees it: truth maps it back into the map.
std::vector<Eigen::Vector3f> scan_seen_from(const Scene& s, const Eigen::Isometry3d& truth) {
  std::vector<Eigen::Vector3f> out;
  const Eigen::Isometry3d inv = truth.inverse();
  for (const auto& p : s.scan) out.push_back((inv * p.cast<double>()).cast<float>());
  return out;
}

double rotation_error_deg(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  return Eigen::AngleAxisd(a.linear().transpose() * b.linear()).angle() / kDeg;
}

TEST(NdtConstants, MatchThePublishedValues) {
  const NdtConstants r1 = ndt_constants(1.0, 0.55), r2 = ndt_constants(2.0, 0.55);
  EXPECT_NEAR(r1.d1, -2.217, 5e-4);
  EXPECT_NEAR(r1.d2, 0.433, 5e-4);
  EXPECT_NEAR(r2.d1, -4.197, 5e-4);
  EXPECT_NEAR(r2.d2, 0.249, 1e-3);  // 0.2485, rounded in the docs
}

TEST(Pose, VectorRoundTripAndDerivatives) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.2, 1.2);
  for (int k = 0; k < 50; ++k) {
    Vector6d p;
    for (int i = 0; i < 6; ++i) p[i] = u(rng);
    EXPECT_LT((vector_from_pose(pose_from_vector(p)) - p).norm(), 1e-12);
    const RotationDerivatives rd = rotation_derivatives(p[3], p[4], p[5]);
    EXPECT_LT((rd.r - pose_from_vector(p).linear()).norm(), 1e-14);
    const double h = 1e-6;
    for (int i = 0; i < 3; ++i) {
      Vector6d a = p, b = p;
      a[3 + i] += h, b[3 + i] -= h;
      const Eigen::Matrix3d fd = (pose_from_vector(a).linear() - pose_from_vector(b).linear()) / (2 * h);
      EXPECT_LT((fd - rd.d[i]).norm(), 1e-8);
    }
  }
}

// Central differences of the score and the gradient against the analytic gradient and Hessian.
TEST(NdtScore, GradientAndHessianMatchFiniteDifferences) {
  const Scene& s = town_scene(1.0);
  const NdtConstants k = ndt_constants(1.0, 0.55);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> t(-0.5, 0.5), a(-5 * kDeg, 5 * kDeg);
  for (auto search : {NeighbourSearch::Direct1, NeighbourSearch::Direct7, NeighbourSearch::Radius}) {
    for (int trial = 0; trial < 4; ++trial) {
      Vector6d p;
      p << 4 + t(rng), -6 + t(rng), t(rng) * 0.2, a(rng), a(rng), a(rng);
      const NdtEvaluation ev = evaluate_ndt(s.map, s.scan, p, search, k, NdtTerms::Hessian);
      ASSERT_GT(ev.matched, 1000u);
      // The score jumps where a point crosses a voxel border; a step this small crosses none, and is
      // still far above rounding (the score is ~1e4, the gradient ~1e5).
      const double h = 1e-7;
      for (int i = 0; i < 6; ++i) {
        Vector6d pa = p, pb = p;
        pa[i] += h, pb[i] -= h;
        const NdtEvaluation ea = evaluate_ndt(s.map, s.scan, pa, search, k, NdtTerms::Gradient);
        const NdtEvaluation eb = evaluate_ndt(s.map, s.scan, pb, search, k, NdtTerms::Gradient);
        const double fd_g = (ea.score - eb.score) / (2 * h);
        EXPECT_NEAR(fd_g, ev.gradient[i], 1e-5 * std::max(1.0, std::abs(ev.gradient[i]))) << "gradient " << i;
        const Vector6d fd_h = (ea.gradient - eb.gradient) / (2 * h);
        const double scale = std::max(1.0, ev.hessian.col(i).cwiseAbs().maxCoeff());
        for (int j = 0; j < 6; ++j)
          EXPECT_NEAR(fd_h[j], ev.hessian(j, i), 1e-5 * scale) << "hessian " << j << "," << i;
      }
      EXPECT_LT((ev.hessian - ev.hessian.transpose()).norm(), 1e-9 * ev.hessian.norm());
    }
  }
}

TEST(NdtScore, TermsAgree) {
  const Scene& s = town_scene(1.0);
  const NdtConstants k = ndt_constants(1.0, 0.55);
  Vector6d p;
  p << 4.2, -5.9, 0.05, 0.01, -0.02, 0.1;
  const auto full = evaluate_ndt(s.map, s.scan, p, NeighbourSearch::Direct7, k, NdtTerms::Hessian);
  const auto grad = evaluate_ndt(s.map, s.scan, p, NeighbourSearch::Direct7, k, NdtTerms::Gradient);
  const auto score = evaluate_ndt(s.map, s.scan, p, NeighbourSearch::Direct7, k, NdtTerms::Score);
  EXPECT_EQ(full.score, score.score);
  EXPECT_EQ(full.gradient, grad.gradient);
  EXPECT_EQ(full.matched, score.matched);
  EXPECT_EQ(grad.hessian, Matrix6d::Zero());
}

// The viewer's per-point scores: the best single-voxel likelihood, 1 at a voxel's mean, 0 far from
// the map, and for the points of the map the mean of them is what NVTL counts (up to −d1).
TEST(NdtScore, PointScoresAreTheBestSingleVoxelLikelihood) {
  const Scene& s = town_scene(1.0);
  const NdtConstants k = ndt_constants(1.0, 0.55);
  const Eigen::Vector3f at_mean = s.map.voxel(0).mean.cast<float>();
  const std::vector<Eigen::Vector3f> points{at_mean, {1e4f, 1e4f, 0}, s.map_points[100]};
  std::vector<float> out(3, -1);
  point_scores(s.map, points, NeighbourSearch::Direct7, k, out);
  EXPECT_NEAR(out[0], 1.0f, 1e-3);
  EXPECT_EQ(out[1], 0.0f);
  EXPECT_GT(out[2], 0.0f);
  EXPECT_LE(out[2], 1.0f);
  // Their sum is the NVTL's sum over the same points at the identity, divided by −d1.
  const std::vector<Eigen::Vector3f> some(s.map_points.begin(), s.map_points.begin() + 500);
  std::vector<float> scores(some.size());
  point_scores(s.map, some, NeighbourSearch::Direct7, k, scores);
  double sum = 0;
  for (float v : scores) sum += v;
  const auto e = evaluate_ndt(s.map, some, Vector6d::Zero(), NeighbourSearch::Direct7, k, NdtTerms::Score);
  EXPECT_NEAR(sum, e.nvtl_sum / -k.d1, 1e-3 * sum);
}

// Every instruction-set copy of the score kernel this CPU runs agrees with the baseline copy to 1e-6
// relative (in practice ~1e-15: only FMA contraction differs), in every search mode, and each is
// deterministic for any thread count (SameResultForAnyThreadCount runs the dispatched one).
TEST(NdtScore, InstructionSetsAgreeWithTheBaseline) {
  EXPECT_NE(simd_supported(), Simd::Auto);
  EXPECT_EQ(resolve_simd(Simd::Baseline), Simd::Baseline);
  EXPECT_EQ(resolve_simd(Simd::Auto), simd_supported());
  EXPECT_EQ(resolve_simd(Simd::Avx512), simd_supported() == Simd::Avx512 ? Simd::Avx512 : simd_supported());
  for (Simd level : {Simd::Auto, Simd::Baseline, Simd::Avx2, Simd::Avx512}) EXPECT_EQ(parse_simd(to_string(level)), level);
  EXPECT_EQ(parse_simd("sse9"), std::nullopt);

  const Scene& s = town_scene(1.0);
  const NdtConstants k = ndt_constants(1.0, 0.55);
  Vector6d p;
  p << 0.1, -0.1, 0.02, 0.01, -0.01, 0.02;  // near the scan's own pose: most points find voxels
  const auto relative = [](const auto& a, const auto& b) {
    return (a - b).cwiseAbs().maxCoeff() / std::max(1e-300, b.cwiseAbs().maxCoeff());
  };
  for (auto search : {NeighbourSearch::Direct1, NeighbourSearch::Direct7, NeighbourSearch::Direct27, NeighbourSearch::Radius}) {
    const auto base = evaluate_ndt(s.map, s.scan, p, search, k, NdtTerms::Hessian, Simd::Baseline);
    ASSERT_GT(base.matched, s.scan.size() / 2);
    for (Simd level : {Simd::Avx2, Simd::Avx512}) {
      if (resolve_simd(level) != level) continue;
      const auto ev = evaluate_ndt(s.map, s.scan, p, search, k, NdtTerms::Hessian, level);
      EXPECT_EQ(ev.matched, base.matched) << to_string(level);
      EXPECT_LT(std::abs(ev.score - base.score), 1e-6 * std::abs(base.score)) << to_string(level);
      EXPECT_LT(std::abs(ev.nvtl_sum - base.nvtl_sum), 1e-6 * std::abs(base.nvtl_sum)) << to_string(level);
      EXPECT_LT(relative(ev.gradient, base.gradient), 1e-6) << to_string(level);
      EXPECT_LT(relative(ev.hessian, base.hessian), 1e-6) << to_string(level);
    }
  }
}

struct Offset {
  double x, y, z, roll, pitch, yaw;  // metres, degrees
};

void expect_recovered(const NdtResult& r, const Eigen::Isometry3d& truth, double max_m, double max_deg) {
  EXPECT_TRUE(r.converged) << to_string(r.reason) << ": " << r.message << " after " << r.iterations;
  EXPECT_LT((r.pose.translation() - truth.translation()).norm(), max_m);
  EXPECT_LT(rotation_error_deg(r.pose, truth), max_deg);
}

// Guesses up to 1.5 m and 10 degrees off move far points by several metres: beyond the basin of a
// 1 m map, inside that of a 2 m one (Autoware's resolution).
TEST(NdtRegistration, RecoversSyntheticOffsets6Dof) {
  const Scene& s = town_scene(2.0);
  NdtOptions o;
  o.trans_epsilon = 1e-3;
  o.step_size = 0.2;  // a tenth of the resolution, as PCL's 0.1 for 1 m
  const NdtRegistration ndt(o);
  // The vehicle at (4, -6); guesses off by up to 1.5 m and 10 degrees.
  for (const Offset& d : {Offset{1.5, 0, 0, 0, 0, 0}, Offset{-0.8, 1.1, 0.3, 2, -2, 10}, Offset{0, -1.2, -0.2, 0, 0, -8},
                          Offset{0.7, 0.7, 0.1, -3, 3, 5}, Offset{0.2, -0.3, 0.05, 1, 1, 10},
                          Offset{1.5, 1.5, 0, 0, 0, -10}, Offset{-1.5, 1, 0.3, 3, -3, -10}}) {
    SCOPED_TRACE(::testing::Message() << d.x << " " << d.y << " " << d.z << " " << d.roll << " " << d.pitch << " " << d.yaw);
    Vector6d tp;
    tp << 4, -6, 0.1, 0.5 * kDeg, -0.3 * kDeg, 30 * kDeg;
    const Eigen::Isometry3d truth = pose_from_vector(tp);
    Vector6d gp = tp;
    gp += (Vector6d() << d.x, d.y, d.z, d.roll * kDeg, d.pitch * kDeg, d.yaw * kDeg).finished();
    const NdtResult r = ndt.align(s.map, scan_seen_from(s, truth), pose_from_vector(gp));
    expect_recovered(r, truth, 0.01, 0.05);
  }
}

TEST(NdtRegistration, RecoversSyntheticOffsetsPlanar) {
  const Scene& s = town_scene(2.0);
  NdtOptions o;
  o.trans_epsilon = 1e-3;
  o.step_size = 0.2;
  o.planar = true;
  const NdtRegistration ndt(o);
  for (const Offset& d : {Offset{1.5, 0, 0, 0, 0, 0}, Offset{-1.0, 1.1, 0, 0, 0, 10}, Offset{0.5, -1.2, 0, 0, 0, -10}}) {
    Vector6d tp;
    tp << -10, 8, 0.0, 0, 0, -45 * kDeg;
    const Eigen::Isometry3d truth = pose_from_vector(tp);
    Vector6d gp = tp;
    gp[0] += d.x, gp[1] += d.y, gp[5] += d.yaw * kDeg;
    const NdtResult r = ndt.align(s.map, scan_seen_from(s, truth), pose_from_vector(gp));
    expect_recovered(r, truth, 0.01, 0.05);
    // z, roll and pitch stay where the guess had them.
    const Vector6d p = vector_from_pose(r.pose);
    EXPECT_EQ(p[2], gp[2]);
    EXPECT_NEAR(p[3], gp[3], 1e-12);
    EXPECT_NEAR(p[4], gp[4], 1e-12);
    EXPECT_EQ(r.covariance(2, 2), 0.0);
  }
}

TEST(NdtRegistration, SmallOffsetsAtOneMetre) {
  const Scene& s = town_scene(1.0);
  NdtOptions o;
  o.trans_epsilon = 1e-3;
  Vector6d tp;
  tp << 4, -6, 0.1, 0.5 * kDeg, -0.3 * kDeg, 30 * kDeg;
  const Eigen::Isometry3d truth = pose_from_vector(tp);
  for (auto search : {NeighbourSearch::Direct1, NeighbourSearch::Direct7, NeighbourSearch::Direct27, NeighbourSearch::Radius}) {
    o.search = search;
    Vector6d gp = tp;
    gp += (Vector6d() << 0.4, -0.3, 0.1, 1 * kDeg, -1 * kDeg, 3 * kDeg).finished();
    expect_recovered(NdtRegistration(o).align(s.map, scan_seen_from(s, truth), pose_from_vector(gp)), truth, 0.01, 0.05);
  }
}

TEST(NdtRegistration, SameResultForAnyThreadCount) {
  const Scene& s = town_scene(1.0);
  Vector6d tp;
  tp << 4, -6, 0, 0, 0, 0.2;
  const auto scan = scan_seen_from(s, pose_from_vector(tp));
  for (auto search : {NeighbourSearch::Direct1, NeighbourSearch::Direct7, NeighbourSearch::Direct27, NeighbourSearch::Radius}) {
    NdtResult first;
    for (int threads : {1, 2, 4}) {
      NdtOptions o;
      o.search = search;
      o.threads = threads;
      const NdtResult r = NdtRegistration(o).align(s.map, scan, Eigen::Isometry3d::Identity());
      if (threads == 1) {
        first = r;
        continue;
      }
      EXPECT_EQ(r.pose.matrix(), first.pose.matrix()) << threads;
      EXPECT_EQ(r.hessian, first.hessian);
      EXPECT_EQ(r.iterations, first.iterations);
      EXPECT_EQ(r.nvtl, first.nvtl);
    }
  }
}

TEST(NdtRegistration, DegenerateInputNeverCrashesOrReturnsNaN) {
  const Scene& s = town_scene(1.0);
  const NdtRegistration ndt;
  const auto check = [](const NdtResult& r, StopReason reason) {
    EXPECT_FALSE(r.converged);
    EXPECT_EQ(r.reason, reason) << to_string(r.reason);
    EXPECT_FALSE(r.message.empty());
  };
  check(ndt.align(s.map, {}, Eigen::Isometry3d::Identity()), StopReason::InvalidInput);
  check(ndt.align(NdtMap{}, s.scan, Eigen::Isometry3d::Identity()), StopReason::InvalidInput);
  // A map whose voxels all have too few points.
  const std::vector<Eigen::Vector3f> sparse = {{0.5f, 0.5f, 0.5f}, {10.5f, 0.5f, 0.5f}};
  const NdtMap empty_map = NdtMap::build(sparse);
  EXPECT_TRUE(empty_map.empty());
  check(ndt.align(empty_map, s.scan, Eigen::Isometry3d::Identity()), StopReason::InvalidInput);
  // All points far outside the map.
  Eigen::Isometry3d away = Eigen::Isometry3d::Identity();
  away.translation() << 5000, 0, 0;
  const NdtResult outside = ndt.align(s.map, s.scan, away);
  check(outside, StopReason::NotEnoughOverlap);
  EXPECT_TRUE(outside.pose.matrix().allFinite());
  // NaN in the guess.
  Eigen::Isometry3d nan_guess = Eigen::Isometry3d::Identity();
  nan_guess.translation().x() = std::nan("");
  check(ndt.align(s.map, s.scan, nan_guess), StopReason::InvalidInput);
  // NaN points in the source are skipped, not propagated.
  auto with_nan = s.scan;
  with_nan[0].x() = std::nanf("");
  with_nan[5].z() = INFINITY;
  const NdtResult r = ndt.align(s.map, with_nan, Eigen::Isometry3d::Identity());
  EXPECT_TRUE(r.pose.matrix().allFinite());
  EXPECT_TRUE(r.converged);
}

TEST(NdtRegistration, DivergenceGuardStopsALongWalk) {
  const Scene& s = town_scene(1.0);
  NdtOptions o;
  o.max_correction = 0.05;
  Vector6d tp;
  tp << 4, -6, 0, 0, 0, 0;
  const NdtResult r = NdtRegistration(o).align(s.map, scan_seen_from(s, pose_from_vector(tp)),
                                              pose_from_vector((Vector6d() << 5, -6, 0, 0, 0, 0).finished()));
  EXPECT_EQ(r.reason, StopReason::Diverged);
  EXPECT_FALSE(r.converged);
}

Eigen::Isometry3d read_matrix(const std::filesystem::path& path) {
  std::ifstream in(path);
  Eigen::Matrix4d m;
  for (int i = 0; i < 16; ++i) in >> m(i / 4, i % 4);
  Eigen::Isometry3d t;
  t.matrix() = m;
  return t;
}

TEST(NdtRegistration, RealPairMatchesTheReference) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto dir = data / "pcd/ndt-pair";
  const auto target = finite_points(io::read_pcd((dir / "251370668.pcd").string()));
  const auto source_full = finite_points(io::read_pcd((dir / "251371071.pcd").string()));
  const Eigen::Isometry3d reference = read_matrix(dir / "relative_fast_gicp.txt");
  VoxelGridOptions vg;
  vg.leaf = Eigen::Vector3d::Constant(0.1);
  const auto source = voxel_grid(source_full, vg);
  // The map from the full target (as `ndtloc align`) and from the downsampled one (as the peers' benchmark).
  for (bool downsample_target : {false, true}) {
    const NdtMap map = NdtMap::build(downsample_target ? voxel_grid(target, vg) : target);
    for (auto search : {NeighbourSearch::Direct1, NeighbourSearch::Direct7, NeighbourSearch::Direct27, NeighbourSearch::Radius}) {
      SCOPED_TRACE(::testing::Message() << "search " << static_cast<int>(search) << " downsampled " << downsample_target);
      NdtOptions o;
      o.search = search;
      const NdtResult r = NdtRegistration(o).align(map, source, Eigen::Isometry3d::Identity());
      expect_recovered(r, reference, 0.05, 0.5);
      EXPECT_LE(r.iterations, 12);
      EXPECT_TRUE(r.covariance_valid);
      EXPECT_GT(r.nvtl, 0.8);
      // Each instruction set this CPU runs takes the same path to the same pose.
      for (Simd level : {Simd::Baseline, Simd::Avx2, Simd::Avx512}) {
        if (resolve_simd(level) != level) continue;
        o.simd = level;
        const NdtResult l = NdtRegistration(o).align(map, source, Eigen::Isometry3d::Identity());
        EXPECT_EQ(l.iterations, r.iterations) << to_string(level);
        EXPECT_LT((l.pose.translation() - r.pose.translation()).norm(), 1e-6) << to_string(level);
      }
    }
  }
}

}  // namespace
}  // namespace ndtloc
