// The 2-D NDT (Biber and Straßer): the map's cells, the score's derivatives against finite
// differences, recovery of offsets on simulated indoor and street scans, thread independence, and
// LaserScan layouts refused with their reasons.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>
#include <tbb/task_arena.h>

#include "ndtloc/core/laser_scan.hpp"
#include "ndtloc/core/localizer.hpp"
#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/core/ndt_2d.hpp"
#include "ndtloc/core/ndt_map_2d.hpp"
#include "ndtloc/core/occupancy_grid.hpp"
#include "ndtloc/sim/planar_lidar.hpp"
#include "ndtloc/sim/raycast.hpp"
#include "ndtloc/sim/route.hpp"
#include "ndtloc/sim/world.hpp"

namespace ndtloc {
namespace {

constexpr double kDeg = M_PI / 180;

Eigen::Isometry3d planar(double x, double y, double yaw, double z = 0) {
  Vector6d p = Vector6d::Zero();
  p << x, y, z, 0, 0, yaw;
  return pose_from_vector(p);
}

struct Scene2d {
  sim::RayCaster world;
  NdtPyramid2d maps;  // 4, 2, 1 and 0.5 m
  const NdtMap2d& map() const { return maps.finest(); }
  sim::PlanarLidarOptions lidar{};
  double height = 0;
  // The scan from a standing scanner at `pose`, as points in its frame.
  std::vector<Eigen::Vector2f> scan(const Eigen::Isometry3d& pose, std::uint64_t seed = 1) const {
    sim::PlanarLidarOptions o = lidar;
    o.seed = seed;
    Eigen::Isometry3d sensor = pose;
    sensor.translation().z() = world.world().ground.height(pose.translation().x(), pose.translation().y()) + height;
    std::vector<Eigen::Vector2f> points;
    laser_scan_points(sim::planar_scan(world, sensor, sensor, 0, 0, o), points);
    return points;
  }
};

constexpr double kLevels[] = {4, 2, 1, 0.5};

Scene2d make_scene(const std::string& world_file, double height, double range_max, const NdtMap2dOptions& cells) {
  const sim::World w = sim::read_world(std::string(NDTLOC_SOURCE_DIR) + "/maps/" + world_file);
  Scene2d s{sim::RayCaster(w, false),
            NdtPyramid2d::build(occupied_surface_points(sim::world_footprint(w, height, 0.05)), kLevels, cells)};
  s.height = height;
  s.lidar.fov_deg = 270;
  s.lidar.beams = 1081;
  s.lidar.range_max = range_max;
  return s;
}

const Scene2d& indoor(bool overlapping = false) {
  static const Scene2d plain = make_scene("indoor/world.yaml", 0.3, 30, {0.5, 3, 0.05, false});
  static const Scene2d four = make_scene("indoor/world.yaml", 0.3, 30, {0.5, 3, 0.05, true});
  return overlapping ? four : plain;
}
const Scene2d& street() {
  static const Scene2d s = make_scene("demo/world.yaml", 1.0, 40, {0.5, 3, 0.05, true});
  return s;
}

TEST(NdtMap2d, CellsNeedThreePointsAndTheirCovarianceIsFloored) {
  // Three points on a line in one cell (its covariance has a zero eigenvalue), two in another.
  const std::vector<Eigen::Vector2f> points{{0.1f, 0.1f}, {0.2f, 0.2f}, {0.3f, 0.3f}, {1.2f, 0.1f}, {1.3f, 0.2f},
                                            {NAN, 0.f}};
  const NdtMap2d map = NdtMap2d::build(points, {0.5, 3, 0.01, false});
  ASSERT_EQ(map.size(), 1u);
  EXPECT_EQ(map.point_count(0), 3u);
  EXPECT_TRUE(map.cell(0).mean.isApprox(Eigen::Vector2d(0.2, 0.2), 1e-6));
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(map.covariance(0));
  EXPECT_NEAR(eig.eigenvalues()[0], 0.01 * eig.eigenvalues()[1], 1e-12);  // eq. 6.11's floor
  EXPECT_TRUE((map.covariance(0) * map.cell(0).inverse_covariance).isApprox(Eigen::Matrix2d::Identity(), 1e-9));
  int cells = 0;
  map.for_each_cell(Eigen::Vector2d(0.25, 0.25), [&](const NdtCell2d&) { ++cells; });
  EXPECT_EQ(cells, 1);
  EXPECT_THROW(NdtMap2d::build(points, {0.0, 3, 0.01, false}), std::invalid_argument);
}

TEST(NdtMap2d, OverlappingGridsPutEveryPointInFourCells) {
  std::vector<Eigen::Vector2f> points;
  std::mt19937 rng(3);
  std::uniform_real_distribution<float> u(-5.f, 5.f);
  for (int i = 0; i < 20000; ++i) points.emplace_back(u(rng), u(rng));
  const NdtMap2d one = NdtMap2d::build(points, {0.5, 3, 0.01, false});
  const NdtMap2d four = NdtMap2d::build(points, {0.5, 3, 0.01, true});
  EXPECT_EQ(one.grids(), 1);
  EXPECT_EQ(four.grids(), 4);
  int found = 0;
  four.for_each_cell(Eigen::Vector2d(1.3, -2.1), [&](const NdtCell2d& c) {
    ++found;
    EXPECT_LT((c.mean - Eigen::Vector2d(1.3, -2.1)).cwiseAbs().maxCoeff(), 0.5);  // each a cell around the point
  });
  EXPECT_EQ(found, 4);
  // Grid 0 is the single grid; the shifted grids cover the square with about as many cells each.
  EXPECT_GT(four.size(), 3.5 * one.size());
  EXPECT_LT(four.size(), 4.5 * one.size());
  // The same map for any thread count.
  tbb::task_arena single(1);
  NdtMap2d serial;
  single.execute([&] { serial = NdtMap2d::build(points, {0.5, 3, 0.01, true}); });
  ASSERT_EQ(serial.size(), four.size());
  for (std::size_t i = 0; i < four.size(); ++i) {
    EXPECT_EQ(serial.cell(i).mean, four.cell(i).mean);
    EXPECT_EQ(serial.cell(i).inverse_covariance, four.cell(i).inverse_covariance);
  }
}

// Central differences of the score and the gradient against the analytic gradient and Hessian.
TEST(Ndt2dScore, GradientAndHessianMatchFiniteDifferences) {
  for (const bool overlapping : {false, true}) {
    const Scene2d& s = indoor(overlapping);
    const std::vector<Eigen::Vector2f> scan = s.scan(planar(4, 5, 0.3));
    const NdtConstants k = ndt_constants(0.5, 0.55, 2);
    std::mt19937 rng(5);
    std::uniform_real_distribution<double> t(-0.2, 0.2), a(-3 * kDeg, 3 * kDeg);
    for (int trial = 0; trial < 4; ++trial) {
      Vector6d p = Vector6d::Zero();
      p << 4 + t(rng), 5 + t(rng), 0, 0, 0, 0.3 + a(rng);
      const NdtEvaluation ev = evaluate_ndt_2d(s.map(), scan, p, k, NdtTerms::Hessian);
      ASSERT_GT(ev.matched, 300u);
      const double h = 1e-7;
      for (const int i : {0, 1, 5}) {
        Vector6d pa = p, pb = p;
        pa[i] += h, pb[i] -= h;
        const NdtEvaluation ea = evaluate_ndt_2d(s.map(), scan, pa, k, NdtTerms::Gradient);
        const NdtEvaluation eb = evaluate_ndt_2d(s.map(), scan, pb, k, NdtTerms::Gradient);
        EXPECT_NEAR((ea.score - eb.score) / (2 * h), ev.gradient[i], 1e-5 * std::max(1.0, std::abs(ev.gradient[i])))
            << "gradient " << i << (overlapping ? " (overlapping)" : "");
        const Vector6d fd_h = (ea.gradient - eb.gradient) / (2 * h);
        const double scale = std::max(1.0, ev.hessian.col(i).cwiseAbs().maxCoeff());
        for (const int j : {0, 1, 5}) EXPECT_NEAR(fd_h[j], ev.hessian(j, i), 1e-5 * scale) << "hessian " << j << "," << i;
      }
      EXPECT_EQ(ev.hessian, ev.hessian.transpose());
      // The held parameters have no derivatives.
      for (const int i : {2, 3, 4}) {
        EXPECT_EQ(ev.gradient[i], 0);
        EXPECT_EQ(ev.hessian.row(i).norm(), 0);
      }
    }
  }
}

TEST(Ndt2dScore, TermsAgree) {
  const Scene2d& s = indoor();
  const std::vector<Eigen::Vector2f> scan = s.scan(planar(4, 5, 0.3));
  const NdtConstants k = ndt_constants(0.5, 0.55, 2);
  Vector6d p = Vector6d::Zero();
  p << 4.1, 4.9, 0, 0, 0, 0.32;
  const auto full = evaluate_ndt_2d(s.map(), scan, p, k, NdtTerms::Hessian);
  const auto grad = evaluate_ndt_2d(s.map(), scan, p, k, NdtTerms::Gradient);
  const auto score = evaluate_ndt_2d(s.map(), scan, p, k, NdtTerms::Score);
  EXPECT_EQ(full.score, score.score);
  EXPECT_EQ(full.gradient, grad.gradient);
  EXPECT_EQ(full.matched, score.matched);
  EXPECT_EQ(full.nvtl_sum, score.nvtl_sum);
  EXPECT_EQ(grad.hessian, Matrix6d::Zero());
}

struct Offset {
  double dx, dy, dyaw_deg;
};
const Offset kOffsets[] = {{0.5, 0, 0},   {0, -0.5, 0},   {0, 0, 10},     {0, 0, -10},   {0.35, 0.35, 0},
                           {-0.35, 0.35, 5}, {0.3, -0.4, -8}, {-0.5, 0, 10}, {0, 0.5, -10}, {-0.25, -0.25, 7}};

// Every offset up to 0.5 m / 10 degrees from the true pose comes back to it, coarse to fine over the
// four levels (4 m to 0.5 m cells, four grids each). Within the map's own accuracy: its cells are
// 5 cm pixels of the world's footprint, whose centres lie up to 2.5 cm off the surfaces scanned.
void expect_recovers(const Scene2d& s, const std::vector<Eigen::Isometry3d>& poses, double tolerance_m, double tolerance_deg) {
  const NdtRegistration2d ndt;
  int n = 0;
  for (const Eigen::Isometry3d& truth : poses) {
    const std::vector<Eigen::Vector2f> scan = s.scan(truth, ++n);
    ASSERT_GT(scan.size(), 200u);
    const Vector6d t = vector_from_pose(truth);
    for (const Offset& o : kOffsets) {
      const NdtResult r = align_coarse_to_fine(ndt, s.maps, scan, planar(t[0] + o.dx, t[1] + o.dy, t[5] + o.dyaw_deg * kDeg));
      const Vector6d p = vector_from_pose(r.pose);
      const double error_m = (p.head<2>() - t.head<2>()).norm();
      const double error_deg = std::abs(std::remainder(p[5] - t[5], 2 * M_PI)) / kDeg;
      EXPECT_TRUE(r.converged) << to_string(r.reason) << " at " << t.transpose() << " from " << o.dx << "," << o.dy << "," << o.dyaw_deg;
      EXPECT_LT(error_m, tolerance_m) << "at " << t.transpose() << " from " << o.dx << "," << o.dy << "," << o.dyaw_deg;
      EXPECT_LT(error_deg, tolerance_deg) << "at " << t.transpose() << " from " << o.dx << "," << o.dy << "," << o.dyaw_deg;
      EXPECT_TRUE(r.covariance_valid);
      EXPECT_GT(r.nvtl, 0);
      EXPECT_EQ(r.pose.translation().z(), 0);  // held
    }
  }
}

TEST(Ndt2dRegistration, RecoversOffsetsIndoors) {
  const std::vector<Eigen::Isometry3d> poses{planar(4, 5, 0.3), planar(14, 9.5, -2.0), planar(15, 3, 1.2), planar(2, 9, -0.6)};
  expect_recovers(indoor(true), poses, 0.05, 0.5);
}

TEST(Ndt2dRegistration, RecoversOffsetsInTheStreet) {
  // The demo town's streets, the scanner 1 m above them (walls, buildings, parked cars, poles).
  const std::vector<Eigen::Isometry3d> poses{planar(-90, 10, M_PI / 2), planar(0, -30, 0.1), planar(30, 50, -1.6)};
  expect_recovers(street(), poses, 0.05, 0.5);
}

TEST(Ndt2dRegistration, TheResultDoesNotDependOnTheThreadCount) {
  const Scene2d& s = indoor(true);
  const std::vector<Eigen::Vector2f> scan = s.scan(planar(14, 9.5, -2.0));
  const Eigen::Isometry3d guess = planar(14.3, 9.2, -2.1);
  ASSERT_GT(scan.size(), 2 * 128u);  // more than one block of the reduction
  NdtOptions o;
  o.threads = 1;
  const NdtResult one = align_coarse_to_fine(NdtRegistration2d(o), s.maps, scan, guess);
  o.threads = 2;
  const NdtResult two = align_coarse_to_fine(NdtRegistration2d(o), s.maps, scan, guess);
  o.threads = 7;
  const NdtResult seven = align_coarse_to_fine(NdtRegistration2d(o), s.maps, scan, guess);
  EXPECT_EQ(one.pose.matrix(), two.pose.matrix());
  EXPECT_EQ(one.pose.matrix(), seven.pose.matrix());
  EXPECT_EQ(one.iterations, two.iterations);
  EXPECT_EQ(one.nvtl, seven.nvtl);
  EXPECT_EQ(one.covariance, two.covariance);
}

TEST(Ndt2dRegistration, BadInputGivesAReasonNotAThrow) {
  const Scene2d& s = indoor();
  const NdtRegistration2d ndt;
  const std::vector<Eigen::Vector2f> none;
  EXPECT_EQ(ndt.align(s.map(), none, planar(4, 5, 0)).reason, StopReason::InvalidInput);
  EXPECT_EQ(ndt.align(NdtMap2d{}, s.scan(planar(4, 5, 0)), planar(4, 5, 0)).reason, StopReason::InvalidInput);
  EXPECT_EQ(ndt.align(s.map(), s.scan(planar(4, 5, 0)), planar(NAN, 5, 0)).reason, StopReason::InvalidInput);
  // Far off the map: no overlap.
  const NdtResult off = ndt.align(s.map(), s.scan(planar(4, 5, 0)), planar(400, 5, 0));
  EXPECT_EQ(off.reason, StopReason::NotEnoughOverlap);
  EXPECT_FALSE(off.converged);
  // NaN points are left out, not matched.
  std::vector<Eigen::Vector2f> scan = s.scan(planar(4, 5, 0.3));
  const std::size_t valid = scan.size();
  scan.insert(scan.begin() + 10, Eigen::Vector2f(NAN, 1.f));
  const NdtResult r = ndt.align(s.map(), scan, planar(4.1, 5, 0.3));
  EXPECT_TRUE(r.converged);
  EXPECT_LE(r.matched_points, valid);
}

// A robot driving through the flat's doors at 1 m/s with a 270-degree scanner 0.3 m up (10 Hz, the
// scanner moving during each sweep) and wheel odometry, localized by the Localizer in the 2-D map of
// the flat's footprint: every scan tracked, within the map's own accuracy of the ground truth.
// (Without the odometry, the constant-velocity deskew lags the turn before the second door and the
// matches there are 0.1-0.2 m off, at NVTL 0.72-0.82 against 0.83-1.0 on the rest of the drive.)
TEST(Localizer2d, AnIndoorDriveIsTrackedInThePlanarMap) {
  const Scene2d& s = indoor(true);
  sim::RouteOptions route;
  route.speed = 1.0;
  route.acceleration = 0.5;
  route.lateral_acceleration = 0.5;
  route.corner_radius = 0.8;
  const Trajectory truth = sim::drive_route(s.world.world(), {{2, 1.5}, {6, 1.5}, {6, 5.5}, {13.5, 5.5}, {13.5, 9.0}, {15.5, 9.0}},
                                            route);
  LocalizerOptions o;
  o.filter.leaf = Eigen::Vector3d::Zero();  // 1,081 beams: matched as they are
  use_planar_limits(o);
  Localizer localizer(o);
  localizer.set_maps_2d(s.maps);
  const double t0 = truth.poses.front().t, t1 = truth.poses.back().t;
  localizer.set_initial_pose(t0, truth.poses.front().pose);
  sim::PlanarLidarOptions lidar = s.lidar;
  Eigen::Isometry3d mount = planar(0, 0, 0, s.height);
  std::vector<Eigen::Vector2f> xy;
  std::vector<float> dt;
  std::vector<Eigen::Vector3f> base;
  int scans = 0, tracked = 0;
  double worst = 0, sum = 0, previous = t0;
  for (double t = t0; t + 0.1 < t1; t += 0.1) {
    lidar.seed = static_cast<std::uint64_t>(scans + 1);
    const double sweep = 0.75 * 0.1;  // 270 of 360 degrees at 10 Hz
    const auto start = pose_at(truth, t, 0.1), end = pose_at(truth, t + sweep, 0.1);
    ASSERT_TRUE(start && end);
    const LaserScan scan = sim::planar_scan(s.world, *start * mount, *end * mount, t, t, lidar);
    laser_scan_points(scan, xy, &dt);
    const double last = scan.time_increment * static_cast<double>(scan.ranges.size() - 1);
    base.clear();
    for (std::size_t i = 0; i < xy.size(); ++i) {
      base.push_back((mount * Eigen::Vector3d(xy[i].x(), xy[i].y(), 0)).cast<float>());
      dt[i] -= static_cast<float>(last);  // before the scan's stamp, its last beam
    }
    // Wheel odometry: the motion since the last scan, from the truth.
    const double now = t + last;
    std::optional<Twist> odometry;
    if (scans > 0) odometry = twist_between(*pose_at(truth, previous, 0.1), *pose_at(truth, now, 0.1), now - previous);
    previous = now;
    const Localization l = localizer.process(now, base, dt, odometry);
    ++scans;
    const Eigen::Isometry3d at = *pose_at(truth, t + last, 0.1);
    const double error = (l.pose.translation() - at.translation()).head<2>().norm();
    if (l.state == TrackingState::Tracking) {
      ++tracked;
      worst = std::max(worst, error);
      sum += error;
    }
    EXPECT_EQ(l.state, TrackingState::Tracking) << "at " << t - t0 << " s: " << l.reason << ", nvtl " << l.ndt.nvtl
                                                << ", sigma " << horizontal_sigma(l.ndt).longest << " / ratio "
                                                << horizontal_sigma(l.ndt).ratio();
  }
  EXPECT_GT(scans, 150);
  EXPECT_EQ(tracked, scans);
  EXPECT_LT(worst, 0.06);
  EXPECT_LT(sum / tracked, 0.03);
  std::printf("2-D drive: %d scans, %d tracked, mean error %.4f m, worst %.4f m\n", scans, tracked, sum / std::max(1, tracked), worst);
}

// A long plain corridor does not pin the pose down along it: its match's uncertainty ellipse is
// longer than kPlanarMaxSigmaRatio times its width, and the Localizer does not believe it; where
// the corridor opens into a square full of buildings it does.
TEST(Localizer2d, AMatchInAPlainCorridorIsDegenerate) {
  const sim::World w = sim::read_world(std::string(NDTLOC_SOURCE_DIR) + "/tests/runtime/scenes/corridor.world.yaml");
  const sim::RayCaster caster(w, false);
  const NdtPyramid2d maps = NdtPyramid2d::build(occupied_surface_points(sim::world_footprint(w, 1.0, 0.05)), kLevels, {});
  sim::PlanarLidarOptions lidar;
  lidar.fov_deg = 270, lidar.beams = 1081, lidar.range_max = 30;
  auto ratio_at = [&](double x) {
    const Eigen::Isometry3d sensor = planar(x, 0.5, 0.02, 1.0);
    std::vector<Eigen::Vector2f> scan;
    laser_scan_points(sim::planar_scan(caster, sensor, sensor, 0, 0, lidar), scan);
    return horizontal_sigma(NdtRegistration2d().align(maps.finest(), scan, planar(x + 0.2, 0.4, 0.03))).ratio();
  };
  EXPECT_GT(ratio_at(100), kPlanarMaxSigmaRatio);  // the middle: 4.8 measured
  EXPECT_LT(ratio_at(-20), kPlanarMaxSigmaRatio);  // the square before it
}

LaserScan scan_of(std::size_t n, float min, float max) {
  LaserScan s;
  s.angle_min = min;
  s.angle_max = max;
  s.angle_increment = n > 1 ? (max - min) / static_cast<float>(n - 1) : 0;
  s.range_min = 0.1f;
  s.range_max = 10.f;
  s.ranges.assign(n, 2.f);
  return s;
}

TEST(LaserScan, ReadingsBecomePointsAndTheRestIsCounted) {
  LaserScan s = scan_of(5, -1.f, 1.f);
  s.time_increment = 0.001f;
  s.ranges = {1.f, NAN, INFINITY, 0.05f, 20.f};
  std::vector<Eigen::Vector2f> points;
  std::vector<float> dt;
  const LaserScanCounts c = laser_scan_points(s, points, &dt);
  EXPECT_EQ(c.points, 1u);
  EXPECT_EQ(c.non_finite, 2u);
  EXPECT_EQ(c.out_of_range, 2u);
  ASSERT_EQ(points.size(), 1u);
  EXPECT_NEAR(points[0].x(), std::cos(-1.0), 1e-6);
  EXPECT_NEAR(points[0].y(), std::sin(-1.0), 1e-6);
  s.ranges = {1.f, 1.f, 1.f, 1.f, 3.f};
  laser_scan_points(s, points, &dt);
  ASSERT_EQ(points.size(), 5u);
  EXPECT_NEAR(points[2].x(), 1.f, 1e-6);  // angle 0: straight ahead
  EXPECT_NEAR(points[4].x(), 3 * std::cos(1.0), 1e-6);
  EXPECT_FLOAT_EQ(dt[4], 0.004f);
  // A clockwise scanner: angles decreasing with a negative increment.
  LaserScan cw = scan_of(5, 1.f, -1.f);
  EXPECT_EQ(laser_scan_layout_error(cw), "");
  laser_scan_points(cw, points);
  EXPECT_NEAR(points[0].y(), 2 * std::sin(1.0), 1e-6);
}

TEST(LaserScan, MalformedLayoutsAreRefusedWithTheReason) {
  auto error = [](const LaserScan& s) { return laser_scan_layout_error(s); };
  auto has = [](const std::string& s, const char* what) { return s.find(what) != std::string::npos; };
  EXPECT_EQ(error(scan_of(181, -1.5f, 1.5f)), "");
  LaserScan s = scan_of(181, -1.5f, 1.5f);
  s.ranges.resize(170);  // fewer ranges than the angles give
  EXPECT_TRUE(has(error(s), "170 ranges where the angles give 181.0 beams")) << error(s);
  s = scan_of(181, -1.5f, 1.5f);
  s.angle_increment = -s.angle_increment;  // negative increment while angle_max > angle_min
  EXPECT_TRUE(has(error(s), "runs against")) << error(s);
  s = scan_of(181, -1.5f, 1.5f);
  s.angle_increment = 0;
  EXPECT_TRUE(has(error(s), "angle_increment is 0")) << error(s);
  s = scan_of(181, -1.5f, 1.5f);
  s.angle_min = NAN;
  EXPECT_TRUE(has(error(s), "not finite")) << error(s);
  s = scan_of(181, -1.5f, 1.5f);
  s.range_max = 0.05f;
  EXPECT_TRUE(has(error(s), "are not limits")) << error(s);
  s = scan_of(181, -1.5f, 1.5f);
  s.intensities.assign(3, 1.f);
  EXPECT_TRUE(has(error(s), "3 intensities for 181 ranges")) << error(s);
  s = scan_of(181, -1.5f, 1.5f);
  s.ranges.clear();
  EXPECT_TRUE(has(error(s), "no ranges")) << error(s);
  std::vector<Eigen::Vector2f> points;
  s = scan_of(181, -1.5f, 1.5f);
  s.ranges.resize(200);
  try {
    laser_scan_points(s, points);
    FAIL() << "a malformed scan converted";
  } catch (const std::invalid_argument& e) {
    EXPECT_TRUE(has(e.what(), "LaserScan: 200 ranges where the angles give 181.0")) << e.what();
  }
}

}  // namespace
}  // namespace ndtloc
