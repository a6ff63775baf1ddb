#include "ndtloc/core/odometry.hpp"

#include <algorithm>

namespace ndtloc {

void TwistBuffer::add(double t, const Twist& twist) {
  // Older than all it keeps: the clock went back (a recording looped, sim time restarted), and
  // the samples after it are of another time - start again from it. Else older than the newest: late.
  if (!samples_.empty() && t < samples_.back().t - keep_) samples_.clear();
  if (!samples_.empty() && t <= samples_.back().t) return;
  samples_.push_back({t, twist});
  while (samples_.size() > 2 && samples_.front().t < t - keep_) samples_.pop_front();
}

Twist twist_of(const OdometrySample& s) {
  Twist w;
  w.linear.x() = s.speed;
  w.angular.z() = s.yaw_rate;
  return w;
}

template <class Segment>
bool TwistBuffer::for_each_segment(double t0, double t1, double max_gap, Segment&& segment) const {
  if (samples_.size() < 2 || !(t1 > t0)) return false;
  if (samples_.front().t > t0 + max_gap || samples_.back().t < t1 - max_gap) return false;
  // Each rate linear between samples and held beyond the ends; a segment's mean by the trapezoid rule.
  using Vector6d = Eigen::Matrix<double, 6, 1>;
  auto rates = [](const Twist& w) { return (Vector6d() << w.linear, w.angular).finished(); };
  auto value_at = [&](double t) -> Vector6d {
    if (t <= samples_.front().t) return rates(samples_.front().twist);
    if (t >= samples_.back().t) return rates(samples_.back().twist);
    const auto hi = std::lower_bound(samples_.begin(), samples_.end(), t, [](const Sample& a, double v) { return a.t < v; });
    const auto lo = hi - 1;
    const double f = (t - lo->t) / (hi->t - lo->t);
    return (1 - f) * rates(lo->twist) + f * rates(hi->twist);
  };
  double a = t0;
  auto step = [&](double b) {
    if (b <= a) return;
    const Vector6d mean = 0.5 * (value_at(a) + value_at(b));
    Twist w;
    w.linear = mean.head<3>();
    w.angular = mean.tail<3>();
    segment(w, b - a);
    a = b;
  };
  for (const auto& s : samples_)
    if (s.t > t0 && s.t < t1) step(s.t);
  step(t1);
  return true;
}

std::optional<Twist> TwistBuffer::mean_twist(double t0, double t1, double max_gap) const {
  Twist sum;
  sum.linear.setZero(), sum.angular.setZero();
  const bool covered = for_each_segment(t0, t1, max_gap, [&](const Twist& w, double dt) {
    sum.linear += w.linear * dt;
    sum.angular += w.angular * dt;
  });
  if (!covered) return std::nullopt;
  sum.linear /= t1 - t0;
  sum.angular /= t1 - t0;
  return sum;
}

std::optional<Eigen::Isometry3d> TwistBuffer::motion(double t0, double t1, double max_gap) const {
  Eigen::Isometry3d m = Eigen::Isometry3d::Identity();
  const bool covered = for_each_segment(t0, t1, max_gap, [&](const Twist& w, double dt) { m = m * integrate(w, dt); });
  if (!covered) return std::nullopt;
  return m;
}

Eigen::Isometry3d motion_between(const OdometrySample& a, const OdometrySample& b) {
  OdometrySample mean = a;
  mean.speed = 0.5 * (a.speed + b.speed);
  mean.yaw_rate = 0.5 * (a.yaw_rate + b.yaw_rate);
  return integrate(twist_of(mean), b.t - a.t);
}

}  // namespace ndtloc
