// The shared recordings, read as ros2 bag info / rosbag info report them: counts per topic, types,
// durations and stamps, messages in time order, and the sensor messages decoded.
#include <gtest/gtest.h>

#include <cmath>
#include <map>

#include "ndtloc/io/bag.hpp"
#include "ndtloc/io/pcap.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

struct TopicFact {
  const char* name;
  const char* type;
  std::uint64_t count;
};

// Reads every message: in time order, each topic's count as the summary says.
void read_all_in_order(io::BagReader& bag) {
  std::vector<std::uint64_t> counts(bag.summary().topics.size());
  io::BagMessage m;
  std::int64_t last = std::numeric_limits<std::int64_t>::min();
  std::uint64_t n = 0;
  while (bag.next(m)) {
    EXPECT_GE(m.log_time_ns, last);
    last = m.log_time_ns;
    ASSERT_LT(m.topic, counts.size());
    ++counts[m.topic];
    ++n;
  }
  EXPECT_EQ(n, bag.summary().messages);
  for (std::size_t i = 0; i < counts.size(); ++i) EXPECT_EQ(counts[i], bag.summary().topics[i].count) << bag.summary().topics[i].name;
}

void expect_topics(const io::BagSummary& s, const std::vector<TopicFact>& facts) {
  ASSERT_EQ(s.topics.size(), facts.size());
  for (const auto& f : facts) {
    const int i = s.topic_index(f.name);
    ASSERT_GE(i, 0) << f.name;
    EXPECT_EQ(s.topics[static_cast<std::size_t>(i)].type, f.type);
    EXPECT_EQ(s.topics[static_cast<std::size_t>(i)].count, f.count) << f.name;
  }
}

TEST(BagReal, TalkerMcapAndSqliteAgree) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  for (const char* file : {"talker.mcap", "talker.db3"}) {
    SCOPED_TRACE(file);
    const auto bag = io::open_bag((data / "bags/rosbag2" / file).string());
    const auto& s = bag->summary();
    EXPECT_EQ(s.storage, std::string(file).ends_with("mcap") ? "mcap" : "sqlite3");
    EXPECT_EQ(s.messages, 20u);
    EXPECT_EQ(s.start_ns, 1585866235112411371);
    EXPECT_NEAR(s.duration_s(), 4.531, 0.0005);
    EXPECT_TRUE(s.warnings.empty());
    expect_topics(s, {{"/topic", "std_msgs/msg/String", 10}, {"/rosout", "rcl_interfaces/msg/Log", 10},
                      {"/parameter_events", "rcl_interfaces/msg/ParameterEvent", 0}});
    read_all_in_order(*bag);
  }
}

TEST(BagReal, RosbagTestMcapsReadToTheirSummaries) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  for (const char* file : {"cdr_test_0.mcap", "only_topics.mcap"}) {
    SCOPED_TRACE(file);
    const auto bag = io::open_bag((data / "bags/rosbag2" / file).string());
    EXPECT_EQ(bag->summary().messages, 7u);
    read_all_in_order(*bag);
  }
}

