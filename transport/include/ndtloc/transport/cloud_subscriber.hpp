// A PointCloud2 subscription that hands over core clouds: messages that do not convert are counted
// with the last reason and skipped, and the subscription keeps going.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"

namespace ndtloc::transport {

class CloudSubscriber {
 public:
  // Called on the middleware's thread with each cloud that converted, and its header.
  using Callback = std::function<void(PointCloud&&, const std_msgs::msg::Header&)>;
  CloudSubscriber(Participant& participant, std::string_view topic, const Qos& qos, Callback on_cloud);

  std::uint64_t received() const { return state_->received; }
  std::uint64_t rejected() const { return state_->rejected; }
  std::string last_error() const;
  std::size_t matched() const { return reader_.matched(); }

 private:
  struct State {
    Callback callback;
    std::atomic<std::uint64_t> received{0}, rejected{0};
    mutable std::mutex mutex;
    std::string last_error;
  };
  std::shared_ptr<State> state_;
  Reader<sensor_msgs::msg::PointCloud2> reader_;
};

}  // namespace ndtloc::transport
