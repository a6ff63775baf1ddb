// The fusion filter's parts on generated data: the process model and its Jacobian, the gate's
// quantiles, EKF and UKF on the same problem, the rewind of late measurements, refused input.
#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "ndtloc/core/fusion/chi_square.hpp"
#include "ndtloc/core/fusion/inputs.hpp"
#include "ndtloc/core/fusion/motion_model.hpp"
#include "ndtloc/core/fusion/state_estimator.hpp"
#include "ndtloc/core/fusion/track_alignment.hpp"

namespace ndtloc::fusion {
namespace {

StateVector moving_state() {
  StateVector x;
  x << 1.0, -2.0, 0.3, 0.1, -0.2, 2.9, 1.5, 0.2, -0.1, 0.05, -0.04, 0.3, 0.4, -0.1, 0.05;
  return x;
}

TEST(MotionModel, JacobianMatchesCentralDifferences) {
  const StateVector x = moving_state();
  const double dt = 0.05, h = 1e-6;
  const StateMatrix analytic = motion_jacobian(x, dt);
  StateMatrix numeric;
  for (int j = 0; j < kStateSize; ++j) {
    StateVector a = x, b = x;
    a(j) += h, b(j) -= h;
    StateVector d = predict_state(a, dt) - predict_state(b, dt);
    for (int i : {kRoll, kPitch, kYaw}) d(i) = wrap_angle(d(i));
    numeric.col(j) = d / (2 * h);
  }
  EXPECT_LT((analytic - numeric).cwiseAbs().maxCoeff(), 1e-7);
}

TEST(MotionModel, StraightDriveAndTurnInPlace) {
  StateVector x = StateVector::Zero();
  x(kYaw) = std::numbers::pi / 2;
  x(kVx) = 2.0;
  const StateVector y = predict_state(x, 0.5);
  EXPECT_NEAR(y(kX), 0.0, 1e-12);
  EXPECT_NEAR(y(kY), 1.0, 1e-12);
  StateVector turn = StateVector::Zero();
  turn(kYaw) = 3.0;
  turn(kVyaw) = 1.0;
  EXPECT_NEAR(predict_state(turn, 0.5)(kYaw), wrap_angle(3.5), 1e-12);  // wrapped past pi
}

TEST(ChiSquare, QuantilesAreTheTablesValues) {
  EXPECT_NEAR(chi_square_quantile(0.95, 1), 3.841459, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.95, 3), 7.814728, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.99, 6), 16.811894, 1e-5);
  EXPECT_NEAR(chi_square_quantile(0.5, 15), 14.338860, 1e-5);
  EXPECT_NEAR(sigma_probability(3.0), 0.9973002, 1e-6);
  // n sigmas in 1-D is n^2, as robot_localization compares; in 6-D the same probability is wider.
  const MahalanobisGate g = MahalanobisGate::from_sigmas(3.0);
  EXPECT_NEAR(g.squared[1], 9.0, 1e-6);
  EXPECT_NEAR(g.squared[6], 20.062, 1e-3);
  EXPECT_TRUE(std::isinf(MahalanobisGate::from_sigmas(std::numeric_limits<double>::max()).squared[3]));
}

Measurement pose_measurement(double stamp, double x, double y, double yaw, double var) {
  Measurement m;
  m.stamp = stamp;
  m.z(kX) = x, m.z(kY) = y, m.z(kYaw) = yaw;
  for (int i : {kX, kY, kYaw}) m.mask[i] = true, m.R(i, i) = var;
  return m;
}

Measurement velocity_measurement(double stamp, double vx, double vyaw, double var) {
  Measurement m;
  m.stamp = stamp;
  m.z(kVx) = vx, m.z(kVyaw) = vyaw;
  for (int i : {kVx, kVy, kVz, kVyaw}) m.mask[i] = true, m.R(i, i) = var;
  return m;
}

