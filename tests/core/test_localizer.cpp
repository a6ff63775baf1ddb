// Deskew, the odometry buffer and the Localizer's states on a synthetic town block.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

#include "ndtloc/core/deskew.hpp"
#include "ndtloc/core/localizer.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/odometry.hpp"
#include "ndtloc/core/pose.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

TEST(Deskew, IntegrateAndTwistBetweenAreInverse) {
  Twist w;
  w.linear = {8, 0.3, -0.1}, w.angular = {0.02, -0.05, 0.5};
  const Eigen::Isometry3d from = pose_from_vector((Vector6d() << 3, -2, 1, 0.1, -0.05, 1.2).finished());
  const Eigen::Isometry3d to = from * integrate(w, 0.1);
  const Twist back = twist_between(from, to, 0.1);
  EXPECT_LT((back.linear - w.linear).norm(), 1e-9);
  EXPECT_LT((back.angular - w.angular).norm(), 1e-9);
  // A quarter turn at 1 rad/s and 1 m/s is an arc of radius 1: (1, 1) after pi/2 s.
  Twist arc;
  arc.linear = {1, 0, 0}, arc.angular = {0, 0, 1};
  const Eigen::Isometry3d q = integrate(arc, M_PI / 2);
  EXPECT_NEAR(q.translation().x(), 1, 1e-12);
  EXPECT_NEAR(q.translation().y(), 1, 1e-12);
}

// Rotations too small for the closed forms (1 - cos t is 0 in doubles below about 1e-8 rad): a
// vehicle at rest matched to the same pose twice once gave a NaN twist, and every pose after it NaN.
TEST(Deskew, TinyRotationsStayFiniteAndExact) {
  for (const double angle : {0.0, 3e-9, 1e-8, 5e-8, 1e-6, 9e-5, 2e-4}) {
    Twist w;
    w.linear = {2, -1, 0.5}, w.angular = Eigen::Vector3d(0.3, -0.2, 1).normalized() * (angle / 0.1);
    const Eigen::Isometry3d from = pose_from_vector((Vector6d() << 3, -2, 1, 0.1, -0.05, 1.2).finished());
    const Twist back = twist_between(from, from * integrate(w, 0.1), 0.1);
    ASSERT_TRUE(back.linear.allFinite() && back.angular.allFinite()) << angle;
    EXPECT_LT((back.linear - w.linear).norm(), 1e-7) << angle;
    EXPECT_LT((back.angular - w.angular).norm(), 1e-7) << angle;
  }
}

// Points of a static world seen from a moving, turning body at their own times come out where the
// body at the reference time sees them.
TEST(Deskew, UndoesTheMotionOfAScan) {
  Twist w;
  w.linear = {10, 0, 0}, w.angular = {0, 0, 0.5};  // 10 m/s, 29 deg/s
  std::vector<Eigen::Vector3f> measured, expected;
  std::vector<float> dt;
  for (int i = 0; i < 100; ++i) {
    const double t = -0.1 + 0.001 * i;  // the last 0.1 s before the reference time
    const Eigen::Vector3d world(20 * std::cos(i * 0.3), 20 * std::sin(i * 0.3), 1.0 + 0.01 * i);
    // The body at t, relative to the body at the reference: integrate(w, t).
    measured.push_back((integrate(w, t).inverse() * world).cast<float>());
    expected.push_back(world.cast<float>());
    dt.push_back(static_cast<float>(t));
  }
  std::vector<Eigen::Vector3f> out(measured.size());
  deskew(measured, dt, w, out);
  for (std::size_t i = 0; i < out.size(); ++i) EXPECT_LT((out[i] - expected[i]).norm(), 2e-4) << i;
  EXPECT_THROW(deskew(measured, std::span(dt).first(3), w, out), std::invalid_argument);
}

