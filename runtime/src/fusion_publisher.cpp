#include "ndtloc/runtime/fusion_publisher.hpp"

#include <cstdio>
#include <utility>

#include "ndtloc/core/stamp.hpp"
#include "ndtloc/runtime/fusion_messages.hpp"
#include "ndtloc/transport/geometry.hpp"

namespace ndtloc::runtime {
namespace {

// An input's counts, named as /diagnostics and counts_text() give them.
struct InputCounts {
  std::pair<const char*, std::uint64_t> values[7];
  std::uint64_t refused;
};
InputCounts counts_of(const FusionSession& session, std::size_t i) {
  const fusion::InputCounters& c = session.estimator().counters()[i];
  const InputRefusals& r = session.refusals()[i];
  return {{{"used", c.used},
           {"rejected", c.rejected},
           {"late", c.late},
           {"too_old", c.too_old},
           {"bad_stamp", c.bad_stamp},
           {"invalid", invalid_count(c, r)},
           {"no_transform", r.no_transform}},
          c.not_fused() + r.total()};
}

}  // namespace

FusionPublisher::FusionPublisher(transport::Participant& p, const FusionConfig& config, const FusionTopics& topics,
                                 std::string name)
    : config_(config), name_(std::move(name)) {
  odometry_writer_ = p.writer<nav_msgs::msg::Odometry>(topics.odometry, transport::Qos::system_default());
  if (config_.publish_acceleration)
    acceleration_writer_ =
        p.writer<geometry_msgs::msg::AccelWithCovarianceStamped>(topics.acceleration, transport::Qos::system_default());
  if (config_.publish_tf) tf_writer_ = p.writer<tf2_msgs::msg::TFMessage>("/tf", transport::Qos::tf());
  diagnostics_writer_ = p.writer<diagnostic_msgs::msg::DiagnosticArray>(topics.diagnostics, transport::Qos::system_default());
  tf_.transforms().resize(1);
}

void FusionPublisher::publish(const FusionOutput& out) {
  detail::to_odometry(out, config_, odometry_);
  odometry_writer_.write(odometry_);
  if (config_.publish_acceleration) {
    detail::to_acceleration(out, config_, acceleration_);
    acceleration_writer_.write(acceleration_);
  }
  if (!config_.publish_tf) return;
  const std::int64_t ns = to_ns(out.state.stamp);
  if (!config_.is_map_instance()) {
    tf_.transforms()[0] = transport::to_transform_stamped(out.world_from_base(), ns, config_.world_frame, config_.base_link_frame);
    tf_writer_.write(tf_);
  } else if (out.map_from_odom) {
    tf_.transforms()[0] = transport::to_transform_stamped(*out.map_from_odom, ns, config_.map_frame, config_.odom_frame);
    tf_writer_.write(tf_);
  }
}

void FusionPublisher::publish_diagnostics(double stamp, const FusionSession& session) {
  diagnostic_msgs::msg::DiagnosticArray a;
  a.header().stamp(transport::to_time(to_ns(stamp)));
  diagnostic_msgs::msg::DiagnosticStatus& s = a.status().emplace_back();
  s.name(name_ + ": filter");
  s.hardware_id("none");
  std::uint64_t refused = 0;
  const auto& inputs = session.config().inputs;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const InputCounts counts = counts_of(session, i);
    for (const auto& [key, value] : counts.values) {
      diagnostic_msgs::msg::KeyValue& kv = s.values().emplace_back();
      kv.key(inputs[i].name + " " + key);
      kv.value(std::to_string(value));
    }
    refused += counts.refused;
  }
  diagnostic_msgs::msg::KeyValue& kv = s.values().emplace_back();
  kv.key("time_jumps");
  kv.value(std::to_string(session.estimator().time_jumps()));
  const bool initialized = session.estimator().initialized();
  s.level(initialized && !refused ? 0 : 1);
  s.message(!initialized ? "waiting for a measurement"
            : refused    ? "some measurements were not fused (see the counts)"
                         : "ok");
  diagnostics_writer_.write(a);
}

std::string counts_text(const FusionSession& session) {
  std::string text;
  const auto& inputs = session.config().inputs;
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    text += (text.empty() ? "" : "; ") + inputs[i].name + ":";
    const InputCounts counts = counts_of(session, i);
    bool first = true;
    for (const auto& [key, value] : counts.values) {
      std::string k = key;
      for (char& ch : k)
        if (ch == '_') ch = ' ';
      text += (first ? " " : ", ") + k + " " + std::to_string(value);
      first = false;
    }
  }
  return text;
}

}  // namespace ndtloc::runtime
