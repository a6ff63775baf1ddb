#include "ndtloc/pipeline/odometry_subscription.hpp"

#include <condition_variable>
#include <mutex>

#include "ndtloc/pipeline/sensor_scan.hpp"
#include "ndtloc/transport/geometry.hpp"

namespace ndtloc::pipeline {

struct OdometrySubscription::State {
  explicit State(double keep) : buffer(keep) {}
  mutable std::mutex mutex;
  mutable std::condition_variable arrived;
  OdometryBuffer buffer;
};

OdometrySubscription::OdometrySubscription(transport::Participant& participant, const std::string& topic,
                                           double keep_seconds)
    : state_(std::make_shared<State>(keep_seconds)) {
  reader_ = participant.reader<nav_msgs::msg::Odometry>(
      topic, transport::Qos::odometry(), [state = state_](const nav_msgs::msg::Odometry& m, const transport::ReceiveInfo&) {
        std::lock_guard lock(state->mutex);
        state->buffer.add({from_ns(transport::to_nanoseconds(m.header().stamp())), m.twist().twist().linear().x(),
                           m.twist().twist().angular().z()});
        state->arrived.notify_all();
      });
}

bool OdometrySubscription::wait_past(double t, std::chrono::duration<double, std::milli> timeout) const {
  std::unique_lock lock(state_->mutex);
  return state_->arrived.wait_for(lock, timeout, [&] { return state_->buffer.latest() > t; });
}

std::optional<Twist> OdometrySubscription::mean_twist(double t0, double t1) const {
  std::lock_guard lock(state_->mutex);
  return state_->buffer.mean_twist(t0, t1);
}

}  // namespace ndtloc::pipeline