// A circle at 1 m/s and 0.2 rad/s: velocities at 50 Hz, noisy positions at 5 Hz.
std::vector<Measurement> circle_drive(int seconds) {
  std::mt19937 rng(7);
  std::normal_distribution<double> noise(0.0, 0.1);
  std::vector<Measurement> out;
  for (int k = 1; k <= seconds * 50; ++k) {
    const double t = 100.0 + k * 0.02;
    out.push_back(velocity_measurement(t, 1.0, 0.2, 1e-4));
    out.back().source = 0;
    if (k % 10 == 0) {
      const double s = (t - 100.0) * 0.2;
      out.push_back(pose_measurement(t, 5 * std::sin(s) + noise(rng), 5 * (1 - std::cos(s)) + noise(rng), s, 0.01));
      out.back().source = 1;
    }
  }
  return out;
}

FilterState run(const std::vector<Measurement>& ms, EstimatorOptions o) {
  StateEstimator e(o, 2);
  for (const Measurement& m : ms) {
    e.enqueue(m);
    e.integrate(m.stamp);
  }
  return e.state();
}

// Planar (two_d_mode): with roll and pitch unmeasured their variance grows to ~1 rad^2 in 30 s, and
// the UKF then rightly expects a slower yaw (E[cos roll] < 1) where the EKF's linearization does not.
TEST(StateEstimator, EkfAndUkfTrackTheSameCircle) {
  const auto ms = circle_drive(30);
  const double t = ms.back().stamp, s = (t - 100.0) * 0.2;
  for (FilterType type : {FilterType::Ekf, FilterType::Ukf}) {
    EstimatorOptions o;
    o.type = type;
    o.two_d_mode = true;
    const FilterState f = run(ms, o);
    SCOPED_TRACE(type == FilterType::Ekf ? "ekf" : "ukf");
    EXPECT_NEAR(f.x(kX), 5 * std::sin(s), 0.1);
    EXPECT_NEAR(f.x(kY), 5 * (1 - std::cos(s)), 0.1);
    EXPECT_NEAR(f.x(kYaw), wrap_angle(s), 0.02);
    EXPECT_NEAR(f.x(kVx), 1.0, 0.02);
    // The covariance stays a covariance.
    EXPECT_TRUE(f.P.allFinite());
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<StateMatrix>(f.P).eigenvalues().minCoeff(), -1e-9);
  }
  EstimatorOptions ekf, ukf;
  ekf.two_d_mode = ukf.two_d_mode = true;
  ukf.type = FilterType::Ukf;
  const FilterState a = run(ms, ekf), b = run(ms, ukf);
  EXPECT_LT((a.x.head<2>() - b.x.head<2>()).norm(), 0.05);
}

TEST(StateEstimator, LateMeasurementsAreFusedAtTheirStampByRewinding) {
  const auto ms = circle_drive(10);
  EstimatorOptions o;
  o.smooth_lagged_data = true;
  o.history_length_s = 1.0;
  const FilterState in_order = run(ms, o);

  // Every position arrives 0.3 s late, after the velocities that followed it.
  StateEstimator e(o, 2);
  std::vector<Measurement> delayed;
  for (const Measurement& m : ms) {
    if (m.source == 1) {
      delayed.push_back(m);
      continue;
    }
    e.enqueue(m);
    while (!delayed.empty() && delayed.front().stamp <= m.stamp - 0.3) {
      e.enqueue(delayed.front());
      delayed.erase(delayed.begin());
    }
    e.integrate(m.stamp);
  }
  for (const Measurement& m : delayed) e.enqueue(m);
  e.integrate(ms.back().stamp);
  EXPECT_GT(e.counters()[1].late, 40u);
  EXPECT_EQ(e.counters()[1].too_old, 0u);
  EXPECT_LT((e.state().x - in_order.x).cwiseAbs().maxCoeff(), 1e-9);

  // Without smoothing they are counted and dropped, not fused at the wrong time.
  o.smooth_lagged_data = false;
  StateEstimator plain(o, 2);
  plain.enqueue(ms[0]);
  plain.integrate(ms[0].stamp);
  plain.enqueue(ms[2]);
  plain.integrate(ms[2].stamp);
  Measurement old = ms[1];
  plain.enqueue(old);
  plain.integrate(ms[2].stamp);
  EXPECT_EQ(plain.counters()[old.source].too_old, 1u);
}

