// Wheel odometry from a nav_msgs/Odometry topic (twist in base_link), kept for the motion between
// scans. The middleware's thread only stores samples; the matcher may wait a little for the samples
// that cover a scan.
#pragma once

#include <chrono>
#include <memory>
#include <optional>
#include <string>

#include "ndtloc/core/odometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::pipeline {

class OdometrySubscription {
 public:
  OdometrySubscription(transport::Participant& participant, const std::string& topic, double keep_seconds = 10.0);

  // Waits up to `timeout` for a sample later than t; false if none came.
  bool wait_past(double t, std::chrono::duration<double, std::milli> timeout) const;
  std::optional<Twist> mean_twist(double t0, double t1) const;

 private:
  struct State;
  std::shared_ptr<State> state_;
  transport::Reader<nav_msgs::msg::Odometry> reader_;
};

}  // namespace ndtloc::pipeline
