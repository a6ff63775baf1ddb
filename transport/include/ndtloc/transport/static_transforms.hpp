// /tf_static as tf2_ros' static broadcaster does it: one latched TFMessage holding every static frame,
// published again whole whenever a frame is added or changed.
#pragma once

#include <vector>

#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::transport {

class StaticTransformBroadcaster {
 public:
  explicit StaticTransformBroadcaster(Participant& participant);
  // Adds the frame (or replaces the one with the same child frame) and republishes them all.
  bool send(const geometry_msgs::msg::TransformStamped& transform);
  const std::vector<geometry_msgs::msg::TransformStamped>& frames() const { return message_.transforms(); }

 private:
  Writer<tf2_msgs::msg::TFMessage> writer_;
  tf2_msgs::msg::TFMessage message_;
};

}  // namespace ndtloc::transport
