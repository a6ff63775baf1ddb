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

// A topic's writer behind a type-erased call: CDR bytes in, the generated message out on the wire.
struct Player {
  std::function<bool(std::span<const std::byte>)> write;
  std::function<void(std::chrono::milliseconds)> drain;  // waits for reliable readers to acknowledge
  io::msg::Type from_ros1 = io::msg::Type::Unknown;  // a ROS 1 type to transcode first
};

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

BagPlayReport play_bag(transport::Participant& p, const BagPlayOptions& o, const std::function<bool()>& stop) {
  BagPlayReport report;
  auto bag = io::open_bag(o.path);
  for (const auto& w : bag->summary().warnings) std::fprintf(stderr, "ndtloc: warning: %s\n", w.c_str());
  const auto& topics = bag->summary().topics;
  std::vector<std::unique_ptr<Player>> players(topics.size());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const io::BagTopic& t = topics[i];
    if (!o.topics.empty() && std::find(o.topics.begin(), o.topics.end(), t.name) == o.topics.end()) continue;
    auto player = std::make_unique<Player>();
    if (t.encoding == io::MessageEncoding::Ros1) player->from_ros1 = io::msg::type_of(t.type);
    const bool usable = t.encoding == io::MessageEncoding::Cdr ||
                        (t.encoding == io::MessageEncoding::Ros1 && player->from_ros1 != io::msg::Type::Unknown);
    const auto dds = transport::dds_type_name(io::ros2_type_name(t.type));
    const bool known = usable && dds && transport::with_message_type(*dds, [&]<class T>(std::type_identity<T>) {
      auto w = std::make_shared<transport::Writer<T>>(p.writer<T>(t.name, recorded_qos(t)));
      auto m = std::make_shared<T>();
      player->write = [w, m](std::span<const std::byte> cdr) { return transport::from_cdr(cdr, *m) && w->write(*m); };
      player->drain = [w](std::chrono::milliseconds timeout) { w->wait_for_acknowledgments(timeout); };
    });
    if (!known) {
      report.skipped_topics.push_back(t.name + " (" + t.type + "): no DDS type for it in ndtloc");
      continue;
    }
    players[i] = std::move(player);
  }
  transport::Writer<rosgraph_msgs::msg::Clock> clock_writer;
  if (o.clock)
    clock_writer = p.writer<rosgraph_msgs::msg::Clock>("/clock", {transport::Reliability::BestEffort, transport::Durability::Volatile, 1});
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
      Player* player = players[m.topic].get();
      if (!player) continue;
      if (!started) t0 = m.log_time_ns, started = true;
      const Clock::time_point due = o.rate > 0 ? start + seconds(static_cast<double>(m.log_time_ns - t0) * 1e-9 / o.rate) : Clock::now();
      for (;;) {  // wait for the message's time; /clock ticks meanwhile with the playback time
        const auto now = Clock::now();
        if (o.clock && now >= next_tick) {
          rosgraph_msgs::msg::Clock c;
          const double played_s = std::chrono::duration<double>(now - start).count() * (o.rate > 0 ? o.rate : 1.0);
          c.clock(transport::to_time(std::min(m.log_time_ns, t0 + static_cast<std::int64_t>(played_s * 1e9))));
          clock_writer.write(c);
          next_tick = now + seconds(1.0 / std::max(1.0, o.clock_hz));
        }
        if (now >= due || stop()) break;
        std::this_thread::sleep_until(o.clock ? std::min(due, next_tick) : due);
      }
      std::span<const std::byte> bytes = m.data;
      if (player->from_ros1 != io::msg::Type::Unknown) {
        try {
          io::msg::transcode(player->from_ros1, m.data, io::MessageEncoding::Ros1, io::MessageEncoding::Cdr, cdr);
        } catch (const io::msg::MessageError& e) {
          if (report.refused++ == 0) std::fprintf(stderr, "ndtloc: skipped a message: %s\n", e.what());
          continue;
        }
        bytes = cdr;
      }
      if (player->write(bytes)) {
        ++report.played;
        if (o.rate > 0) late.add(std::chrono::duration<double, std::milli>(Clock::now() - due).count());
      } else {
        ++report.refused;
      }
    }
  }
  // The last messages are still on their way when playback ends: reliable readers acknowledge
  // them; best-effort ones (a recorder) get a moment, since over shared memory a sample whose
  // writer is gone is never taken (the last message of a play went missing in ~1 of 4 runs).
  const auto drain_until = Clock::now() + std::chrono::seconds(2);
  for (const auto& player : players)
    if (player && player->drain)
      player->drain(std::chrono::duration_cast<std::chrono::milliseconds>(
          std::max(drain_until - Clock::now(), Clock::duration::zero())));
  if (report.played > 0 && !stop()) std::this_thread::sleep_for(std::chrono::milliseconds(300));
  report.late_ms = late.summary();
  return report;
}

}  // namespace ndtloc::runtime
