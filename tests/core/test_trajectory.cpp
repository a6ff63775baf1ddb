// Trajectory evaluation on hand-made trajectories whose errors are known in closed form, and the TUM
// reader/writer.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <filesystem>
#include <cerrno>
#include <fstream>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

Eigen::Isometry3d pose(double x, double y, double z, double yaw_deg) {
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.linear() = Eigen::AngleAxisd(yaw_deg * M_PI / 180, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  p.translation() = Eigen::Vector3d(x, y, z);
  return p;
}

// Along x at 1 m/s for 100 s, 10 poses a second.
Trajectory straight_line() {
  Trajectory t;
  for (int i = 0; i <= 1000; ++i) t.poses.push_back({i * 0.1, pose(i * 0.1, 0, 0, 0), {}});
  return t;
}

TEST(TrajectoryEval, ConstantOffsetIsTheAteAndLeavesNoRelativeError) {
  const Trajectory ref = straight_line();
  Trajectory est = ref;
  for (auto& s : est.poses) s.pose.translation() += Eigen::Vector3d(0.03, 0.04, 0);
  const auto e = evaluate(est, ref);
  EXPECT_EQ(e.matched, 1001u);
  EXPECT_NEAR(e.translation.rmse, 0.05, 1e-12);
  EXPECT_NEAR(e.translation.median, 0.05, 1e-12);
  EXPECT_NEAR(e.translation.max, 0.05, 1e-12);
  EXPECT_NEAR(e.yaw_deg.max, 0.0, 1e-12);
  EXPECT_NEAR(e.rpe.max, 0.0, 1e-9);
  EXPECT_EQ(e.rpe.count, 901u);  // pairs 10 m apart: i = 0..900
  EXPECT_EQ(e.within_bound, 1.0);
}

TEST(TrajectoryEval, ConstantYawErrorShowsInYawAndInTheRelativeError) {
  const Trajectory ref = straight_line();
  Trajectory est = ref;
  for (auto& s : est.poses) s.pose.linear() = pose(0, 0, 0, 1.0).linear();
  const auto e = evaluate(est, ref);
  EXPECT_NEAR(e.yaw_deg.rmse, 1.0, 1e-9);
  EXPECT_NEAR(e.translation.max, 0.0, 1e-12);
  EXPECT_EQ(e.within_bound, 0.0);  // 1 degree > 0.5
  // 10 m of motion seen rotated by 1 degree: off by the chord 2 * 10 * sin(0.5 degrees).
  EXPECT_NEAR(e.rpe.rmse, 20 * std::sin(0.5 * M_PI / 180), 1e-9);
}

TEST(TrajectoryEval, InterpolationGapsAndExtras) {
  Trajectory ref = straight_line();
  // A 2 s hole in the reference (t in (50, 52)): estimates there have nothing to compare with.
  ref.poses.erase(ref.poses.begin() + 501, ref.poses.begin() + 520);
  Trajectory est;
  est.extra_names = {"latency_ms"};
  for (int i = 0; i < 1000; ++i) {
    const double t = i * 0.1 + 0.05;  // halfway between reference poses
    est.poses.push_back({t, pose(t, 0.1 * std::sin(t), 0, 0), {double(i % 10)}});
  }
  est.poses.push_back({200.0, pose(0, 0, 0, 0), {0}});  // after the reference ends
  const auto e = evaluate(est, ref);
  EXPECT_EQ(e.estimated, 1001u);
  EXPECT_EQ(e.matched, 1000u - 20u);  // the 20 estimates in the hole, and the one after the end
  double max = 0;
  for (int i = 0; i < 1000; ++i) {
    const double t = i * 0.1 + 0.05;
    if (t > 50 && t < 52) continue;
    max = std::max(max, std::abs(0.1 * std::sin(t)));
  }
  EXPECT_NEAR(e.translation.max, max, 1e-9);  // linear interpolation is exact on a straight line
  ASSERT_EQ(e.extras.size(), 1u);
  EXPECT_EQ(e.extras[0].first, "latency_ms");
  EXPECT_EQ(e.extras[0].second.max, 9.0);
  EXPECT_EQ(e.extras[0].second.median, 4.0);  // 1001 values: 101 zeros, 100 of each of 1..9
}

// NEES e' S^-1 e with the estimate's own covariance columns: errors drawn from the stated covariance
// give 95 % within 5.99 and a mean of 2; a covariance a tenth as large (in sigma) gives far less.
TEST(TrajectoryEval, CovarianceConsistencyIsTheNeesOfTrackingPoses) {
  const Trajectory ref = straight_line();
  std::mt19937 rng(3);
  std::normal_distribution<double> unit;
  const auto estimate = [&](double stated_sigma) {
    Trajectory est;
    est.extra_names = {"state", "cov_xx", "cov_xy", "cov_yy", "cov_yawyaw"};
    rng.seed(3);
    for (const StampedPose& r : ref.poses) {
      // Errors of 2 cm along x, 1 cm along y; 90 % of the poses tracking.
      const double ex = 0.02 * unit(rng), ey = 0.01 * unit(rng);
      const bool tracking = est.poses.size() % 10 != 9;
      Eigen::Isometry3d p = r.pose;
      p.translation() += Eigen::Vector3d(ex, ey, 0) + (tracking ? Eigen::Vector3d::Zero() : Eigen::Vector3d(5, 0, 0));
      const double sx = 0.02 * stated_sigma, sy = 0.01 * stated_sigma;
      est.poses.push_back({r.t, p, {tracking ? 1.0 : 2.0, sx * sx, 0.0, sy * sy, 1e-6}});
    }
    return est;
  };
  const auto right = evaluate(estimate(1.0), ref);
  EXPECT_EQ(right.nees.count, ref.poses.size() - ref.poses.size() / 10);  // the lost (5 m off, a prediction) not judged
  EXPECT_NEAR(right.nees.within_95, 0.95, 0.02);
  EXPECT_NEAR(right.nees.mean, 2.0, 0.2);
  const auto over_confident = evaluate(estimate(0.1), ref);
  EXPECT_LT(over_confident.nees.within_95, 0.2);
  EXPECT_NEAR(over_confident.nees.mean, 200, 20);
  // The reference's own error, added: an over-confident estimate of a noisy reference looks better.
  EvalOptions with_reference;
  with_reference.reference_sigma = 0.02;
  EXPECT_GT(evaluate(estimate(0.1), ref, with_reference).nees.within_95, 0.9);
  // The covariance columns are judged, not summarised; an estimate without them has no NEES.
  ASSERT_EQ(right.extras.size(), 1u);
  EXPECT_EQ(right.extras[0].first, "state");
  Trajectory plain = ref;
  EXPECT_EQ(evaluate(plain, ref).nees.count, 0u);
}

TEST(TrajectoryEval, YawWrapsAroundTheHalfTurn) {
  EXPECT_NEAR(angle_difference(179 * M_PI / 180, -179 * M_PI / 180) * 180 / M_PI, -2.0, 1e-9);
  EXPECT_NEAR(yaw_of(pose(0, 0, 0, -179)) * 180 / M_PI, -179.0, 1e-9);
  Trajectory ref, est;
  for (int i = 0; i < 10; ++i) {
    ref.poses.push_back({double(i), pose(i, 0, 0, 179.9), {}});
    est.poses.push_back({double(i), pose(i, 0, 0, -179.9), {}});
  }
  EXPECT_NEAR(evaluate(est, ref).yaw_deg.max, 0.2, 1e-9);
}

TEST(Tum, RoundTripWithExtraColumnsAndErrors) {
  testing::TempDir dir;
  Trajectory t;
  t.extra_names = {"latency_ms", "iterations"};
  for (int i = 0; i < 5; ++i) t.poses.push_back({1e9 + i * 0.1, pose(i, -i, 0.5, 10 * i), {1.5 * i, double(i)}});
  io::write_tum(dir.file("t.tum"), t);
  const Trajectory back = io::read_tum(dir.file("t.tum"));
  ASSERT_EQ(back.poses.size(), 5u);
  EXPECT_EQ(back.extra_names, t.extra_names);
  for (int i = 0; i < 5; ++i) {
    EXPECT_NEAR(back.poses[i].t, t.poses[i].t, 1e-6);
    EXPECT_TRUE(back.poses[i].pose.isApprox(t.poses[i].pose, 1e-6));
    EXPECT_EQ(back.poses[i].extra, t.poses[i].extra);
  }
  struct Case {
    const char* text;
    const char* error;
  };
  for (const Case& c : {Case{"0 1 2 3 0 0 0\n", ":1: 7 columns, a pose needs 8"},
                        Case{"# a comment\n0 1 2 3 0 0 0 1\n1 1 2 x 0 0 0 1\n", ":3: column 4 'x' is not a number"},
                        Case{"0 0 0 0 0 0 0 0\n", ":1: the quaternion is zero"},
                        Case{"0 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1 5\n", ":2: 9 columns, the lines before have 8"},
                        Case{"2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n", ":2: time 1 comes before the previous line's"}}) {
    {
      std::ofstream(dir.file("bad.tum")) << c.text;
    }
    try {
      io::read_tum(dir.file("bad.tum"));
      ADD_FAILURE() << c.text;
    } catch (const io::TrajectoryError& e) {
      EXPECT_NE(std::string(e.what()).find(c.error), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.tum"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
// A disk that is full (/dev/full: every write fails with ENOSPC): write() throws naming the file and
// the reason, try_write() counts the line and goes on; a directory that cannot hold the file is
// refused when the writer is made.
TEST(Tum, AFullDiskIsCountedByTryWriteAndThrownByWrite) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  io::TumWriter w("/dev/full", {"latency_ms"});
  const double extra[] = {2.5};
  EXPECT_FALSE(w.try_write(1.0, Eigen::Isometry3d::Identity(), extra));
  EXPECT_FALSE(w.try_write(1.1, Eigen::Isometry3d::Identity(), extra));
  EXPECT_EQ(w.lost(), 2u);
  EXPECT_EQ(w.written(), 0u);
  EXPECT_EQ(w.error(), ENOSPC);
  try {
    w.write(1.2, Eigen::Isometry3d::Identity(), extra);
    ADD_FAILURE();
  } catch (const io::TrajectoryError& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: write failed: No space left on device"), std::string::npos) << e.what();
  }
  EXPECT_THROW(io::TumWriter("/nonexistent-dir/t.tum", {}), io::TrajectoryError);
  // A writable file takes every line, the header first.
  testing::TempDir dir;
  {
    io::TumWriter ok(dir.file("t.tum"), {"latency_ms"});
    EXPECT_TRUE(ok.try_write(1.0, Eigen::Isometry3d::Identity(), extra));
  }
  EXPECT_EQ(io::read_tum(dir.file("t.tum")).poses.size(), 1u);
}

}  // namespace ndtloc
