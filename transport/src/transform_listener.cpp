#include "ndtloc/transport/transform_listener.hpp"

#include <condition_variable>
#include <mutex>

#include "ndtloc/transport/geometry.hpp"

namespace ndtloc::transport {

struct TransformListener::State {
  explicit State(TransformBufferOptions o) : buffer(o) {}
  mutable std::mutex mutex;
  mutable std::condition_variable arrived;
  TransformBuffer buffer;
  std::uint64_t rejected = 0;
  std::string last_rejection;

  void add(const tf2_msgs::msg::TFMessage& m, bool is_static) {
    std::lock_guard lock(mutex);
    for (const auto& t : m.transforms()) {
      std::string error;
      const double stamp = static_cast<double>(to_nanoseconds(t.header().stamp())) * 1e-9;
      if (!buffer.set(t.header().frame_id(), t.child_frame_id(), stamp, to_isometry(t.transform()), is_static, &error)) {
        ++rejected;
        last_rejection = std::move(error);
      }
    }
    arrived.notify_all();
  }
};

TransformListener::TransformListener(Participant& participant, TransformBufferOptions options)
    : state_(std::make_shared<State>(options)) {
  dynamic_reader_ = participant.reader<tf2_msgs::msg::TFMessage>(
      "/tf", Qos::tf(), [s = state_](const tf2_msgs::msg::TFMessage& m, const ReceiveInfo&) { s->add(m, false); });
  // Every static broadcaster's last message, however late we join (tf2_ros' StaticListenerQoS).
  Qos static_qos = Qos::tf_static();
  static_qos.depth = 100;
  static_reader_ = participant.reader<tf2_msgs::msg::TFMessage>(
      "/tf_static", static_qos, [s = state_](const tf2_msgs::msg::TFMessage& m, const ReceiveInfo&) { s->add(m, true); });
}

std::optional<Eigen::Isometry3d> TransformListener::lookup(std::string_view target, std::string_view source,
                                                           double stamp, std::string* error) const {
  std::lock_guard lock(state_->mutex);
  return state_->buffer.lookup(target, source, stamp, error);
}

std::optional<Eigen::Isometry3d> TransformListener::wait_for(std::string_view target, std::string_view source,
                                                             double stamp,
                                                             std::chrono::duration<double, std::milli> timeout,
                                                             std::string* error) const {
  std::unique_lock lock(state_->mutex);
  std::optional<Eigen::Isometry3d> out;
  state_->arrived.wait_for(lock, timeout, [&] { return (out = state_->buffer.lookup(target, source, stamp, error)).has_value(); });
  return out;
}

std::uint64_t TransformListener::rejected() const {
  std::lock_guard lock(state_->mutex);
  return state_->rejected;
}

std::string TransformListener::last_rejection() const {
  std::lock_guard lock(state_->mutex);
  return state_->last_rejection;
}

}  // namespace ndtloc::transport
