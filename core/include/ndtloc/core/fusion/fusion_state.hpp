// The state of robot_localization's filters, in its order, so that a `*_config` list of 15 booleans
// and a `process_noise_covariance` of 225 numbers mean here what they mean there: position and
// orientation (roll, pitch, yaw) in the world frame, then linear velocity, angular rate and linear
// acceleration in the body frame.
#pragma once

#include <array>
#include <cmath>
#include <numbers>

#include <Eigen/Core>

namespace ndtloc::fusion {

enum StateIndex : int {
  kX, kY, kZ, kRoll, kPitch, kYaw,
  kVx, kVy, kVz, kVroll, kVpitch, kVyaw,
  kAx, kAy, kAz,
};
inline constexpr int kStateSize = 15;

using StateVector = Eigen::Matrix<double, kStateSize, 1>;
using StateMatrix = Eigen::Matrix<double, kStateSize, kStateSize>;
// Which state variables a measurement carries (robot_localization's `*_config`).
using UpdateMask = std::array<bool, kStateSize>;

inline bool is_angle(int i) { return i == kRoll || i == kPitch || i == kYaw; }

// Into (-pi, pi].
inline double wrap_angle(double a) {
  if (a > -std::numbers::pi && a <= std::numbers::pi) return a;
  a = std::remainder(a, 2 * std::numbers::pi);
  return a <= -std::numbers::pi ? a + 2 * std::numbers::pi : a;
}
inline void wrap_angles(StateVector& x) {
  for (int i : {kRoll, kPitch, kYaw}) x(i) = wrap_angle(x(i));
}

// An estimate: the state at `stamp` (seconds) and its covariance.
struct FilterState {
  StateVector x = StateVector::Zero();
  StateMatrix P = StateMatrix::Identity() * 1e-9;
  double stamp = 0;
};

}  // namespace ndtloc::fusion