TEST(Odometry, MeanTwistOverAnInterval) {
  TwistBuffer b(10);
  for (int i = 0; i <= 100; ++i) b.add({i * 0.02, 0.1 * i, 0.01 * i});  // speed 5 t, yaw rate 0.5 t
  b.add({1.0, 99, 99});  // out of order: ignored
  const auto w = b.mean_twist(0.4, 0.6);
  ASSERT_TRUE(w);
  EXPECT_NEAR(w->linear.x(), 2.5, 1e-9);  // the mean of 5 t over [0.4, 0.6]
  EXPECT_NEAR(w->angular.z(), 0.25, 1e-9);
  EXPECT_FALSE(b.mean_twist(2.5, 2.6));   // beyond the samples
  EXPECT_FALSE(b.mean_twist(0.6, 0.4));
  // A gyro's three rates, averaged alike.
  TwistBuffer gyro(10);
  for (int i = 0; i <= 100; ++i) {
    Twist w;
    w.angular = Eigen::Vector3d(0.01, -0.02 * i, 0.5);
    gyro.add(i * 0.005, w);
  }
  const auto g = gyro.mean_twist(0.1, 0.2);
  ASSERT_TRUE(g);
  EXPECT_NEAR(g->angular.x(), 0.01, 1e-12);
  EXPECT_NEAR(g->angular.y(), -0.02 * 30, 1e-9);  // -0.02 * 200 t at the interval's middle, 0.15
  EXPECT_NEAR(g->angular.z(), 0.5, 1e-12);
  EXPECT_EQ(g->linear, Eigen::Vector3d::Zero());
}

// A looping recording: samples from the start again. Older than all it keeps (10 s), the buffer starts
// again from them; older than the newest only, they came late and are ignored.
TEST(Odometry, AClockGoingBackStartsTheBufferAgain) {
  TwistBuffer b(10);
  for (int i = 0; i <= 1000; ++i) b.add({100 + i * 0.02, 5.0, 0.0});  // 100 .. 120 s at 5 m/s
  b.add({119.0, 99, 0});                                             // late: ignored
  EXPECT_NEAR(b.mean_twist(118.9, 119.1)->linear.x(), 5.0, 1e-12);
  for (int i = 0; i <= 50; ++i) b.add({100 + i * 0.02, 2.0, 0.0});  // 100 s again, 2 m/s
  EXPECT_EQ(b.latest(), 101.0);
  ASSERT_TRUE(b.mean_twist(100.2, 100.8));
  EXPECT_NEAR(b.mean_twist(100.2, 100.8)->linear.x(), 2.0, 1e-12);
}

// Over a long span through a curve the buffer's dead reckoning stays on the path where the mean
// twist, taken as constant, does not: a half circle (10 m radius, 5 m/s, 6.3 s) after 2 s straight.
TEST(Odometry, MotionOverALongSpanDeadReckonsWhereTheMeanTwistCannot) {
  TwistBuffer b(std::numeric_limits<double>::infinity());
  const double v = 5, r = 10, turn = M_PI * r / v;
  for (int i = 0; i * 0.02 <= 2 + turn + 1e-9; ++i) {
    const double t = i * 0.02;
    b.add({t, v, t < 2 ? 0.0 : v / r});
  }
  const double t1 = 2 + turn;
  const auto m = b.motion(0, t1);
  ASSERT_TRUE(m);
  // 10 m straight, then the half circle: 10 m ahead, 20 m to the left, heading back.
  // (within the 0.1 m the 50 Hz samples blur the curve's onset by)
  EXPECT_LT((m->translation() - Eigen::Vector3d(10, 20, 0)).norm(), 0.15) << m->translation().transpose();
  EXPECT_NEAR(std::abs(Eigen::AngleAxisd(m->linear()).angle()), M_PI, 0.02);
  const Eigen::Isometry3d mean = integrate(*b.mean_twist(0, t1), t1);
  EXPECT_GT((mean.translation() - Eigen::Vector3d(10, 20, 0)).norm(), 5.0);  // what the mean gives
  EXPECT_FALSE(b.motion(0, t1 + 1));  // beyond the samples
}

