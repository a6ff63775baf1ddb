// `ndtloc bag info|...`: recordings (ROS 1 bags, rosbag2 sqlite3 and MCAP) without ROS.
#include <cstdio>
#include <ctime>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/bag_convert.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "progress.hpp"

namespace ndtloc::tools {
namespace {

std::string human_bytes(std::uint64_t b) {
  const char* units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(b);
  int u = 0;
  while (v >= 1024 && u < 4) v /= 1024, ++u;
  char buf[32];
  std::snprintf(buf, sizeof buf, u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

std::string human_time(std::int64_t ns) {
  const std::time_t s = static_cast<std::time_t>(ns / 1000000000);
  std::tm tm{};
  gmtime_r(&s, &tm);
  char date[64], out[128];
  std::strftime(date, sizeof date, "%b %e %Y %H:%M:%S", &tm);
  std::snprintf(out, sizeof out, "%s.%03lld UTC (%lld.%09lld)", date, static_cast<long long>((ns / 1000000) % 1000),
                static_cast<long long>(ns / 1000000000), static_cast<long long>(ns % 1000000000));
  return out;
}

// A topic's mean rate over the recording (messages per second of the whole duration).
double frequency(const io::BagTopic& t, const io::BagSummary& s) {
  const double d = s.duration_s();
  return d > 0 && t.count > 1 ? static_cast<double>(t.count) / d : 0.0;
}

struct InfoArgs {
  std::string path;
  bool json = false;
};

void run_info(const InfoArgs& a) {
  const auto bag = io::open_bag(a.path);
  const io::BagSummary& s = bag->summary();
  if (a.json) {
    nlohmann::ordered_json j;
    j["path"] = a.path;
    j["storage"] = s.storage;
    j["files"] = s.files;
    j["bytes"] = s.bytes;
    j["duration_s"] = s.duration_s();
    j["start_ns"] = s.start_ns;
    j["end_ns"] = s.end_ns;
    j["messages"] = s.messages;
    j["topics"] = nlohmann::ordered_json::array();
    for (const auto& t : s.topics)
      j["topics"].push_back({{"name", t.name}, {"type", t.type}, {"count", t.count}, {"frequency_hz", frequency(t, s)},
                             {"encoding", t.encoding_name}});
    j["warnings"] = s.warnings;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  std::printf("Files:             %s\n", s.files.empty() ? "" : s.files.front().c_str());
  for (std::size_t i = 1; i < s.files.size(); ++i) std::printf("                   %s\n", s.files[i].c_str());
  std::printf("Bag size:          %s\n", human_bytes(s.bytes).c_str());
  std::printf("Storage id:        %s\n", s.storage.c_str());
  std::printf("Duration:          %.3fs\n", s.duration_s());
  std::printf("Start:             %s\n", human_time(s.start_ns).c_str());
  std::printf("End:               %s\n", human_time(s.end_ns).c_str());
  std::printf("Messages:          %llu\n", static_cast<unsigned long long>(s.messages));
  std::printf("Topic information:");
  for (std::size_t i = 0; i < s.topics.size(); ++i) {
    const auto& t = s.topics[i];
    std::printf("%s Topic: %s | Type: %s | Count: %llu | Frequency: %.2f Hz | Serialization Format: %s\n",
                i == 0 ? "" : "                  ", t.name.c_str(), t.type.c_str(), static_cast<unsigned long long>(t.count),
                frequency(t, s), t.encoding_name.c_str());
  }
  if (s.topics.empty()) std::printf("\n");
  for (const auto& w : s.warnings) std::fprintf(stderr, "ndtloc: warning: %s\n", w.c_str());
}

struct ConvertArgs {
  std::string in, out, compression = "zstd";
  bool json = false;
};

void run_convert(const ConvertArgs& a) {
  const auto bag = io::open_bag(a.in);
  for (const auto& w : bag->summary().warnings) std::fprintf(stderr, "ndtloc: warning: %s\n", w.c_str());
  io::McapWriterOptions options;
  options.compression = a.compression == "none" ? "" : a.compression;
  io::McapWriter out(a.out, options);
  Progress progress("converting " + a.in, a.json);
  const auto report = io::convert_to_mcap(*bag, out, [&](std::uint64_t done, std::uint64_t total) {
    progress.update(static_cast<double>(done), static_cast<double>(total), "messages");
  });
  out.close();
  if (a.json) {
    nlohmann::ordered_json j;
    j["in"] = a.in;
    j["out"] = a.out;
    j["messages"] = report.written;
    j["skipped_messages"] = report.skipped_messages;
    j["skipped_topics"] = report.skipped_topics;
    std::printf("%s\n", j.dump(2).c_str());
    return;
  }
  for (const auto& t : report.skipped_topics) std::fprintf(stderr, "ndtloc: skipped %s\n", t.c_str());
  std::fprintf(stderr, "%s: %llu messages written (%llu skipped)\n", a.out.c_str(),
               static_cast<unsigned long long>(report.written), static_cast<unsigned long long>(report.skipped_messages));
}

}  // namespace

void add_bag_commands(CLI::App& app) {
  CLI::App* bag = app.add_subcommand("bag", "Recordings: ROS 1 bags, rosbag2 (sqlite3, MCAP) and MCAP files");
  bag->require_subcommand(1);

  auto info = std::make_shared<InfoArgs>();
  CLI::App* cmd = bag->add_subcommand("info", "Storage, duration and per topic its type, count and rate");
  cmd->add_option("path", info->path, "a .bag, .db3 or .mcap file, or a rosbag2 directory")->required();
  cmd->add_flag("--json", info->json, "machine-readable output");
  cmd->callback([info] { run_info(*info); });

  auto convert = std::make_shared<ConvertArgs>();
  cmd = bag->add_subcommand("convert", "A ROS 1 bag or rosbag2 recording as MCAP (ROS 2 profile, CDR)");
  cmd->add_option("in", convert->in, "a .bag, .db3 or .mcap file, or a rosbag2 directory")->required();
  cmd->add_option("out", convert->out, "the MCAP file to write")->required();
  cmd->add_option("--compression", convert->compression, "chunk compression")->check(CLI::IsMember({"zstd", "lz4", "none"}));
  cmd->add_flag("--json", convert->json, "machine-readable report, no progress line");
  cmd->callback([convert] { run_convert(*convert); });

  add_bag_dds_commands(bag);
}

}  // namespace ndtloc::tools
