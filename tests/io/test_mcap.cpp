// MCAP written and read back bit for bit (every compression, several chunks, messages written out of
// time order), files cut off at every record and bytes mutated at random, and the writer's files
// checked by Foxglove's own reader (@mcap/core, run by node when it is installed).
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>

#include <nlohmann/json.hpp>

#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/bag_convert.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

struct Written {
  std::uint16_t channel;
  std::int64_t log, publish;
  std::vector<std::byte> data;
};

std::vector<std::byte> read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return {reinterpret_cast<std::byte*>(c.data()), reinterpret_cast<std::byte*>(c.data()) + c.size()};
}
void write_file(const std::string& path, std::span<const std::byte> bytes) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

// Three topics of known types, their messages in a mildly shuffled time order.
std::vector<Written> write_sample(const std::string& path, io::McapWriterOptions options, std::size_t n = 600) {
  io::McapWriter w(path, options);
  const std::string qos = "- history: 1\n  depth: 10\n  reliability: 1\n  durability: 2\n";
  const auto imu = w.add_channel({"/imu", "sensor_msgs/msg/Imu", io::msg::ros2msg_definition(io::msg::Type::Imu), "ros2msg", "cdr", qos});
  const auto fix = w.add_channel({"/fix", "sensor_msgs/msg/NavSatFix", io::msg::ros2msg_definition(io::msg::Type::NavSatFix), "ros2msg", "cdr", ""});
  const auto raw = w.add_channel({"/raw", "", "", "", "x-bytes", ""});
  std::mt19937 rng(7);
  std::vector<Written> out;
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t t = 1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 10'000'000 + std::uniform_int_distribution<int>(-15'000'000, 15'000'000)(rng);
    Written m{static_cast<std::uint16_t>(i % 3), t, t + 1000, {}};
    if (m.channel == 0) {
      io::msg::Imu msg;
      msg.header = {t, "imu_link"};
      msg.angular_velocity = {0.1 * static_cast<double>(i), -0.2, 0.3};
      msg.linear_acceleration = {0, 9.81, 0};
      io::msg::encode(msg, io::MessageEncoding::Cdr, m.data);
    } else if (m.channel == 1) {
      io::msg::NavSatFix msg;
      msg.header = {t, "gps"};
      msg.latitude = 42 + 1e-6 * static_cast<double>(i);
      msg.longitude = -71;
      io::msg::encode(msg, io::MessageEncoding::Cdr, m.data);
    } else {
      m.data.resize(std::uniform_int_distribution<std::size_t>(0, 3000)(rng));
      for (auto& b : m.data) b = static_cast<std::byte>(rng());
    }
    w.write(m.channel == 0 ? imu : m.channel == 1 ? fix : raw, m.log, m.publish, m.data);
    out.push_back(std::move(m));
  }
  w.close();
  std::stable_sort(out.begin(), out.end(), [](const Written& a, const Written& b) { return a.log < b.log; });
  return out;
}

// Messages of a file in the order read; unexpected exceptions propagate.
std::vector<Written> read_back(const std::string& path, io::BagSummary* summary = nullptr) {
  const auto bag = io::open_bag(path);
  if (summary) *summary = bag->summary();
  std::vector<Written> out;
  io::BagMessage m;
  while (bag->next(m)) out.push_back({static_cast<std::uint16_t>(m.topic), m.log_time_ns, m.publish_time_ns, {m.data.begin(), m.data.end()}});
  return out;
}

class McapRoundTrip : public ::testing::TestWithParam<const char*> {};

