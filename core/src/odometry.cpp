#include "ndtloc/core/odometry.hpp"

#include <algorithm>

namespace ndtloc {

void OdometryBuffer::add(const OdometrySample& s) {
  if (!samples_.empty() && s.t <= samples_.back().t) return;
  samples_.push_back(s);
  while (samples_.size() > 2 && samples_.front().t < s.t - keep_) samples_.pop_front();
}

std::optional<Twist> OdometryBuffer::mean_twist(double t0, double t1, double max_gap) const {
  if (samples_.size() < 2 || !(t1 > t0)) return std::nullopt;
  if (samples_.front().t > t0 + max_gap || samples_.back().t < t1 - max_gap) return std::nullopt;
  // Integrate speed and yaw rate, linear between samples and held beyond the ends.
  auto value_at = [&](double t, double OdometrySample::*field) {
    if (t <= samples_.front().t) return samples_.front().*field;
    if (t >= samples_.back().t) return samples_.back().*field;
    const auto hi = std::lower_bound(samples_.begin(), samples_.end(), t,
                                     [](const OdometrySample& a, double v) { return a.t < v; });
    const auto lo = hi - 1;
    const double f = (t - lo->t) / (hi->t - lo->t);
    return (1 - f) * (*lo).*field + f * (*hi).*field;
  };
  double speed = 0, yaw = 0;
  double a = t0;
  auto step = [&](double b) {
    if (b <= a) return;
    speed += 0.5 * (value_at(a, &OdometrySample::speed) + value_at(b, &OdometrySample::speed)) * (b - a);
    yaw += 0.5 * (value_at(a, &OdometrySample::yaw_rate) + value_at(b, &OdometrySample::yaw_rate)) * (b - a);
    a = b;
  };
  for (const auto& s : samples_)
    if (s.t > t0 && s.t < t1) step(s.t);
  step(t1);
  Twist w;
  w.linear.x() = speed / (t1 - t0);
  w.angular.z() = yaw / (t1 - t0);
  return w;
}

Eigen::Isometry3d motion_between(const OdometrySample& a, const OdometrySample& b) {
  Twist mean;
  mean.linear.x() = 0.5 * (a.speed + b.speed);
  mean.angular.z() = 0.5 * (a.yaw_rate + b.yaw_rate);
  return integrate(mean, b.t - a.t);
}

}  // namespace ndtloc