// Dead reckoning a quarter circle of radius 10 m at 5 m/s from 50 Hz samples stays on the circle.
TEST(Odometry, MotionBetweenSamplesDeadReckonsAnArc) {
  const double v = 5, w = v / 10, duration = (M_PI / 2) / w;
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  const int steps = static_cast<int>(std::round(duration / 0.02));
  for (int i = 0; i < steps; ++i)
    pose = pose * motion_between({i * 0.02, v, w}, {(i + 1) * 0.02, v, w});
  const double heading = w * steps * 0.02;  // ~90 degrees; constant twist integrates exactly
  EXPECT_NEAR(pose.translation().x(), 10 * std::sin(heading), 1e-9);
  EXPECT_NEAR(pose.translation().y(), 10 * (1 - std::cos(heading)), 1e-9);
  EXPECT_NEAR(std::atan2(pose.linear()(1, 0), pose.linear()(0, 0)), heading, 1e-9);
}

class LocalizerOnATownBlock : public ::testing::Test {
 protected:
  void SetUp() override {
    const PointCloud town = testing::make_town_block_cloud();
    world_ = finite_points(town);
    LocalizerOptions o;
    o.filter.leaf = Eigen::Vector3d::Constant(0.5);
    o.ndt.threads = 2;
    o.min_nvtl = 1.0;  // NVTL depends on the scene and voxel size: this block scores 1.32 when right
    localizer_ = Localizer(o);
    NdtMapOptions m;
    m.resolution = 1.0;
    localizer_.set_map(NdtMap::build(world_, m));
  }
  // What a body at `pose` sees of the world within 30 m (no motion within the scan).
  std::vector<Eigen::Vector3f> scan_from(const Eigen::Isometry3d& pose) const {
    std::vector<Eigen::Vector3f> s;
    const Eigen::Isometry3f inv = pose.inverse().cast<float>();
    for (std::size_t i = 0; i < world_.size(); i += 7) {
      const Eigen::Vector3f p = inv * world_[i];
      if (p.head<2>().norm() < 30) s.push_back(p);
    }
    return s;
  }
  std::vector<Eigen::Vector3f> world_;
  Localizer localizer_;
};

TEST_F(LocalizerOnATownBlock, TracksAndSaysLostWhenTheScanDoesNotFit) {
  auto truth = [](double t) { return pose_from_vector((Vector6d() << 2 + 5 * t, -6, 0.1, 0, 0, 0.3).finished()); };
  EXPECT_EQ(localizer_.process(0, scan_from(truth(0))).reason, "no initial pose");
  localizer_.set_initial_pose(0, truth(0) * pose_from_vector((Vector6d() << 0.4, -0.3, 0, 0, 0, 0.03).finished()));
  EXPECT_EQ(localizer_.state(), TrackingState::Initializing);
  for (int k = 0; k < 6; ++k) {
    const double t = 0.1 * k;
    const Localization l = localizer_.process(t, scan_from(truth(t)));
    EXPECT_TRUE(l.good) << k << " " << l.reason << " nvtl " << l.ndt.nvtl << " " << to_string(l.ndt.reason) << " pts " << l.ndt.source_points;
    EXPECT_EQ(l.state, TrackingState::Tracking);
    EXPECT_LT((l.pose.translation() - truth(t).translation()).norm(), 0.05) << k;
  }
  // Constant velocity learnt: the prediction runs ahead at 5 m/s.
  EXPECT_NEAR(localizer_.twist().linear.norm(), 5.0, 0.2);
  // A scan of somewhere else entirely: not believed, the prediction is reported, covariance grows.
  std::vector<Eigen::Vector3f> elsewhere = scan_from(truth(0.6));
  for (auto& p : elsewhere) p = Eigen::Vector3f(p.y() * 1.7f, -p.x() * 0.6f, p.z() + 3.0f);
  const Localization bad = localizer_.process(0.6, elsewhere);
  EXPECT_FALSE(bad.good);
  EXPECT_EQ(bad.state, TrackingState::Lost);
  EXPECT_LT((bad.pose.translation() - bad.prediction.translation()).norm(), 1e-9);
  // ... with the prediction's own uncertainty: 0.1 s of constant velocity learnt over 0.1 s.
  EXPECT_DOUBLE_EQ(bad.covariance(0, 0), bad.uncertainty.position * bad.uncertainty.position);
  EXPECT_GT(bad.uncertainty.position, 0.05);
  EXPECT_LT(bad.uncertainty.position, 0.2);
  // The real scan again: re-localized.
  const Localization back = localizer_.process(0.7, scan_from(truth(0.7)));
  EXPECT_TRUE(back.good) << back.reason;
  EXPECT_EQ(back.state, TrackingState::Tracking);
  EXPECT_EQ(back.starts, 1);  // the prediction convinced: no further start
  EXPECT_LT((back.pose.translation() - truth(0.7).translation()).norm(), 0.05);
  // An empty scan is no match, never an exception.
  const Localization empty = localizer_.process(0.8, {});
  EXPECT_FALSE(empty.good);
}

