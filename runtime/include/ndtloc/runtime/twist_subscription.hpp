// Measured body rates from a topic, kept for the motion between scans: wheel odometry
// (nav_msgs/Odometry, its twist in base_link) or a gyro (sensor_msgs/Imu, its angular velocity in
// the message's frame). The middleware's thread only stores samples; the matcher may wait a little
// for the samples that cover a scan.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "ndtloc/core/odometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::runtime {

enum class TwistSource : std::uint8_t { Odometry, Imu };

class TwistSubscription {
 public:
  TwistSubscription(transport::Participant& participant, const std::string& topic,
                    TwistSource source = TwistSource::Odometry, double keep_seconds = 10.0);

  // Waits up to `timeout` for a sample later than t; false if none came.
  bool wait_past(double t, std::chrono::duration<double, std::milli> timeout) const;
  std::optional<Twist> mean_twist(double t0, double t1) const;
  std::optional<Eigen::Isometry3d> motion(double t0, double t1) const;

 private:
  struct State;
  std::shared_ptr<State> state_;
  transport::Reader<nav_msgs::msg::Odometry> odometry_reader_;
  transport::Reader<sensor_msgs::msg::Imu> imu_reader_;
};

}  // namespace ndtloc::runtime