TEST(StateEstimator, BadStampsAndCovariancesAreCountedNotFused) {
  EstimatorOptions o;
  StateEstimator e(o, 1);
  e.enqueue(pose_measurement(10.0, 1, 2, 0.1, 0.01));
  e.integrate(10.0);
  const FilterState before = e.state();
  e.enqueue(pose_measurement(0.0, 5, 5, 0, 0.01));                               // zero stamp
  e.enqueue(pose_measurement(std::numeric_limits<double>::quiet_NaN(), 5, 5, 0, 0.01));  // NaN stamp
  e.enqueue(pose_measurement(100.0, 5, 5, 0, 0.01));                             // far in the future
  Measurement nan_cov = pose_measurement(10.1, 5, 5, 0, std::numeric_limits<double>::quiet_NaN());
  e.enqueue(nan_cov);
  e.integrate(10.05);
  e.integrate(10.1);
  EXPECT_EQ(e.counters()[0].bad_stamp, 3u);
  EXPECT_EQ(e.counters()[0].invalid, 1u);
  EXPECT_NEAR(e.state().x(kX), before.x(kX), 1e-9);
  EXPECT_TRUE(e.state().x.allFinite());

  // A gated filter refuses a jump of 10 sigmas and takes one of 1.
  Measurement gated = pose_measurement(10.2, 1 + 10 * std::sqrt(e.state().P(kX, kX) + 0.01), 2, 0.1, 0.01);
  gated.gate = MahalanobisGate::from_sigmas(5);
  e.enqueue(gated);
  e.integrate(10.2);
  EXPECT_EQ(e.counters()[0].rejected, 1u);
}

TEST(StateEstimator, ClockGoingBackwardsIsCountedAndResetsWhenAsked) {
  EstimatorOptions o;
  o.reset_on_time_jump = true;
  StateEstimator e(o, 1);
  e.enqueue(pose_measurement(50.0, 1, 2, 0.1, 0.01));
  e.integrate(50.0);
  ASSERT_TRUE(e.initialized());
  e.integrate(10.0);  // a bag looping
  EXPECT_EQ(e.time_jumps(), 1u);
  EXPECT_FALSE(e.initialized());
  e.enqueue(pose_measurement(10.5, 3, 4, 0.2, 0.01));
  e.integrate(10.5);
  EXPECT_NEAR(e.state().x(kX), 3.0, 1e-12);
}

TEST(StateEstimator, TwoDModeKeepsThePlane) {
  EstimatorOptions o;
  o.two_d_mode = true;
  StateEstimator e(o, 1);
  Measurement m = pose_measurement(1.0, 1, 2, 0.3, 0.01);
  m.z(kZ) = 5, m.z(kRoll) = 0.4, m.mask[kZ] = m.mask[kRoll] = true, m.R(kZ, kZ) = m.R(kRoll, kRoll) = 0.01;
  e.enqueue(m);
  e.integrate(1.0);
  EXPECT_EQ(e.state().x(kZ), 0.0);
  EXPECT_EQ(e.state().x(kRoll), 0.0);
  EXPECT_NEAR(e.state().x(kYaw), 0.3, 1e-12);
}

