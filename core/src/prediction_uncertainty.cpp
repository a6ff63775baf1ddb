#include "ndtloc/core/prediction_uncertainty.hpp"

#include <algorithm>
#include <cmath>

namespace ndtloc {
namespace {

// sigma(t) = sigma0 + sigma_rate t + a t^2 / 2: the match's own error, the velocity's error carried
// over t, and an unknown acceleration's integral (a random-acceleration model, bounded from above).
struct Growth {
  double sigma0, rate, accel;
  double at(double t) const { return sigma0 + rate * t + 0.5 * accel * t * t; }
};

// The velocity of two matches `span` apart is off by their errors over span, and - an average over
// span - by the acceleration within it.
double velocity_sigma(double match_sigma, double accel, double span) {
  return std::sqrt(2.0) * match_sigma / span + 0.5 * accel * span;
}

// One axis of the motion: a good match's error on it, the acceleration constant velocity does not
// know, odometry's drift (a rate) and what else it misses, and the rate with no velocity known.
struct Axis {
  double sigma0, accel, odometry_rate, odometry_accel, unknown_rate;
};

Axis horizontal(const MotionNoise& n, double speed) {
  return {n.match_sigma, n.accel, n.odometry_drift * speed, n.odometry_accel, 0.5 * n.max_speed};
}
Axis vertical(const MotionNoise& n, double speed) {
  return {n.match_sigma, n.vertical_accel, n.odometry_drift * speed, n.odometry_accel, 0.5 * n.max_vertical_speed};
}
Axis heading(const MotionNoise& n) {
  return {n.match_sigma_yaw, n.yaw_accel, n.odometry_yaw_drift, 0.0, 0.5 * n.max_yaw_rate};
}

Growth growth(const Axis& a, MotionSource source, double span) {
  if (source == MotionSource::Odometry) return {a.sigma0, a.odometry_rate, a.odometry_accel};
  if (source == MotionSource::ConstantVelocity && span > 0) return {a.sigma0, velocity_sigma(a.sigma0, a.accel, span), a.accel};
  return {a.sigma0, a.unknown_rate, a.accel};
}

}  // namespace

PredictionSigma prediction_sigma(const MotionNoise& noise, MotionSource source, double elapsed, double velocity_span,
                                 double speed) {
  const double t = std::max(0.0, elapsed);
  return {growth(horizontal(noise, speed), source, velocity_span).at(t), growth(heading(noise), source, velocity_span).at(t),
          growth(vertical(noise, speed), source, velocity_span).at(t)};
}

PredictionSigma motion_rate_sigma(const MotionNoise& noise, MotionSource source, double velocity_span, double speed) {
  return {growth(horizontal(noise, speed), source, velocity_span).rate, growth(heading(noise), source, velocity_span).rate,
          growth(vertical(noise, speed), source, velocity_span).rate};
}

double extrapolation_limit(const MotionNoise& noise, MotionSource source, double velocity_span, double limit,
                           double speed) {
  const Growth g = growth(horizontal(noise, speed), source, velocity_span);
  const double room = limit - g.sigma0;
  if (!(room > 0)) return 0;
  if (!(g.accel > 0)) return g.rate > 0 ? room / g.rate : INFINITY;
  // 0.5 a t^2 + rate t - room = 0
  return (-g.rate + std::sqrt(g.rate * g.rate + 2 * g.accel * room)) / g.accel;
}

}  // namespace ndtloc
