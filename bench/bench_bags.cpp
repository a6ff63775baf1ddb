// Recordings: read throughput of each container against reading the file's bytes raw (one run, side
// by side), and `ndtloc localize`'s scans per second on the real keyframe sequence (MulRan KAIST03).
#include <benchmark/benchmark.h>

#include <atomic>
#include <filesystem>
#include <fstream>
#include <random>

#include "bench_support.hpp"
#include "ndtloc/core/map_accumulator.hpp"
#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/io/scan_folder.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/runtime/bag_player.hpp"
#include "ndtloc/runtime/daemon.hpp"
#include "test_support.hpp"

namespace ndtloc::bench {
namespace {

// 200 PointCloud2 messages of 16k x/y/z/intensity points (~50 MB), written once per compression.
const std::string& generated_mcap(const std::string& compression) {
  static std::map<std::string, std::string> files;
  auto& path = files[compression];
  if (!path.empty()) return path;
  path = (scratch_dir() / ("clouds_" + (compression.empty() ? std::string("none") : compression) + ".mcap")).string();
  io::McapWriterOptions o;
  o.compression = compression;
  io::McapWriter w(path, o);
  const auto ch = w.add_channel({"/points", "sensor_msgs/msg/PointCloud2", io::msg::ros2msg_definition(io::msg::Type::PointCloud2)});
  std::mt19937 rng(1);
  std::normal_distribution<float> d(0.f, 20.f);
  std::vector<float> points(4 * 16384);
  std::vector<std::byte> bytes;
  io::msg::PointCloud2 m;
  for (std::uint32_t f = 0; f < 4; ++f) m.fields.push_back({std::string(1, "xyzi"[f]), 4 * f, 7, 1});
  m.layout.width = 16384, m.layout.height = 1, m.layout.point_step = 16, m.layout.row_step = 16 * 16384;
  for (int i = 0; i < 200; ++i) {
    for (auto& p : points) p = std::round(d(rng) * 100.f) / 100.f;  // centimetres, as sensors give them
    m.layout.data = std::as_bytes(std::span(points));
    m.header.stamp_ns = 1'700'000'000'000'000'000 + i * 100'000'000LL;
    io::msg::encode(m, io::MessageEncoding::Cdr, bytes);
    w.write(ch, m.header.stamp_ns, m.header.stamp_ns, bytes);
  }
  w.close();
  return path;
}

void read_bag(benchmark::State& state, const std::string& path) {
  std::uint64_t messages = 0;
  for (auto _ : state) {
    const auto bag = io::open_bag(path);
    io::BagMessage m;
    while (bag->next(m)) {
      benchmark::DoNotOptimize(m.data.data());
      ++messages;
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * std::filesystem::file_size(path)));
  state.SetItemsProcessed(static_cast<std::int64_t>(messages));
}

// The peer every container is held to: the file's bytes read into memory (from the page cache).
void read_raw(benchmark::State& state, const std::string& path) {
  std::vector<char> buffer(std::filesystem::file_size(path));
  for (auto _ : state) {
    std::ifstream in(path, std::ios::binary);
    in.read(buffer.data(), static_cast<std::streamsize>(buffer.size()));
    benchmark::DoNotOptimize(buffer.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * buffer.size()));
}

void register_container(const std::string& name, const std::function<std::string()>& path) {
  benchmark::RegisterBenchmark(("bag_read/" + name + "/ndtloc").c_str(), [path](benchmark::State& s) { read_bag(s, path()); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
  benchmark::RegisterBenchmark(("bag_read/" + name + "/raw").c_str(), [path](benchmark::State& s) { read_raw(s, path()); })
      ->Unit(benchmark::kMillisecond)
      ->UseRealTime();
}

// The daemon over the keyframes, as `ndtloc localize --config packaging/config/keyframes.yaml` runs it.
void localize_sequence(benchmark::State& state, const std::filesystem::path& sequence) {
  const std::string map = (scratch_dir() / "kaist03_map.pcd").string();
  if (!std::filesystem::exists(map)) {
    const io::ScanFolder folder = io::read_scan_folder((sequence / "scans").string());
    const Trajectory poses = io::read_kitti_poses((sequence / "poses_kitti.txt").string(), folder.times);
    MapAccumulator acc(0.2);
    for (std::size_t i = 0; i < folder.files.size(); ++i) {
      const PointCloud c = io::read_pcd(folder.files[i]);
      acc.add(*PointView::of(c), poses.poses[i].pose);
    }
    io::write_pcd(map, xyz_cloud(acc.points()), io::PcdData::Binary);
  }
  runtime::RunConfig c = runtime::read_run_config(std::string(NDTLOC_SOURCE_DIR) + "/packaging/config/keyframes.yaml", false);
  c.map_pcd = map;
  c.source = "scans", c.scans = (sequence / "scans").string();
  c.speed = 0, c.dds = false, c.print_scans = false;
  c.initial_pose = Vector6d::Zero();  // the first SLAM pose is the identity
  std::uint64_t scans = 0, tracked = 0;
  for (auto _ : state) {
    runtime::Daemon daemon(c);
    std::atomic<bool> stop{false};
    const auto s = daemon.run(stop);
    scans += s.processed;
    tracked += s.good;
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(scans));
  state.counters["tracked_fraction"] = scans ? static_cast<double>(tracked) / static_cast<double>(scans) : 0.0;
}

// 2 s of a drive's topics at their rates (IMU 200 Hz, 64k-point clouds 10 Hz) played at real time over
// DDS with nobody subscribed: how far behind its recorded time each message goes out.
void play_pacing(benchmark::State& state) {
  const std::string path = (scratch_dir() / "pacing.mcap").string();
  if (!std::filesystem::exists(path)) {
    io::McapWriter w(path);
    const auto imu = w.add_channel({"/imu", "sensor_msgs/msg/Imu", io::msg::ros2msg_definition(io::msg::Type::Imu)});
    const auto cloud = w.add_channel({"/points", "sensor_msgs/msg/PointCloud2", io::msg::ros2msg_definition(io::msg::Type::PointCloud2)});
    std::vector<float> points(4 * 65536, 1.0f);
    std::vector<std::byte> bytes;
    io::msg::PointCloud2 c;
    for (std::uint32_t f = 0; f < 4; ++f) c.fields.push_back({std::string(1, "xyzi"[f]), 4 * f, 7, 1});
    c.layout.width = 65536, c.layout.height = 1, c.layout.point_step = 16, c.layout.row_step = 16 * 65536;
    c.layout.data = std::as_bytes(std::span(points));
    const std::int64_t t0 = 1'700'000'000'000'000'000;
    for (int i = 0; i < 400; ++i) {
      const std::int64_t t = t0 + i * 5'000'000;
      io::msg::Imu m;
      m.header.stamp_ns = t;
      io::msg::encode(m, io::MessageEncoding::Cdr, bytes);
      w.write(imu, t, t, bytes);
      if (i % 20 == 0) {
        c.header.stamp_ns = t;
        io::msg::encode(c, io::MessageEncoding::Cdr, bytes);
        w.write(cloud, t, t, bytes);
      }
    }
    w.close();
  }
  auto options = transport::ParticipantOptions::from_environment("ndtloc_bench_play");
  options.domain_id = testing::test_domain_id();
  options.localhost_only = true;
  transport::Participant p(options);
  runtime::BagPlayReport report;
  for (auto _ : state) report = runtime::play_bag(p, {path, 1.0, {}, false, false, 40, 0.0}, [] { return false; });
  state.counters["messages"] = static_cast<double>(report.played);
  state.counters["late_median_ms"] = report.late_ms.median;
  state.counters["late_p99_ms"] = report.late_ms.p99;
  state.counters["late_max_ms"] = report.late_ms.max;
}

const int registered = [] {
  benchmark::RegisterBenchmark("bag_play/pacing/imu200hz_clouds10hz/ndtloc", play_pacing)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
  for (const char* compression : {"zstd", "lz4", ""})
    register_container(std::string("mcap_") + (*compression ? compression : "none") + "/50MB", [compression] { return generated_mcap(compression); });
  if (const auto data = testing::shared_data()) {
    const auto husky = *data / "bags/ros1/robot_localization_test1.bag";
    if (std::filesystem::exists(husky)) register_container("ros1_bz2/husky", [husky] { return husky.string(); });
    const auto nebula = *data / "bags/rosbag2/nebula_vlp16/1673400471837873222_0.db3";
    if (std::filesystem::exists(nebula)) register_container("sqlite3/nebula_vlp16", [nebula] { return nebula.string(); });
    const auto kaist = *data / "sequences/mulran_kaist03";
    if (std::filesystem::exists(kaist))
      benchmark::RegisterBenchmark("localize/kaist03_keyframes/ndtloc", [kaist](benchmark::State& s) { localize_sequence(s, kaist); })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
  }
  return 0;
}();

}  // namespace
}  // namespace ndtloc::bench
