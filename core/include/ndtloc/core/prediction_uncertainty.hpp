// How far off a prediction may be: the standard deviation of its position and heading, grown from a
// good match's own by what the motion model does not know, over the time since that match. Constant
// velocity knows the velocity only as well as two matches and the time between them tell it, and not
// the acceleration since; odometry measures the motion and misses little; with no velocity at all
// (the first match, or a velocity not believed) anything up to the fastest plausible motion may have
// happened. The localizer's jump gate and the level its coarse-to-fine match starts from follow from it.
#pragma once

#include <cstdint>

namespace ndtloc {

enum class MotionSource : std::uint8_t { None, ConstantVelocity, Odometry };

struct MotionNoise {
  double match_sigma = 0.02;        // m: a good match's position (NDT's Laplace covariance is over-confident)
  double match_sigma_yaw = 0.005;   // rad
  double accel = 3.0;               // m/s^2: what constant velocity does not know (a car's braking, a turn's onset)
  double yaw_accel = 1.0;           // rad/s^2
  double odometry_drift = 0.02;     // share of the distance travelled odometry mis-measures (scale, slip)
  double odometry_accel = 0.05;     // m/s^2: and what it misses besides
  double odometry_yaw_drift = 0.01; // rad/s: its heading's drift (a gyro's bias, wheel slip)
  double max_speed = 40;            // m/s: with no velocity known, half this is its standard deviation
  double max_yaw_rate = 1.5;        // rad/s: likewise
  double vertical_accel = 1.0;      // m/s^2: up and down, vehicles and people move far less
  double max_vertical_speed = 5;    // m/s
};

struct PredictionSigma {
  double position = 0;  // metres, along any horizontal axis
  double yaw = 0;       // radians
  double vertical = 0;  // metres
};

// After `elapsed` seconds since the last good match; `velocity_span`: the seconds between the two
// matches the constant velocity came from; `speed`: odometry's (m/s).
PredictionSigma prediction_sigma(const MotionNoise& noise, MotionSource source, double elapsed, double velocity_span,
                                 double speed = 0);

// The standard deviation of the velocity itself (m/s, rad/s, m/s) the motion model predicts with:
// what a scan deskewed with it is off by, per second of a point's age.
PredictionSigma motion_rate_sigma(const MotionNoise& noise, MotionSource source, double velocity_span, double speed = 0);

// How long a prediction may extrapolate before its position's standard deviation reaches `limit`
// metres: beyond, it says no more than "somewhere around here".
double extrapolation_limit(const MotionNoise& noise, MotionSource source, double velocity_span, double limit,
                           double speed = 0);

}  // namespace ndtloc
