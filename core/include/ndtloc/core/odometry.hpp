// Measured body rates kept for the motion between scans - wheel odometry (forward speed, yaw rate),
// a gyro's angular velocity: the prediction and deskew a constant-velocity model cannot give at a
// turn's onset or end.
#pragma once

#include <cstddef>
#include <deque>
#include <limits>
#include <optional>

#include "ndtloc/core/deskew.hpp"

namespace ndtloc {

struct OdometrySample {
  double t = 0;         // seconds
  double speed = 0;     // m/s along base_link x
  double yaw_rate = 0;  // rad/s about base_link z
};

// The sample as a body twist: speed along x, yaw rate about z.
Twist twist_of(const OdometrySample& s);

// The body's motion from sample a to sample b (b later): their mean twist over the interval
// (the trapezoid rule, as mean_twist integrates), for dead reckoning odom -> base_link.
Eigen::Isometry3d motion_between(const OdometrySample& a, const OdometrySample& b);

// Body twists over time (a wheel-odometry or a gyro stream), averaged over the interval between scans.
class TwistBuffer {
 public:
  explicit TwistBuffer(double keep_seconds = 5.0) : keep_(keep_seconds) {}

  // Samples in time order; an older one than the newest is ignored, unless it is older than all
  // that is kept (the clock went back): then the buffer starts again from it. Keeps the last keep_seconds.
  void add(double t, const Twist& twist);
  void add(const OdometrySample& s) { add(s.t, twist_of(s)); }
  // The mean body twist over [t0, t1] (trapezoids between samples), when samples cover it to within
  // max_gap seconds at both ends; nullopt otherwise.
  std::optional<Twist> mean_twist(double t0, double t1, double max_gap = 0.1) const;
  // The body's motion over [t0, t1], each interval's mean twist integrated in turn (dead reckoning:
  // what the mean twist loses over a long span through curves); nullopt as mean_twist.
  std::optional<Eigen::Isometry3d> motion(double t0, double t1, double max_gap = 0.1) const;
  std::size_t size() const { return samples_.size(); }
  // The newest sample's time (-infinity when empty).
  double latest() const { return samples_.empty() ? -std::numeric_limits<double>::infinity() : samples_.back().t; }

 private:
  // segment(mean twist, dt) for each interval between samples over [t0, t1]; false when the
  // samples do not cover it.
  template <class Segment> bool for_each_segment(double t0, double t1, double max_gap, Segment&& segment) const;
  double keep_;
  struct Sample {
    double t;
    Twist twist;
  };
  std::deque<Sample> samples_;
};

}  // namespace ndtloc