TEST_P(McapRoundTrip, EveryMessageBackBitForBitInTimeOrder) {
  testing::TempDir dir;
  io::McapWriterOptions o;
  o.compression = GetParam();
  o.chunk_size = 16 << 10;  // many chunks, overlapping in time
  const auto written = write_sample(dir.file("a.mcap"), o);
  io::BagSummary s;
  const auto read = read_back(dir.file("a.mcap"), &s);
  EXPECT_TRUE(s.warnings.empty());
  EXPECT_EQ(s.storage, "mcap");
  EXPECT_EQ(s.messages, written.size());
  ASSERT_EQ(s.topics.size(), 3u);
  EXPECT_EQ(s.topics[0].name, "/imu");
  EXPECT_EQ(s.topics[0].type, "sensor_msgs/msg/Imu");
  EXPECT_EQ(s.topics[0].encoding, io::MessageEncoding::Cdr);
  EXPECT_NE(s.topics[0].offered_qos.find("reliability: 1"), std::string::npos);
  EXPECT_EQ(s.topics[0].definition, io::msg::ros2msg_definition(io::msg::Type::Imu));
  EXPECT_EQ(s.topics[2].type, "");
  EXPECT_EQ(s.start_ns, written.front().log);
  EXPECT_EQ(s.end_ns, written.back().log);
  ASSERT_EQ(read.size(), written.size());
  for (std::size_t i = 0; i < read.size(); ++i) {
    EXPECT_EQ(read[i].log, written[i].log) << i;
    EXPECT_EQ(read[i].publish, written[i].publish) << i;
    EXPECT_EQ(read[i].channel, written[i].channel) << i;
    EXPECT_TRUE(read[i].data == written[i].data) << i;
  }
  const auto imu = io::msg::decode_as<io::msg::Imu>(read[0].channel == 0 ? read[0].data : read[1].channel == 0 ? read[1].data : read[2].data, io::MessageEncoding::Cdr);
  EXPECT_EQ(imu.header.frame_id, "imu_link");
}

INSTANTIATE_TEST_SUITE_P(Compression, McapRoundTrip, ::testing::Values("zstd", "lz4", ""),
                         [](const auto& info) { return std::string(*info.param ? info.param : "none"); });

// A recording cut anywhere reads up to its last complete chunk, with a warning, or is refused with the
// byte offset; never more messages than were written, never others.
TEST(McapCut, ReadsToTheCutAtEveryLength) {
  testing::TempDir dir;
  io::McapWriterOptions o;
  o.chunk_size = 4 << 10;
  const auto written = write_sample(dir.file("a.mcap"), o, 150);
  const auto bytes = read_file(dir.file("a.mcap"));
  std::size_t read_some = 0, refused = 0;
  for (std::size_t cut = 0; cut < bytes.size(); cut += 37) {
    write_file(dir.file("cut.mcap"), std::span(bytes).first(cut));
    try {
      io::BagSummary s;
      const auto read = read_back(dir.file("cut.mcap"), &s);
      ASSERT_FALSE(s.warnings.empty()) << "cut at " << cut;
      EXPECT_TRUE(s.warnings[0].find("cut off at byte") != std::string::npos ||
                  s.warnings[0].find("without a footer") != std::string::npos) << s.warnings[0];
      ASSERT_LE(read.size(), written.size());
      // Every message read is one that was written, at its time.
      for (const auto& m : read)
        EXPECT_TRUE(std::any_of(written.begin(), written.end(), [&](const Written& w) { return w.log == m.log && w.data == m.data; }));
      read_some += !read.empty();
    } catch (const io::BagError& e) {
      EXPECT_NE(std::string(e.what()).find("byte"), std::string::npos) << e.what();
      ++refused;
    }
  }
  EXPECT_GT(read_some, 0u);
  EXPECT_GT(refused, 0u);  // shorter than the magic and header
}

// Bytes flipped anywhere: the file reads, or fails with a BagError naming an offset; decoding a
// message that got through fails with MessageError at worst.
void mutate_and_read(const std::vector<std::byte>& bytes, const std::string& path, std::size_t rounds, std::uint32_t seed) {
  std::mt19937 rng(seed);
  for (std::size_t round = 0; round < rounds; ++round) {
    auto copy = bytes;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < flips; ++k) copy[rng() % copy.size()] ^= static_cast<std::byte>(1 + rng() % 255);
    write_file(path, copy);
    try {
      const auto bag = io::open_bag(path);
      io::BagMessage m;
      while (bag->next(m)) {
        const io::BagTopic& t = bag->summary().topics.at(m.topic);
        try {
          switch (io::msg::type_of(t.type)) {
            case io::msg::Type::Imu: io::msg::decode_as<io::msg::Imu>(m.data, t.encoding); break;
            case io::msg::Type::NavSatFix: io::msg::decode_as<io::msg::NavSatFix>(m.data, t.encoding); break;
            case io::msg::Type::Odometry: io::msg::decode_as<io::msg::Odometry>(m.data, t.encoding); break;
            case io::msg::Type::VelodyneScan: io::msg::decode_as<io::msg::VelodyneScan>(m.data, t.encoding); break;
            default: break;
          }
        } catch (const io::msg::MessageError&) {
        }
      }
    } catch (const io::BagError& e) {
      ASSERT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  }
}

