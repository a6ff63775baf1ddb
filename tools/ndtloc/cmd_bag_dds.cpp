// `ndtloc bag play` and `ndtloc bag record`: recordings to and from a running ROS 2 graph over DDS,
// with ROS 2 names, types and QoS, and /clock for use_sim_time consumers.
#include <chrono>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "commands.hpp"
#include "dds_tools.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/runtime/bag_player.hpp"
#include "ndtloc/transport/geometry.hpp"

namespace ndtloc::tools {
namespace {

using Clock = std::chrono::steady_clock;

std::string qos_yaml(const transport::Qos& q) {
  return "- history: 1\n  depth: " + std::to_string(q.depth) + "\n  reliability: " +
         (q.reliability == transport::Reliability::Reliable ? "1" : "2") + "\n  durability: " +
         (q.durability == transport::Durability::TransientLocal ? "1" : "2") +
         "\n  deadline:\n    sec: 0\n    nsec: 0\n  lifespan:\n    sec: 0\n    nsec: 0\n  liveliness: 1\n"
         "  liveliness_lease_duration:\n    sec: 0\n    nsec: 0\n  avoid_ros_namespace_conventions: false\n";
}

// ---- play ----------------------------------------------------------------------------------------

struct PlayArgs {
  DomainArgs domain;
  std::string path;
  double rate = 1.0;
  std::vector<std::string> topics;
  bool loop = false, clock = false;
  double clock_hz = 40;
  double wait = 1.0;
};

int run_play(const PlayArgs& a) {
  runtime::install_stop_handlers();
  const auto options = participant_options(a.domain, "ndtloc_bag_play");
  if (const std::string w = transport::socket_buffer_warning(options); !w.empty()) std::fprintf(stderr, "ndtloc: %s\n", w.c_str());
  transport::Participant p(options);
  const runtime::BagPlayOptions o{a.path, a.rate, a.topics, a.loop, a.clock, a.clock_hz, a.wait};
  const auto report = runtime::play_bag(p, o, [] { return runtime::stop_requested().load(); });
  for (const auto& t : report.skipped_topics) std::fprintf(stderr, "ndtloc: not playing %s\n", t.c_str());
  std::fprintf(stderr, "ndtloc: played %llu messages from %s (%llu refused); behind the recording's pace: median %.2f ms, p99 %.2f ms, max %.2f ms\n",
               static_cast<unsigned long long>(report.played), a.path.c_str(), static_cast<unsigned long long>(report.refused),
               report.late_ms.median, report.late_ms.p99, report.late_ms.max);
  // Reliable readers get what is still in the writers' history before the participant goes.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  return 0;
}

// ---- record --------------------------------------------------------------------------------------

struct RecordArgs {
  DomainArgs domain;
  std::string out;
  std::vector<std::string> topics;
  bool all = false;
  double max_duration = 0;
  std::string compression = "zstd";
};

struct Received {
  std::uint16_t channel;
  std::int64_t log_ns, publish_ns;
  std::vector<std::byte> cdr;
};

// What the middleware threads hand the writing thread; bounded, the oldest dropped (and counted).
struct Inbox {
  std::mutex mutex;
  std::deque<Received> queue;
  std::uint64_t dropped = 0;
  static constexpr std::size_t kMax = 2000;
  void push(Received r) {
    std::lock_guard lock(mutex);
    if (queue.size() >= kMax) queue.pop_front(), ++dropped;
    queue.push_back(std::move(r));
  }
};

void write_metadata(const std::filesystem::path& dir, const std::string& file, const io::BagSummary& s,
                    const std::map<std::string, std::string>& qos) {
  YAML::Emitter y;
  y << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value << YAML::BeginMap;
  y << YAML::Key << "version" << YAML::Value << 5 << YAML::Key << "storage_identifier" << YAML::Value << "mcap";
  y << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value << (s.end_ns - s.start_ns) << YAML::EndMap;
  y << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch" << YAML::Value << s.start_ns << YAML::EndMap;
  y << YAML::Key << "message_count" << YAML::Value << s.messages;
  y << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const auto& t : s.topics) {
    y << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
    y << YAML::Key << "name" << YAML::Value << t.name << YAML::Key << "type" << YAML::Value << t.type;
    y << YAML::Key << "serialization_format" << YAML::Value << "cdr";
    y << YAML::Key << "offered_qos_profiles" << YAML::Value << (qos.count(t.name) ? qos.at(t.name) : "");
    y << YAML::EndMap << YAML::Key << "message_count" << YAML::Value << t.count << YAML::EndMap;
  }
  y << YAML::EndSeq;
  y << YAML::Key << "compression_format" << YAML::Value << "" << YAML::Key << "compression_mode" << YAML::Value << "";
  y << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq << file << YAML::EndSeq;
  y << YAML::Key << "files" << YAML::Value << YAML::BeginSeq << YAML::BeginMap << YAML::Key << "path" << YAML::Value << file;
  y << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds_since_epoch" << YAML::Value << s.start_ns << YAML::EndMap;
  y << YAML::Key << "duration" << YAML::Value << YAML::BeginMap << YAML::Key << "nanoseconds" << YAML::Value << (s.end_ns - s.start_ns) << YAML::EndMap;
  y << YAML::Key << "message_count" << YAML::Value << s.messages << YAML::EndMap << YAML::EndSeq;
  y << YAML::EndMap << YAML::EndMap;
  std::ofstream(dir / "metadata.yaml") << y.c_str() << "\n";
}

int run_record(const RecordArgs& a) {
  runtime::install_stop_handlers();
  namespace fs = std::filesystem;
  if (fs::exists(a.out)) throw std::runtime_error(a.out + ": exists already (rosbag2 does not write over a bag either)");
  fs::create_directories(a.out);
  const std::string file = fs::path(a.out).filename().string() + "_0.mcap";
  io::McapWriterOptions options;
  options.compression = a.compression == "none" ? "" : a.compression;
  io::McapWriter writer((fs::path(a.out) / file).string(), options);
  transport::Participant p(participant_options(a.domain, "ndtloc_bag_record"));
  Inbox inbox;
  std::map<std::string, std::shared_ptr<void>> readers;  // by topic
  std::map<std::string, std::string> qos_of;
  std::set<std::string> refused;
  io::BagSummary summary;  // what was written, for metadata.yaml
  std::map<std::uint16_t, std::size_t> topic_of_channel;
  bool first = true;
  const auto store = [&](const Received& r) {
    writer.write(r.channel, r.log_ns, r.publish_ns > 0 ? r.publish_ns : r.log_ns, r.cdr);
    ++summary.topics[topic_of_channel[r.channel]].count;
    ++summary.messages;
    summary.start_ns = first ? r.log_ns : std::min(summary.start_ns, r.log_ns);
    summary.end_ns = std::max(summary.end_ns, r.log_ns);
    first = false;
  };
  const auto start = Clock::now();
  while (!runtime::stop_requested() &&
         (a.max_duration <= 0 || std::chrono::duration<double>(Clock::now() - start).count() < a.max_duration)) {
    for (const auto& t : p.topics()) {
      const auto ros = transport::ros_topic_name(t.topic);
      if (!ros || t.writers == 0 || readers.count(*ros) || refused.count(*ros)) continue;
      if (!a.all && std::find(a.topics.begin(), a.topics.end(), *ros) == a.topics.end()) continue;
      const auto ros_type = transport::ros_type_name(t.type);
      const std::string schema = ros_type ? io::msg::ros2msg_definition(*ros_type) : "";
      // Latched topics are asked for their history; everything else best effort, which every writer matches.
      const transport::Qos qos = *ros == "/map" || *ros == "/tf_static"
                                     ? transport::Qos::latched()
                                     : transport::Qos{transport::Reliability::BestEffort, transport::Durability::Volatile, 100};
      std::uint16_t channel = 0;
      const bool known = !schema.empty() && transport::with_message_type(t.type, [&]<class T>(std::type_identity<T>) {
        channel = writer.add_channel({*ros, *ros_type, schema, "ros2msg", "cdr", qos_yaml(qos)});
        readers[*ros] = std::make_shared<transport::Reader<T>>(
            p.reader<T>(*ros, qos, [&inbox, channel](const T& m, const transport::ReceiveInfo& info) {
              Received r{channel, transport::now_ns(), info.source_timestamp_ns, {}};
              transport::to_cdr(m, r.cdr);
              inbox.push(std::move(r));
            }));
      });
      if (!known) {
        refused.insert(*ros);
        std::fprintf(stderr, "ndtloc: not recording %s (%s): a type ndtloc cannot record\n", ros->c_str(), ros_type_or_raw(t.type).c_str());
        continue;
      }
      qos_of[*ros] = qos_yaml(qos);
      topic_of_channel[channel] = summary.topics.size();
      summary.topics.push_back({*ros, *ros_type});
      std::fprintf(stderr, "ndtloc: recording %s (%s)\n", ros->c_str(), ros_type->c_str());
    }
    std::deque<Received> batch;
    {
      std::lock_guard lock(inbox.mutex);
      batch.swap(inbox.queue);
    }
    for (const Received& r : batch) store(r);
    if (batch.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  readers.clear();  // no callback after this
  for (const Received& r : inbox.queue) store(r);
  writer.close();
  write_metadata(a.out, file, summary, qos_of);
  std::fprintf(stderr, "ndtloc: %s: %llu messages on %zu topics%s\n", a.out.c_str(), static_cast<unsigned long long>(summary.messages),
               summary.topics.size(), inbox.dropped ? (", " + std::to_string(inbox.dropped) + " dropped (the writer fell behind)").c_str() : "");
  return 0;
}

}  // namespace

void add_bag_dds_commands(CLI::App* bag) {
  auto play = std::make_shared<PlayArgs>();
  CLI::App* cmd = bag->add_subcommand("play", "Publish a recording over DDS at its own pace (ROS 2 names, types and QoS)");
  cmd->add_option("path", play->path, "a .bag, .db3 or .mcap file, or a rosbag2 directory")->required();
  cmd->add_option("--rate", play->rate, "factor of the recording's pace (0: as fast as possible)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--topics", play->topics, "only these topics");
  cmd->add_flag("--loop", play->loop, "play again from the start when it ends, until stopped");
  cmd->add_flag("--clock", play->clock, "publish /clock (rosgraph_msgs/Clock) with the playback time, for use_sim_time");
  cmd->add_option("--clock-hz", play->clock_hz, "rate of /clock")->check(CLI::PositiveNumber);
  cmd->add_option("--wait", play->wait, "seconds for subscribers to be discovered before the first message");
  add_domain_options(cmd, play->domain);
  cmd->callback([play] { std::exit(run_play(*play)); });

  auto record = std::make_shared<RecordArgs>();
  cmd = bag->add_subcommand("record", "Record topics of the graph into MCAP (a rosbag2 directory with metadata.yaml)");
  cmd->add_option("-o,--output", record->out, "the bag directory to create")->required();
  cmd->add_option("topics", record->topics, "topics to record");
  cmd->add_flag("-a,--all", record->all, "every topic of a type ndtloc knows");
  cmd->add_option("--max-duration", record->max_duration, "stop after this many seconds")->check(CLI::NonNegativeNumber);
  cmd->add_option("--compression", record->compression, "chunk compression")->check(CLI::IsMember({"zstd", "lz4", "none"}));
  add_domain_options(cmd, record->domain);
  cmd->callback([record] {
    if (!record->all && record->topics.empty()) throw CLI::ValidationError("topics", "name topics or give --all");
    std::exit(run_record(*record));
  });
}

}  // namespace ndtloc::tools
