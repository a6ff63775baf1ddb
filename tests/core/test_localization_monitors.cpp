// The localization monitors: the error ellipse of a covariance, and the estimate against the wheels'
// dead reckoning (pose_instability.hpp).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ndtloc/core/diagnostic_level.hpp"
#include "ndtloc/core/error_ellipse.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/pose_instability.hpp"

namespace ndtloc {
namespace {

Matrix6d horizontal(double xx, double xy, double yy, double yaw = 1e-6) {
  Matrix6d c = Matrix6d::Identity() * 1e-6;
  c(0, 0) = xx, c(0, 1) = c(1, 0) = xy, c(1, 1) = yy, c(5, 5) = yaw;
  return c;
}

Eigen::Isometry3d at(double x, double y, double heading) { return pose_from_vector((Vector6d() << x, y, 0, 0, 0, heading).finished()); }

TEST(ErrorEllipse, RadiiAreScaledSigmasAndTheLateralExtentFollowsTheHeading) {
  // 0.4 m sigma along x, 0.1 m along y: a car heading along x is uncertain along the road.
  const ErrorEllipse along = error_ellipse(horizontal(0.16, 0, 0.01), at(0, 0, 0), 3.0);
  EXPECT_NEAR(along.long_radius, 1.2, 1e-9);
  EXPECT_NEAR(along.short_radius, 0.3, 1e-9);
  EXPECT_NEAR(along.lateral, 0.3, 1e-9);
  EXPECT_NEAR(along.long_axis, 0.0, 1e-9);
  // The same ellipse for a car heading along y: its long axis is across the car.
  const ErrorEllipse across = error_ellipse(horizontal(0.16, 0, 0.01), at(0, 0, M_PI / 2), 3.0);
  EXPECT_NEAR(across.lateral, 1.2, 1e-9);
  // A long axis at 45 degrees, told in (-90, 90].
  const ErrorEllipse diagonal = error_ellipse(horizontal(0.5, 0.4, 0.5), at(0, 0, 0), 1.0);
  EXPECT_NEAR(diagonal.long_radius, std::sqrt(0.9), 1e-9);
  EXPECT_NEAR(diagonal.long_axis, M_PI / 4, 1e-9);
  // A covariance that is not one: infinitely uncertain, which the limits call an error.
  const ErrorEllipse broken = error_ellipse(horizontal(NAN, 0, 1), at(0, 0, 0));
  EXPECT_EQ((Limits{1.2, 1.5}.of(broken.long_radius)), DiagnosticLevel::Error);
}

TEST(Limits, WarnAboveTheFirstErrorAboveTheSecondNanIsAnError) {
  const Limits l{1.2, 1.5};
  EXPECT_EQ(l.of(1.2), DiagnosticLevel::Ok);
  EXPECT_EQ(l.of(1.3), DiagnosticLevel::Warn);
  EXPECT_EQ(l.of(1.6), DiagnosticLevel::Error);
  EXPECT_EQ(l.of(NAN), DiagnosticLevel::Error);
  EXPECT_EQ(Limits{}.of(1e300), DiagnosticLevel::Ok);
}

// A car at 10 m/s on a straight road, 10 Hz, its matches off by N(0, 1 cm) and reported with that
// covariance, its wheels measuring the motion with the noise MotionNoise allows.
struct Drive {
  MotionNoise noise;
  PoseInstabilityMonitor monitor{InstabilityOptions{1.0}, noise};
  std::mt19937 random{7};
  std::normal_distribution<double> match{0.0, 0.01};
  double t = 0, x = 0, heading = 0;
  // The estimate `offset` across the road and `turned` off in heading from the truth.
  std::optional<InstabilityCheck> step(double offset = 0, double turned = 0, double speed = 10) {
    t += 0.1, x += speed * 0.1;
    Twist wheels;
    wheels.linear.x() = speed * (1 + 0.005 * match(random) / 0.01);
    const Eigen::Isometry3d estimate = at(x + match(random), offset + match(random), heading + turned);
    return monitor.add(t, estimate, horizontal(1e-4, 0, 1e-4, 1e-6), true, wheels);
  }
};

TEST(PoseInstability, AConsistentDriveStaysWithinItsChiSquare) {
  Drive d;
  EXPECT_FALSE(d.step());  // no dead reckoning yet
  double worst = 0;
  int checked = 0;
  for (int i = 0; i < 2000; ++i)
    if (const auto c = d.step()) worst = std::max(worst, c->chi_square), ++checked;
  EXPECT_EQ(checked, 2000 - 10);  // once a pose a second old is held
  EXPECT_LT(worst, 16.3);        // chi-square, 3 DoF, 99.9 %
}

TEST(PoseInstability, AJumpTheWheelsDidNotMakeStandsOut) {
  Drive d;
  for (int i = 0; i < 30; ++i) d.step();
  const auto c = d.step(0.5);  // the estimate half a metre across, the wheels going straight
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->across, 0.5, 0.05);
  // Across the track the wheels' dead reckoning over 10 m is good to ~8 cm (half their 0.01 rad/s
  // heading drift over the metres, and 2.5 cm they miss besides): a 6-sigma jump.
  EXPECT_GT(c->chi_square, 31.8);  // chi-square, 3 DoF, as unlikely as 5 sigmas
}

TEST(PoseInstability, AnEstimateTurnedAgainstItsTrackDriftsAcrossTheWheels) {
  // The sensor turned 2 degrees in its mount: the estimate's heading is 2 degrees off the direction
  // it moves in, so the wheels, going straight along that heading, leave its track.
  Drive d;
  for (int i = 0; i < 30; ++i) d.step();
  const double turned = 2 * M_PI / 180;
  const auto c = d.step(0, turned);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->heading, turned, 1e-3);
  // The heading's jump against the dead reckoning's 0.01 rad over the second: (0.035 / 0.01)^2.
  EXPECT_NEAR(c->chi_square, std::pow(turned / 0.01, 2), 2.0);
  // Turned from the start, it stands out by the track alone after a window.
  Drive from_start;
  std::optional<InstabilityCheck> late;
  for (int i = 0; i < 30; ++i) late = from_start.step(0, turned);
  ASSERT_TRUE(late);
  EXPECT_NEAR(late->across, -10 * std::sin(turned), 0.05);  // the track is 2 degrees right of the heading
  EXPECT_GT(late->chi_square, 14.2);  // as unlikely as 3 sigmas
}

TEST(PoseInstability, NoWheelsNoCheckAndTheRingStaysBounded) {
  PoseInstabilityMonitor m;
  for (int i = 0; i < 100; ++i) EXPECT_FALSE(m.add(0.1 * i, at(i, 0, 0), horizontal(1e-4, 0, 1e-4), true, std::nullopt));
  // At 1 kHz, more poses than the ring holds in a window: the oldest go, the check goes on.
  Twist v;
  v.linear.x() = 1;
  int checked = 0;
  for (int i = 0; i < 5000; ++i) checked += m.add(20 + 0.001 * i, at(0.001 * i, 0, 0), horizontal(1e-4, 0, 1e-4), true, v).has_value();
  EXPECT_GT(checked, 4000);
}

}  // namespace
}  // namespace ndtloc
