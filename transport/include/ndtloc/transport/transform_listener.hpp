// tf2_ros' TransformListener: /tf and /tf_static into a TransformBuffer, so frames published by the
// ROS graph (robot_state_publisher's static joints, a wheel-odometry node's odom -> base_link) can be
// looked up at a time. The middleware's threads only insert; lookups take the same lock.
#pragma once

#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include <Eigen/Geometry>

#include "ndtloc/core/transform_buffer.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::transport {

class TransformListener {
 public:
  explicit TransformListener(Participant& participant, TransformBufferOptions options = {});

  // target <- source at `stamp` seconds (0: the newest common time); see TransformBuffer::lookup.
  std::optional<Eigen::Isometry3d> lookup(std::string_view target, std::string_view source, double stamp,
                                          std::string* error = nullptr) const;
  // The same, waiting up to `timeout` for the transforms to arrive.
  std::optional<Eigen::Isometry3d> wait_for(std::string_view target, std::string_view source, double stamp,
                                            std::chrono::duration<double, std::milli> timeout,
                                            std::string* error = nullptr) const;
  // Transforms received and refused (a loop, a non-finite value, an empty frame name); the last reason.
  std::uint64_t rejected() const;
  std::string last_rejection() const;

 private:
  struct State;
  std::shared_ptr<State> state_;
  Reader<tf2_msgs::msg::TFMessage> dynamic_reader_, static_reader_;
};

}  // namespace ndtloc::transport