TEST(Inputs, ASidewaysImuMeasuresTheVehiclesAxes) {
  // IMU turned 90 degrees in yaw: its x rate is the vehicle's y rate, its y acceleration the
  // vehicle's -x one; the selection turns with it.
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.linear() = from_rpy(0, 0, std::numbers::pi / 2);
  InputConfig c;
  c.mask[kVroll] = true;
  c.mask[kAy] = true;
  ImuReading r;
  r.stamp = 1;
  r.orientation_covariance(0, 0) = -1;  // no orientation
  r.angular_velocity = {0.5, 0, 0};
  r.linear_acceleration = {0, 2.0, 0};
  r.angular_velocity_covariance = Eigen::Matrix3d::Identity() * 1e-4;
  r.linear_acceleration_covariance = Eigen::Matrix3d::Identity() * 1e-2;
  InputMemory memory;
  const PreparedImu p = prepare_imu(r, mount, c, memory, StateVector::Zero());
  EXPECT_EQ(p.orientation.status, InputStatus::NotSelected);
  ASSERT_EQ(p.rates.status, InputStatus::Ok);
  EXPECT_FALSE(p.rates.measurement.mask[kVroll]);
  EXPECT_TRUE(p.rates.measurement.mask[kVpitch]);
  EXPECT_NEAR(p.rates.measurement.z(kVpitch), 0.5, 1e-12);
  ASSERT_EQ(p.acceleration.status, InputStatus::Ok);
  EXPECT_TRUE(p.acceleration.measurement.mask[kAx]);
  EXPECT_NEAR(p.acceleration.measurement.z(kAx), -2.0, 1e-12);

  // NaN in what is selected, and a covariance that is not PSD, are refused with the reason.
  r.angular_velocity.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(prepare_imu(r, mount, c, memory, StateVector::Zero()).rates.status, InputStatus::NotFinite);
  TwistReading t;
  t.stamp = 1;
  t.linear = {1, 0, 0};
  t.covariance.setIdentity();
  t.covariance(0, 1) = t.covariance(1, 0) = 3;  // |corr| > 1
  InputConfig tc;
  tc.mask[kVx] = tc.mask[kVy] = true;
  EXPECT_EQ(prepare_twist(t, Eigen::Isometry3d::Identity(), tc, StateVector::Zero()).status, InputStatus::BadCovariance);
}

TEST(Inputs, DifferentialPosesBecomeBodyVelocities) {
  InputConfig c;
  c.differential = true;
  for (int i : {kX, kY, kYaw}) c.mask[i] = true;
  InputMemory memory;
  PoseReading r;
  r.covariance = Matrix6d::Identity() * 0.01;
  r.stamp = 1.0;
  r.orientation = Eigen::AngleAxisd(std::numbers::pi / 2, Eigen::Vector3d::UnitZ());
  EXPECT_EQ(prepare_pose(r, Eigen::Isometry3d::Identity(), c, memory, StateVector::Zero()).status,
            InputStatus::FirstDifferential);
  // 0.5 s later, 1 m further along the heading (world +y) and turned 0.1 rad.
  r.stamp = 1.5;
  r.position = {0, 1, 0};
  r.orientation = Eigen::AngleAxisd(std::numbers::pi / 2 + 0.1, Eigen::Vector3d::UnitZ());
  const PreparedInput p = prepare_pose(r, Eigen::Isometry3d::Identity(), c, memory, StateVector::Zero());
  ASSERT_EQ(p.status, InputStatus::Ok);
  EXPECT_NEAR(p.measurement.z(kVx), 2.0, 1e-9);
  EXPECT_NEAR(p.measurement.z(kVy), 0.0, 1e-9);
  EXPECT_NEAR(p.measurement.z(kVyaw), 0.2, 1e-9);
  EXPECT_TRUE(p.measurement.mask[kVx] && p.measurement.mask[kVyaw] && !p.measurement.mask[kX]);
}

}  // namespace
}  // namespace ndtloc::fusion

namespace ndtloc::fusion {
namespace {

TEST(TrackAlignment, RecoversTheYawAndOffsetOfANoisyTrack) {
  std::mt19937 rng(3);
  std::normal_distribution<double> noise(0.0, 0.5);
  std::vector<Eigen::Vector2d> from, to;
  const Eigen::Rotation2Dd r(2.1);  // 120 degrees: a north-referenced, magnetic compass
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector2d p(0.5 * i, 10 * std::sin(0.03 * i));
    from.push_back(p);
    to.push_back(r * p + Eigen::Vector2d(300, -40) + Eigen::Vector2d(noise(rng), noise(rng)));
  }
  const PlanarAlignment a = align_tracks(from, to);
  EXPECT_NEAR(a.yaw, 2.1, 0.01);
  EXPECT_NEAR(a.translation.x(), 300, 0.5);
  EXPECT_NEAR(a.translation.y(), -40, 0.5);
  EXPECT_NEAR(a.rms, 0.5 * std::sqrt(2.0), 0.1);
  EXPECT_EQ(a.pairs, 200);
  EXPECT_EQ(align_tracks({}, {}).pairs, 0);
}

}  // namespace
}  // namespace ndtloc::fusion