TEST(BagReal, HuskyRos1BagFactsAndMessages) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto bag = io::open_bag((data / "bags/ros1/robot_localization_test1.bag").string());
  const auto& s = bag->summary();
  EXPECT_EQ(s.storage, "ros1");
  expect_topics(s, {{"/imu/data", "sensor_msgs/Imu", 11865},
                    {"/husky_velocity_controller/odom", "nav_msgs/Odometry", 3952},
                    {"/fix", "sensor_msgs/NavSatFix", 989}});
  EXPECT_NEAR(s.start_ns * 1e-9, 1432235498.025, 0.0005);
  EXPECT_NEAR(s.end_ns * 1e-9, 1432235893.332, 0.0005);
  EXPECT_NEAR(s.duration_s(), 395.3, 0.05);
  EXPECT_EQ(s.topics[static_cast<std::size_t>(s.topic_index("/imu/data"))].md5sum, "6a62c6daae103f4ff57a132d6f95cec2");

  std::map<std::string, std::uint64_t> counts;
  io::BagMessage m;
  bool first_fix = true;
  double gravity_y = 0;
  std::int64_t last = 0;
  while (bag->next(m)) {
    ASSERT_GE(m.log_time_ns, last);
    last = m.log_time_ns;
    const io::BagTopic& t = s.topics[m.topic];
    ++counts[t.name];
    switch (io::msg::type_of(t.type)) {
      case io::msg::Type::Imu: {
        const auto imu = io::msg::decode_as<io::msg::Imu>(m.data, t.encoding);
        EXPECT_EQ(imu.header.frame_id, "imu_link");
        gravity_y += imu.linear_acceleration.y();
        break;
      }
      case io::msg::Type::Odometry: {
        const auto odom = io::msg::decode_as<io::msg::Odometry>(m.data, t.encoding);
        EXPECT_EQ(odom.header.frame_id, "odom");
        EXPECT_EQ(odom.child_frame_id, "base_link");
        break;
      }
      case io::msg::Type::NavSatFix: {
        const auto fix = io::msg::decode_as<io::msg::NavSatFix>(m.data, t.encoding);
        if (first_fix) {
          EXPECT_NEAR(fix.latitude, 42.3758120, 5e-8);
          EXPECT_NEAR(fix.longitude, -71.1473947, 5e-8);
          EXPECT_NEAR(fix.altitude, 7.300, 5e-4);
          EXPECT_EQ(fix.status, 1);
          EXPECT_DOUBLE_EQ(fix.position_covariance[0], 0.81);
          EXPECT_EQ(fix.header.frame_id, "/gps");
          first_fix = false;
        }
        break;
      }
      default: ADD_FAILURE() << "unexpected type " << t.type;
    }
  }
  EXPECT_EQ(counts["/imu/data"], 11865u);
  EXPECT_EQ(counts["/fix"], 989u);
  EXPECT_GT(gravity_y / 11865, 9.0);  // gravity on +y: the IMU is mounted rotated
}

TEST(BagReal, TopicFilterReadsOnlyThoseTopics) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto bag = io::open_bag((data / "bags/ros1/robot_localization_test1.bag").string());
  bag->set_topic_filter({"/fix"});
  io::BagMessage m;
  std::uint64_t n = 0;
  while (bag->next(m)) {
    EXPECT_EQ(bag->summary().topics[m.topic].name, "/fix");
    ++n;
  }
  EXPECT_EQ(n, 989u);
}

// nebula's VLP-16 recording holds, packet for packet, the payloads of the capture behind expected.pcd.
TEST(BagReal, NebulaVelodyneScansAreTheCapturesPackets) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto bag = io::open_bag((data / "bags/rosbag2/nebula_vlp16").string());
  const auto& s = bag->summary();
  EXPECT_EQ(s.storage, "sqlite3");
  expect_topics(s, {{"/velodyne_packets", "velodyne_msgs/msg/VelodyneScan", 4}});
  EXPECT_NEAR(s.duration_s(), 0.300, 0.0005);
  EXPECT_EQ(s.end_ns, 1673400472138016708);  // the stamp expected.pcd is named after

  io::PcapReader pcap((data / "velodyne/nebula/vlp16/packets.pcap").string());
  std::vector<std::vector<std::byte>> captured;
  std::vector<std::int64_t> stamps;
  io::UdpDatagram d;
  while (pcap.next(d)) {
    captured.emplace_back(d.payload.begin(), d.payload.end());
    stamps.push_back(d.stamp_ns);
  }
  std::size_t packet = 0;
  io::BagMessage m;
  while (bag->next(m)) {
    const auto scan = io::msg::decode_as<io::msg::VelodyneScan>(m.data, s.topics[m.topic].encoding);
    for (const auto& p : scan.packets) {
      ASSERT_LT(packet, captured.size());
      EXPECT_TRUE(std::equal(p.data.begin(), p.data.end(), captured[packet].begin(), captured[packet].end())) << "packet " << packet;
      EXPECT_EQ(p.stamp_ns / 1000, stamps[packet] / 1000) << "packet " << packet;  // pcap keeps microseconds
      ++packet;
    }
  }
  EXPECT_EQ(packet, captured.size());
}

}  // namespace
}  // namespace ndtloc