TEST(McapMutated, ReadsOrFailsWithTheOffset) {
  testing::TempDir dir;
  io::McapWriterOptions o;
  o.chunk_size = 4 << 10;
  write_sample(dir.file("a.mcap"), o, 120);
  mutate_and_read(read_file(dir.file("a.mcap")), dir.file("m.mcap"), 1500, 11);
  o.compression = "";
  write_sample(dir.file("b.mcap"), o, 120);
  mutate_and_read(read_file(dir.file("b.mcap")), dir.file("m.mcap"), 1500, 12);
}

// A chunk index whose offset and length wrap around 2^64 when added is refused, not followed.
TEST(McapMutated, ChunkIndexThatWrapsAroundIsRefused) {
  testing::TempDir dir;
  write_sample(dir.file("a.mcap"), {}, 30);
  auto bytes = read_file(dir.file("a.mcap"));
  const auto u64 = [&](std::size_t at) {
    std::uint64_t v;
    std::memcpy(&v, bytes.data() + at, 8);
    return v;
  };
  const std::size_t footer = bytes.size() - 8 - 29;
  std::size_t at = u64(footer + 9);  // summary_start
  while (static_cast<std::uint8_t>(bytes[at]) != 0x08) at += 9 + u64(at + 1);
  const std::uint64_t offset = ~std::uint64_t{0} - 15, length = 64;
  std::memcpy(bytes.data() + at + 9 + 16, &offset, 8);
  std::memcpy(bytes.data() + at + 9 + 24, &length, 8);
  std::memset(bytes.data() + footer + 25, 0, 4);  // summary_crc 0: not checked
  write_file(dir.file("b.mcap"), bytes);
  try {
    read_back(dir.file("b.mcap"));
    ADD_FAILURE() << "a wrapping chunk index was followed";
  } catch (const io::BagError& e) {
    EXPECT_NE(std::string(e.what()).find("ChunkIndex points outside the data section"), std::string::npos) << e.what();
  }
}

// The shared recordings, cut and mutated.
TEST(BagsMutated, SharedRecordingsReadOrFailWithTheFileAndOffset) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  testing::TempDir dir;
  for (const char* f : {"rosbag2/talker.mcap", "rosbag2/cdr_test_0.mcap", "rosbag2/only_topics.mcap", "rosbag2/talker.db3",
                        "rosbag2/nebula_vlp16/1673400471837873222_0.db3"}) {
    SCOPED_TRACE(f);
    const auto bytes = read_file((data / "bags" / f).string());
    const std::string ext = std::filesystem::path(f).extension().string();
    mutate_and_read(bytes, dir.file("m" + ext), 400, 21);
    for (std::size_t cut = 0; cut < bytes.size(); cut += bytes.size() / 97 + 1) {
      write_file(dir.file("c" + ext), std::span(bytes).first(cut));
      try {
        read_back(dir.file("c" + ext));
      } catch (const io::BagError& e) {
        EXPECT_NE(std::string(e.what()).find(dir.file("c" + ext)), std::string::npos) << e.what();
      }
    }
  }
}

