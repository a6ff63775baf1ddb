#include "ndtloc/runtime/bag_player.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <memory>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "ndtloc/core/running_statistics.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/message_dispatch.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"

namespace ndtloc::runtime {
namespace {

using Clock = std::chrono::steady_clock;

Clock::duration seconds(double s) { return std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(s)); }

}  // namespace

transport::Qos recorded_qos(const io::BagTopic& t) {
  transport::Qos q = t.name == "/tf_static" ? transport::Qos::tf_static()
                     : t.name == "/tf"      ? transport::Qos::tf()
                     : t.name == "/map"     ? transport::Qos::latched()
                                            : transport::Qos::system_default();
  if (t.offered_qos.empty()) return q;
  try {  // reliability 1 reliable / 2 best effort; durability 1 transient local / 2 volatile
    const YAML::Node profiles = YAML::Load(t.offered_qos);
    if (profiles.IsSequence() && profiles.size() > 0) {
      const YAML::Node p = profiles[0];
      if (p["reliability"]) q.reliability = p["reliability"].as<int>() == 2 ? transport::Reliability::BestEffort : transport::Reliability::Reliable;
      if (p["durability"]) q.durability = p["durability"].as<int>() == 1 ? transport::Durability::TransientLocal : transport::Durability::Volatile;
      if (p["depth"] && p["depth"].as<int>() > 0) q.depth = p["depth"].as<int>();
    }
  } catch (const YAML::Exception&) {  // not what rosbag2 writes: the defaults stand
  }
  return q;
}

BagPlayReport pace_bag(const BagPlayOptions& o, const SinkFor& sink_for, const std::function<bool()>& stop,
                       const std::function<void(std::int64_t)>& tick) {
  BagPlayReport report;
  auto bag = io::open_bag(o.path);
  for (const auto& w : bag->summary().warnings) std::fprintf(stderr, "ndtloc: warning: %s\n", w.c_str());
  const auto& topics = bag->summary().topics;
  struct Topic {
    CdrSink sink;
    io::msg::Type from_ros1 = io::msg::Type::Unknown;  // a ROS 1 type to transcode first
  };
  std::vector<Topic> sinks(topics.size());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const io::BagTopic& t = topics[i];
    if (!o.topics.empty() && std::find(o.topics.begin(), o.topics.end(), t.name) == o.topics.end()) continue;
    if (t.encoding == io::MessageEncoding::Ros1) sinks[i].from_ros1 = io::msg::type_of(t.type);
    std::string why_not = "not CDR, nor a ROS 1 type ndtloc transcodes";
    if (t.encoding == io::MessageEncoding::Cdr ||
        (t.encoding == io::MessageEncoding::Ros1 && sinks[i].from_ros1 != io::msg::Type::Unknown))
      sinks[i].sink = sink_for(t, io::ros2_type_name(t.type), why_not);
    if (!sinks[i].sink) report.skipped_topics.push_back(t.name + " (" + t.type + "): " + why_not);
  }
  std::this_thread::sleep_for(seconds(o.discovery_wait_s));

  RunningStatistics late;
  std::vector<std::byte> cdr;
  for (bool first_round = true; first_round || (o.loop && !stop()); first_round = false) {
    if (!first_round) bag = io::open_bag(o.path);
    if (!o.topics.empty()) bag->set_topic_filter(o.topics);
    const Clock::time_point start = Clock::now();
    Clock::time_point next_tick = start;
    std::int64_t t0 = 0;
    bool started = false;
    io::BagMessage m;
    while (!stop() && bag->next(m)) {
      const Topic& topic = sinks[m.topic];
      if (!topic.sink) continue;
      if (!started) t0 = m.log_time_ns, started = true;
      const Clock::time_point due = o.rate > 0 ? start + seconds(static_cast<double>(m.log_time_ns - t0) * 1e-9 / o.rate) : Clock::now();
      const bool ticking = o.clock && tick;
      for (;;) {  // wait for the message's time; the clock ticks meanwhile with the playback time
        const auto now = Clock::now();
        if (ticking && now >= next_tick) {
          const double played_s = std::chrono::duration<double>(now - start).count() * (o.rate > 0 ? o.rate : 1.0);
          tick(std::min(m.log_time_ns, t0 + static_cast<std::int64_t>(played_s * 1e9)));
          next_tick = now + seconds(1.0 / std::max(1.0, o.clock_hz));
        }
        if (now >= due || stop()) break;
        std::this_thread::sleep_until(ticking ? std::min(due, next_tick) : due);
      }
      std::span<const std::byte> bytes = m.data;
      if (topic.from_ros1 != io::msg::Type::Unknown) {
        try {
          io::msg::transcode(topic.from_ros1, m.data, io::MessageEncoding::Ros1, io::MessageEncoding::Cdr, cdr);
        } catch (const io::msg::MessageError& e) {
          if (report.refused++ == 0) std::fprintf(stderr, "ndtloc: skipped a message: %s\n", e.what());
          continue;
        }
        bytes = cdr;
      }
      if (topic.sink(bytes)) {
        ++report.played;
        if (o.rate > 0) late.add(std::chrono::duration<double, std::milli>(Clock::now() - due).count());
      } else {
        ++report.refused;
      }
    }
  }
  report.late_ms = late.summary();
  return report;
}

BagPlayReport play_bag(transport::Participant& p, const BagPlayOptions& o, const std::function<bool()>& stop) {
  // A topic's writer behind a type-erased call: CDR bytes in, the generated message out on the wire.
  std::vector<std::function<void(std::chrono::milliseconds)>> drains;  // wait for reliable readers to acknowledge
  const SinkFor writer_for = [&](const io::BagTopic& t, const std::string& ros2_type, std::string& why_not) -> CdrSink {
    CdrSink sink;
    const auto dds = transport::dds_type_name(ros2_type);
    const bool known = dds && transport::with_message_type(*dds, [&]<class T>(std::type_identity<T>) {
      auto w = std::make_shared<transport::Writer<T>>(p.writer<T>(t.name, recorded_qos(t)));
      auto m = std::make_shared<T>();
      sink = [w, m](std::span<const std::byte> cdr) { return transport::from_cdr(cdr, *m) && w->write(*m); };
      drains.push_back([w](std::chrono::milliseconds timeout) { w->wait_for_acknowledgments(timeout); });
    });
    if (!known) why_not = "no DDS type for it in ndtloc";
    return sink;
  };
  transport::Writer<rosgraph_msgs::msg::Clock> clock_writer;
  if (o.clock)
    clock_writer = p.writer<rosgraph_msgs::msg::Clock>("/clock", {transport::Reliability::BestEffort, transport::Durability::Volatile, 1});
  const auto tick = [&](std::int64_t playback_ns) {
    rosgraph_msgs::msg::Clock c;
    c.clock(transport::to_time(playback_ns));
    clock_writer.write(c);
  };
  BagPlayReport report = pace_bag(o, writer_for, stop, tick);
  // The last messages are still on their way when playback ends: reliable readers acknowledge
  // them; best-effort ones (a recorder) get a moment, since over shared memory a sample whose
  // writer is gone is never taken (the last message of a play went missing in ~1 of 4 runs).
  const auto drain_until = Clock::now() + std::chrono::seconds(2);
  for (const auto& drain : drains)
    drain(std::chrono::duration_cast<std::chrono::milliseconds>(std::max(drain_until - Clock::now(), Clock::duration::zero())));
  if (report.played > 0 && !stop()) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  return report;
}

}  // namespace ndtloc::runtime