// A start 2 m and 10 degrees off that the guess alone does not fix: with a budget of a few
// iterations a scan, the search is spread over scans (each goes on where the last stopped) and
// still finds the pose, each scan running the guess and a start or two, not all 27.
TEST_F(LocalizerOnATownBlock, ABudgetedSearchGoesOnOverScansAndFindsThePose) {
  LocalizerOptions o = localizer_.options();
  o.search_iterations = 10;
  Localizer budgeted(o);
  budgeted.set_map(localizer_.map());
  const Eigen::Isometry3d truth = pose_from_vector((Vector6d() << 2, -6, 0.1, 0, 0, 0.3).finished());
  budgeted.set_initial_pose(0, truth * pose_from_vector((Vector6d() << -2.0, 0.5, 0, 0, 0, -0.17).finished()));
  const auto scan = scan_from(truth);
  int scans = 0;
  Localization l;
  for (; scans < 30 && !l.good; ++scans) {
    l = budgeted.process(0.1 * scans, scan);
    EXPECT_LE(l.starts, 3) << scans;
  }
  ASSERT_TRUE(l.good) << l.reason;
  EXPECT_GT(scans, 1);  // the guess alone did not do it
  EXPECT_LT((l.pose.translation() - truth.translation()).norm(), 0.05);
}

// With background_search a lost scan is matched at the prediction only and asks for a search; what
// a search run elsewhere finds for it moves the estimate, and the next scan tracks from there.
TEST_F(LocalizerOnATownBlock, InTheBackgroundModeALostScanMatchesOnceAndTakesWhatTheSearchFinds) {
  LocalizerOptions o = localizer_.options();
  o.background_search = true;
  Localizer l(o);
  l.set_map(localizer_.map());
  const Eigen::Isometry3d truth = pose_from_vector((Vector6d() << 2, -6, 0.1, 0, 0, 0.3).finished());
  l.set_initial_pose(0, truth * pose_from_vector((Vector6d() << -2.0, 0.5, 0, 0, 0, -0.17).finished()));
  const auto scan = scan_from(truth);
  const Localization first = l.process(0.1, scan);
  ASSERT_FALSE(first.good);
  EXPECT_TRUE(first.search_wanted);
  EXPECT_EQ(first.starts, 1);
  EXPECT_LT((first.pose.translation() - first.prediction.translation()).norm(), 1e-9);
  // The search, as a worker would run it: the scan as matched, around its prediction.
  RelocalizationSearch search(search_grid(o));
  const NdtRegistration ndt(o.ndt);
  const ScanMatcher matcher(ndt, l.maps());
  const SearchOutcome found = search.run(matcher, l.matched_points(), first.prediction, 0, false, [&](const NdtResult& m) {
    return search_convinces(matcher, l.matched_points(), m, o);
  });
  ASSERT_TRUE(found.accepted);
  EXPECT_LT((found.best.pose.translation() - truth.translation()).norm(), 0.05);
  const Localization still = l.process(0.2, scan);  // the search has not reported yet
  EXPECT_FALSE(still.good);
  EXPECT_EQ(still.starts, 1);
  l.relocalize(0.1, first.prediction, found.best);
  const Localization next = l.process(0.3, scan);
  EXPECT_TRUE(next.good) << next.reason;
  EXPECT_EQ(next.starts, 1);
  EXPECT_LT((next.pose.translation() - truth.translation()).norm(), 0.05);
}