// The real ROS 1 bag (bz2 chunks, 7.5 MB uncompressed), fewer copies: each read decompresses it all.
TEST(BagsMutated, HuskyRos1BagCutAndMutated) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  testing::TempDir dir;
  const auto bytes = read_file((data / "bags/ros1/robot_localization_test1.bag").string());
  mutate_and_read(bytes, dir.file("m.bag"), 20, 31);
  std::size_t warned = 0;
  for (std::size_t k = 1; k <= 20; ++k) {
    const std::size_t cut = bytes.size() * k / 21;
    write_file(dir.file("c.bag"), std::span(bytes).first(cut));
    try {
      const auto bag = io::open_bag(dir.file("c.bag"));
      io::BagMessage m;
      std::uint64_t n = 0;
      while (bag->next(m)) ++n;
      EXPECT_LT(n, 16806u);
      warned += !bag->summary().warnings.empty();
    } catch (const io::BagError& e) {
      EXPECT_NE(std::string(e.what()).find(dir.file("c.bag")), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(warned, 20u);  // the index is at the end: every cut reads by walking its chunks, and says so
}

// The ROS 1 bag converted: every count and stamp kept, every message the same values in CDR.
TEST(BagConvert, HuskyRos1BagToMcapKeepsEveryMessage) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  testing::TempDir dir;
  const std::string bag_path = (data / "bags/ros1/robot_localization_test1.bag").string();
  {
    const auto in = io::open_bag(bag_path);
    io::McapWriter out(dir.file("husky.mcap"));
    const auto report = io::convert_to_mcap(*in, out);
    out.close();
    EXPECT_EQ(report.written, 16806u);
    EXPECT_TRUE(report.skipped_topics.empty());
  }
  const auto ros1 = io::open_bag(bag_path);
  const auto mcap = io::open_bag(dir.file("husky.mcap"));
  ASSERT_EQ(mcap->summary().messages, ros1->summary().messages);
  EXPECT_EQ(mcap->summary().start_ns, ros1->summary().start_ns);
  EXPECT_EQ(mcap->summary().end_ns, ros1->summary().end_ns);
  for (const auto& t : ros1->summary().topics) {
    const int i = mcap->summary().topic_index(t.name);
    ASSERT_GE(i, 0);
    EXPECT_EQ(mcap->summary().topics[static_cast<std::size_t>(i)].count, t.count);
    EXPECT_EQ(mcap->summary().topics[static_cast<std::size_t>(i)].type, io::ros2_type_name(t.type));
  }
  io::BagMessage a, b;
  std::vector<std::byte> again;
  std::size_t n = 0;
  while (ros1->next(a)) {
    std::vector<std::byte> original(a.data.begin(), a.data.end());
    ASSERT_TRUE(mcap->next(b));
    ASSERT_EQ(a.log_time_ns, b.log_time_ns);
    const auto& ta = ros1->summary().topics[a.topic];
    ASSERT_EQ(ta.name, mcap->summary().topics[b.topic].name);
    // CDR back to ROS 1 gives the recorded bytes (but for the Header's seq, which ROS 2 has not).
    io::msg::transcode(io::msg::type_of(ta.type), b.data, io::MessageEncoding::Cdr, io::MessageEncoding::Ros1, again);
    ASSERT_EQ(again.size(), original.size());
    std::fill(original.begin(), original.begin() + 4, std::byte{0});
    ASSERT_TRUE(again == original) << ta.name << " message " << n;
    ++n;
  }
  EXPECT_FALSE(mcap->next(b));
}

// Foxglove's reader finds in our files what we wrote, with every CRC right, and decodes our CDR by our schemas.
TEST(McapIndependentReader, FoxgloveMcapCoreReadsOurFile) {
  const std::filesystem::path js = std::filesystem::path(NDTLOC_SOURCE_DIR) / "tests/js";
  if (testing::run_command("node --version").status != 0) GTEST_SKIP() << "node is not installed";
  if (!std::filesystem::exists(js / "node_modules/@mcap/core")) GTEST_SKIP() << "tests/js has no node_modules (scripts/install-deps.sh installs them)";
  testing::TempDir dir;
  io::McapWriterOptions o;
  o.chunk_size = 16 << 10;
  const auto written = write_sample(dir.file("a.mcap"), o);
  const auto r = testing::run_command("node " + (js / "mcap_check.mjs").string() + " " + dir.file("a.mcap") + " 2>&1");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["profile"], "ros2");
  EXPECT_EQ(j["messages"], written.size());
  EXPECT_EQ(j["streamed"], written.size());
  EXPECT_EQ(j["statistics"], written.size());
  EXPECT_TRUE(j["ordered"]);
  EXPECT_TRUE(j["footer"]);
  EXPECT_TRUE(j["done"]);
  EXPECT_EQ(j["byTopic"]["/imu"], 200);
  EXPECT_EQ(j["channels"][0]["schema"], "sensor_msgs/msg/Imu");
  EXPECT_TRUE(j["channels"][0]["qos"]);
  EXPECT_EQ(j["first"]["/imu"]["header"]["frame_id"], "imu_link");
  EXPECT_DOUBLE_EQ(j["first"]["/imu"]["linear_acceleration"]["y"].get<double>(), 9.81);
  EXPECT_EQ(j["first"]["/fix"]["header"]["frame_id"], "gps");
}

}  // namespace
}  // namespace ndtloc
