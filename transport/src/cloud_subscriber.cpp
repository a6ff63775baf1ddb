#include "ndtloc/transport/cloud_subscriber.hpp"

#include "ndtloc/transport/point_cloud2.hpp"

namespace ndtloc::transport {

CloudSubscriber::CloudSubscriber(Participant& participant, std::string_view topic, const Qos& qos, Callback on_cloud)
    : state_(std::make_shared<State>()) {
  state_->callback = std::move(on_cloud);
  reader_ = participant.reader<sensor_msgs::msg::PointCloud2>(
      topic, qos, [state = state_](const sensor_msgs::msg::PointCloud2& m, const ReceiveInfo&) {
        ++state->received;
        std::string error;
        auto cloud = to_point_cloud(m, error);
        if (!cloud) {
          ++state->rejected;
          std::lock_guard lock(state->mutex);
          state->last_error = std::move(error);
          return;
        }
        state->callback(std::move(*cloud), m.header());
      });
}

std::string CloudSubscriber::last_error() const {
  std::lock_guard lock(state_->mutex);
  return state_->last_error;
}

}  // namespace ndtloc::transport
