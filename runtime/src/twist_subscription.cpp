#include "ndtloc/runtime/twist_subscription.hpp"

#include <condition_variable>
#include <mutex>

#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/transport/geometry.hpp"

namespace ndtloc::runtime {

struct TwistSubscription::State {
  explicit State(double keep) : buffer(keep) {}
  mutable std::mutex mutex;
  mutable std::condition_variable arrived;
  TwistBuffer buffer;

  void add(const builtin_interfaces::msg::Time& stamp, const Twist& twist) {
    std::lock_guard lock(mutex);
    buffer.add(from_ns(transport::to_nanoseconds(stamp)), twist);
    arrived.notify_all();
  }
};

TwistSubscription::TwistSubscription(transport::Participant& participant, const std::string& topic, TwistSource source,
                                     double keep_seconds)
    : state_(std::make_shared<State>(keep_seconds)) {
  auto vector = [](const geometry_msgs::msg::Vector3& v) { return Eigen::Vector3d(v.x(), v.y(), v.z()); };
  if (source == TwistSource::Odometry) {
    odometry_reader_ = participant.reader<nav_msgs::msg::Odometry>(
        topic, transport::Qos::odometry(), [state = state_, vector](const nav_msgs::msg::Odometry& m, const transport::ReceiveInfo&) {
          Twist w;
          w.linear = vector(m.twist().twist().linear());
          w.angular = vector(m.twist().twist().angular());
          state->add(m.header().stamp(), w);
        });
  } else {
    imu_reader_ = participant.reader<sensor_msgs::msg::Imu>(
        topic, transport::Qos::odometry(), [state = state_, vector](const sensor_msgs::msg::Imu& m, const transport::ReceiveInfo&) {
          Twist w;
          w.angular = vector(m.angular_velocity());
          state->add(m.header().stamp(), w);
        });
  }
}

bool TwistSubscription::wait_past(double t, std::chrono::duration<double, std::milli> timeout) const {
  std::unique_lock lock(state_->mutex);
  return state_->arrived.wait_for(lock, timeout, [&] { return state_->buffer.latest() > t; });
}

std::optional<Twist> TwistSubscription::mean_twist(double t0, double t1) const {
  std::lock_guard lock(state_->mutex);
  return state_->buffer.mean_twist(t0, t1);
}

std::optional<Eigen::Isometry3d> TwistSubscription::motion(double t0, double t1) const {
  std::lock_guard lock(state_->mutex);
  return state_->buffer.motion(t0, t1);
}

}  // namespace ndtloc::runtime
