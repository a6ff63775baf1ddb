#include "ndtloc/transport/static_transforms.hpp"

#include <algorithm>

namespace ndtloc::transport {

StaticTransformBroadcaster::StaticTransformBroadcaster(Participant& participant)
    : writer_(participant.writer<tf2_msgs::msg::TFMessage>("/tf_static", Qos::tf_static())) {}

bool StaticTransformBroadcaster::send(const geometry_msgs::msg::TransformStamped& transform) {
  auto& frames = message_.transforms();
  auto same_child = [&](const geometry_msgs::msg::TransformStamped& t) {
    return t.child_frame_id() == transform.child_frame_id();
  };
  if (auto it = std::find_if(frames.begin(), frames.end(), same_child); it != frames.end())
    *it = transform;
  else
    frames.push_back(transform);
  return writer_.write(message_);
}

}  // namespace ndtloc::transport