// A car that stops between keyframes far apart (at a light, 20 s): constant velocity would put it
// 100 m on, off the block; beyond the time its uncertainty allows, the estimate holds still, and
// the scan is matched from there too - tracked on the next scan, not lost.
TEST_F(LocalizerOnATownBlock, AStopBetweenKeyframesFarApartIsFoundWhereTheEstimateHolds) {
  const std::vector<double> levels = {4, 2, 1};
  Localizer l(localizer_.options());
  l.set_maps(NdtPyramid::build(world_, levels));
  auto truth = [](double t) { return pose_from_vector((Vector6d() << 2 + 2 * std::min(t, 0.6), -6, 0.1, 0, 0, 0.3).finished()); };
  l.set_initial_pose(0, truth(0));
  for (int k = 0; k < 6; ++k) ASSERT_TRUE(l.process(0.1 * k, scan_from(truth(0.1 * k))).good) << k;
  const Localization after_stop = l.process(20.5, scan_from(truth(20.5)));
  EXPECT_GT((after_stop.prediction.translation() - truth(20.5).translation()).norm(), 35);
  EXPECT_TRUE(after_stop.good) << after_stop.reason;
  EXPECT_EQ(after_stop.state, TrackingState::Tracking);
  EXPECT_LT((after_stop.pose.translation() - truth(20.5).translation()).norm(), 0.05);
}

// The covariance a good match is reported with, mode by mode: the Laplace approximation as the match
// computed it; the resampled one that and a positive semi-definite part more (here no deskew: the
// scans have no point times); fixed, the configured sigmas.
TEST_F(LocalizerOnATownBlock, TheReportedCovarianceFollowsItsMode) {
  const Eigen::Isometry3d truth = pose_from_vector((Vector6d() << 2, -6, 0.1, 0, 0, 0.3).finished());
  for (const CovarianceMode mode : {CovarianceMode::Laplace, CovarianceMode::Resample, CovarianceMode::Fixed}) {
    LocalizerOptions o = localizer_.options();
    o.covariance = mode;
    Localizer l(o);
    l.set_map(localizer_.map());
    l.set_initial_pose(0, truth);
    const Localization good = l.process(0, scan_from(truth));
    ASSERT_TRUE(good.good) << to_string(mode) << " " << good.reason;
    using Matrix6 = Eigen::Matrix<double, 6, 6>;
    const Matrix6 added = good.covariance - good.ndt.covariance;
    if (mode == CovarianceMode::Laplace) EXPECT_TRUE(added.isZero(0));
    if (mode == CovarianceMode::Resample) {
      EXPECT_GE(Eigen::SelfAdjointEigenSolver<Matrix6>(added).eigenvalues().minCoeff(), -1e-15);
      EXPECT_GT((added.topLeftCorner<2, 2>().trace()), 0);  // the shifted grid moved the match
    }
    if (mode == CovarianceMode::Fixed) {
      EXPECT_DOUBLE_EQ(good.covariance(0, 0), o.fixed_position_sigma * o.fixed_position_sigma);
      EXPECT_DOUBLE_EQ(good.covariance(5, 5), o.fixed_rotation_sigma * o.fixed_rotation_sigma);
    }
  }
}

TEST_F(LocalizerOnATownBlock, NoMapIsReportedNotMatched) {
  Localizer bare;
  bare.set_initial_pose(0, Eigen::Isometry3d::Identity());
  const Localization l = bare.process(0.1, scan_from(Eigen::Isometry3d::Identity()));
  EXPECT_FALSE(l.good);
  EXPECT_EQ(l.reason, "no map");
}

}  // namespace
}  // namespace ndtloc
