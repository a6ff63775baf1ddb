// `ndtloc bag play` into `ndtloc bag record`, two processes over DDS: every message arrives, with
// its bytes, and /clock runs with the recording's time; the recording reads back as rosbag2 does.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <thread>

#include <yaml-cpp/yaml.h>

#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

std::string cli(const std::string& args) {
  return std::string(NDTLOC_CLI) + " " + args + " --localhost --domain " + std::to_string(testing::test_domain_id());
}

TEST(BagPlayRecord, EveryMessageOfARecordingGoesThroughTheGraph) {
  testing::TempDir dir;
  std::map<std::string, std::vector<std::vector<std::byte>>> sent;
  {
    io::McapWriter w(dir.file("in.mcap"));
    const std::string reliable = "- history: 1\n  depth: 100\n  reliability: 1\n  durability: 2\n";
    const auto imu = w.add_channel({"/imu/data", "sensor_msgs/msg/Imu", io::msg::ros2msg_definition(io::msg::Type::Imu), "ros2msg", "cdr", reliable});
    const auto odom = w.add_channel({"/odom", "nav_msgs/msg/Odometry", io::msg::ros2msg_definition(io::msg::Type::Odometry), "ros2msg", "cdr", reliable});
    std::vector<std::byte> b;
    const std::int64_t t0 = 1'700'000'000'000'000'000;
    for (int i = 0; i < 200; ++i) {
      const std::int64_t t = t0 + i * 10'000'000;  // 100 Hz for 2 s
      io::msg::Imu m;
      m.header = {t, "imu_link"};
      m.angular_velocity = {0.01 * i, 0, 0};
      io::msg::encode(m, io::MessageEncoding::Cdr, b);
      w.write(imu, t, t, b);
      sent["/imu/data"].push_back(b);
      if (i % 4 == 0) {
        io::msg::Odometry o;
        o.header = {t, "odom"};
        o.child_frame_id = "base_link";
        o.twist.linear = {1.0 + i, 0, 0};
        io::msg::encode(o, io::MessageEncoding::Cdr, b);
        w.write(odom, t, t, b);
        sent["/odom"].push_back(b);
      }
    }
    w.close();
  }
  // The recorder runs until SIGINT (as a user stops it), so a slow start of either process on a busy
  // machine cannot cut the recording short.
  const auto started = testing::run_command(cli("bag record --all -o " + dir.file("out")) + " > " + dir.file("record.log") +
                                            " 2>&1 & echo $! > " + dir.file("record.pid"));
  ASSERT_EQ(started.status, 0) << started.out;
  int pid = 0;
  std::ifstream(dir.file("record.pid")) >> pid;
  ASSERT_GT(pid, 0);
  // play waits for discovery (--wait) before its first message.
  const auto played = testing::run_command(cli("bag play --clock --wait 3 " + dir.file("in.mcap")));
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const std::string p = std::to_string(pid);
  testing::run_command("kill -INT " + p + "; while kill -0 " + p + " 2>/dev/null; do sleep 0.1; done");
  ASSERT_EQ(played.status, 0) << played.out;
  std::ifstream log(dir.file("record.log"));
  const std::string record_log((std::istreambuf_iterator<char>(log)), std::istreambuf_iterator<char>());
  ASSERT_TRUE(std::filesystem::exists(dir.file("out/metadata.yaml"))) << record_log;

  // A rosbag2 directory: metadata.yaml names the file and the counts.
  const YAML::Node meta = YAML::LoadFile(dir.file("out/metadata.yaml"))["rosbag2_bagfile_information"];
  EXPECT_EQ(meta["storage_identifier"].as<std::string>(), "mcap");
  const auto bag = io::open_bag(dir.file("out"));
  EXPECT_EQ(meta["message_count"].as<std::uint64_t>(), bag->summary().messages);
  std::map<std::string, std::vector<std::vector<std::byte>>> got;
  std::vector<std::int64_t> clock;
  io::BagMessage m;
  while (bag->next(m)) {
    const auto& t = bag->summary().topics[m.topic];
    if (t.name == "/clock") {
      clock.push_back(static_cast<std::int64_t>(std::to_integer<std::uint32_t>(m.data[4]) | std::to_integer<std::uint32_t>(m.data[5]) << 8 |
                                                std::to_integer<std::uint32_t>(m.data[6]) << 16 | std::to_integer<std::uint32_t>(m.data[7]) << 24));
      continue;
    }
    got[t.name].emplace_back(m.data.begin(), m.data.end());
  }
  for (const auto& [topic, messages] : sent) {
    // On a loss, name the first message that is missing (the first, the last, or one inside).
    std::size_t first_missing = 0;
    while (first_missing < got[topic].size() && first_missing < messages.size() &&
           got[topic][first_missing] == messages[first_missing])
      ++first_missing;
    ASSERT_EQ(got[topic].size(), messages.size()) << topic << ": first missing or different: " << first_missing
                                                  << "\n" << record_log;
    for (std::size_t i = 0; i < messages.size(); ++i) EXPECT_TRUE(got[topic][i] == messages[i]) << topic << " " << i;
  }
  // /clock ran with the recording's seconds, at about 40 Hz over the 2 s.
  ASSERT_GE(clock.size(), 40u);
  EXPECT_EQ(clock.front(), 1'700'000'000);
  EXPECT_EQ(clock.back(), 1'700'000'001);
}

}  // namespace
}  // namespace ndtloc
