#include "ndtloc/runtime/recorded_fusion.hpp"

#include <cmath>

#include "ndtloc/core/stamp.hpp"
#include "ndtloc/io/bag.hpp"

namespace ndtloc::runtime {

bool add_recorded(FusionSession& session, int input, const io::BagTopic& topic, std::span<const std::byte> data) {
  const std::string type = io::ros2_type_name(topic.type);
  if (type == "nav_msgs/msg/Odometry") return session.add(input, io::msg::decode_as<io::msg::Odometry>(data, topic.encoding));
  if (type == "sensor_msgs/msg/Imu") return session.add(input, io::msg::decode_as<io::msg::Imu>(data, topic.encoding));
  if (type == "geometry_msgs/msg/PoseWithCovarianceStamped")
    return session.add(input, io::msg::decode_as<io::msg::PoseWithCovarianceStamped>(data, topic.encoding));
  if (type == "geometry_msgs/msg/TwistWithCovarianceStamped")
    return session.add(input, io::msg::decode_as<io::msg::TwistWithCovarianceStamped>(data, topic.encoding));
  return false;
}

void set_recorded_transforms(TransformBuffer& tf, const io::BagTopic& topic, std::span<const std::byte> data) {
  const auto msg = io::msg::decode_as<io::msg::TFMessage>(data, topic.encoding);
  for (const io::msg::TransformStamped& t : msg.transforms) {
    Eigen::Isometry3d iso = Eigen::Isometry3d::Identity();
    iso.translation() = t.translation;
    iso.linear() = t.rotation.normalized().toRotationMatrix();
    tf.set(tf_frame(t.header.frame_id), tf_frame(t.child_frame_id), from_ns(t.header.stamp_ns), iso,
           topic.name == "/tf_static");
  }
}

RecordedFusionReport fuse_recording(const RecordedFusionOptions& o) {
  const std::unique_ptr<io::BagReader> bag = io::open_bag(o.bag);
  const io::BagSummary& summary = bag->summary();
  RecordedFusionReport report;
  report.warnings = summary.warnings;

  TransformBuffer tf(TransformBufferOptions{.history_s = 30.0, .extrapolation_s = 0});
  for (const StaticTransform& s : o.static_transforms) {
    std::string error;
    if (!tf.set(s.parent, s.child, 0, s.parent_from_child, true, &error))
      throw std::invalid_argument("static transform " + s.parent + " -> " + s.child + ": " + error);
  }
  FusionSession session(o.config, lookup_in(tf));

  // The recording's topics for each input, checked against what the input takes.
  std::vector<int> input_of_topic(summary.topics.size(), -1);
  std::vector<bool> is_tf(summary.topics.size(), false);
  std::vector<std::string> wanted;
  for (std::size_t i = 0; i < summary.topics.size(); ++i) {
    const io::BagTopic& t = summary.topics[i];
    if (t.name == "/tf" || t.name == "/tf_static") {
      is_tf[i] = true;
      wanted.push_back(t.name);
    } else if (const int in = session.input_of(t.name); in >= 0) {
      input_of_topic[i] = in;
      wanted.push_back(t.name);
    }
  }
  report.inputs.resize(o.config.inputs.size());
  for (std::size_t i = 0; i < o.config.inputs.size(); ++i) {
    report.inputs[i].name = o.config.inputs[i].name;
    report.inputs[i].topic = o.config.inputs[i].topic;
    if (summary.topic_index(o.config.inputs[i].topic) < 0)
      report.warnings.push_back(o.config.inputs[i].name + ": topic '" + o.config.inputs[i].topic + "' is not in " + o.bag);
  }
  bag->set_topic_filter(wanted);

  const double period = 1.0 / std::max(o.config.frequency, 1e-3);
  double next_tick = -1, clock = 0;
  const double start = from_ns(summary.start_ns), total = summary.duration_s();
  const auto emit = [&](double now) {
    const auto out = session.tick(now);
    if (!out) return;
    ++report.outputs;
    if (o.on_output) o.on_output(*out);
  };

  std::vector<bool> warned(o.config.inputs.size(), false);
  io::BagMessage m;
  while (bag->next(m)) {
    clock = from_ns(m.log_time_ns);
    if (next_tick < 0) next_tick = clock;
    for (; next_tick <= clock; next_tick += period) emit(next_tick);
    if (o.on_progress) o.on_progress(clock - start, total);
    const io::BagTopic& topic = summary.topics[m.topic];
    try {
      if (is_tf[m.topic]) {
        set_recorded_transforms(tf, topic, m.data);
        continue;
      }
      const int in = input_of_topic[m.topic];
      ++report.inputs[in].messages;
      const bool taken = add_recorded(session, in, topic, m.data);
      if (!taken && !warned[in]) {
        warned[in] = true;
        report.warnings.push_back(report.inputs[in].name + ": topic " + topic.name + " has type " + topic.type +
                                  ", which this input does not take");
      }
    } catch (const io::msg::MessageError& e) {
      if (is_tf[m.topic]) continue;
      const int in = input_of_topic[m.topic];
      ++report.inputs[in].malformed;
      if (!warned[in]) {
        warned[in] = true;
        report.warnings.push_back(report.inputs[in].name + ": " + topic.name + ": " + e.what());
      }
    }
  }
  // The last period's measurements; then the filter holds what the last output said.
  for (; next_tick <= clock + period; next_tick += period) emit(next_tick);
  report.final = session.output();
  for (std::size_t i = 0; i < report.inputs.size(); ++i) {
    report.inputs[i].counters = session.estimator().counters()[i];
    report.inputs[i].refusals = session.refusals()[i];
  }
  report.time_jumps = session.estimator().time_jumps();
  return report;
}

}  // namespace ndtloc::runtime
