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

Growth position_growth(const MotionNoise& n, MotionSource source, double span) {
  switch (source) {
    case MotionSource::Odometry: return {n.match_sigma, 0.0, n.odometry_accel};
    case MotionSource::ConstantVelocity:
      if (span > 0) return {n.match_sigma, velocity_sigma(n.match_sigma, n.accel, span), n.accel};
      break;
    case MotionSource::None: break;
  }
  return {n.match_sigma, 0.5 * n.max_speed, n.accel};
}

Growth yaw_growth(const MotionNoise& n, MotionSource source, double span) {
  switch (source) {
    case MotionSource::Odometry: return {n.match_sigma_yaw, 0.0, n.odometry_yaw_accel};
    case MotionSource::ConstantVelocity:
      if (span > 0) return {n.match_sigma_yaw, velocity_sigma(n.match_sigma_yaw, n.yaw_accel, span), n.yaw_accel};
      break;
    case MotionSource::None: break;
  }
  return {n.match_sigma_yaw, 0.5 * n.max_yaw_rate, n.yaw_accel};
}

}  // namespace

PredictionSigma prediction_sigma(const MotionNoise& noise, MotionSource source, double elapsed, double velocity_span) {
  const double t = std::max(0.0, elapsed);
  return {position_growth(noise, source, velocity_span).at(t), yaw_growth(noise, source, velocity_span).at(t)};
}

double extrapolation_limit(const MotionNoise& noise, MotionSource source, double velocity_span, double limit) {
  const Growth g = position_growth(noise, source, velocity_span);
  const double room = limit - g.sigma0;
  if (!(room > 0)) return 0;
  if (!(g.accel > 0)) return g.rate > 0 ? room / g.rate : INFINITY;
  // 0.5 a t^2 + rate t - room = 0
  return (-g.rate + std::sqrt(g.rate * g.rate + 2 * g.accel * room)) / g.accel;
}

}  // namespace ndtloc
