// The ROS 2 graph as Humble and as Jazzy read it: type hashes (RIHS01) equal to those the ROS 2
// Jazzy packages carry, ros_discovery_info byte for byte in both gid layouts, the hash in each
// endpoint's USER_DATA on the wire, and an independent reader (Cyclone DDS, with rmw_dds_common's
// Jazzy layout of its own) decoding our node.
#include <gtest/gtest.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <thread>
#include <vector>

#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/names.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/ros_graph.hpp"
#include "dds_test_support.hpp"

namespace ndtloc {
namespace {

using namespace std::chrono_literals;
using testing::loopback;
using transport::Guid;
using transport::Qos;
using transport::RosDistro;

// The type hashes the ROS 2 Jazzy packages were generated with (their *__description.c and
// rmw_dds_common's): ours are computed from idl/ at configure time and must be these.
TEST(RosGraph, TypeHashesAreThoseOfRos2Jazzy) {
  const std::vector<std::pair<const char*, const char*>> jazzy{
      {"builtin_interfaces/msg/Time", "RIHS01_b106235e25a4c5ed35098aa0a61a3ee9c9b18d197f398b0e4206cea9acf9c197"},
      {"std_msgs/msg/Header", "RIHS01_f49fb3ae2cf070f793645ff749683ac6b06203e41c891e17701b1cb597ce6a01"},
      {"std_msgs/msg/String", "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18"},
      {"geometry_msgs/msg/Point", "RIHS01_6963084842a9b04494d6b2941d11444708d892da2f4b09843b9c43f42a7f6881"},
      {"geometry_msgs/msg/Quaternion", "RIHS01_8a765f66778c8ff7c8ab94afcc590a2ed5325a1d9a076ffff38fbce36f458684"},
      {"geometry_msgs/msg/PoseWithCovarianceStamped",
       "RIHS01_26432f9803e43727d3c8f668d1fdb3c630f548af631e2f4e31382371bfea3b6e"},
      {"sensor_msgs/msg/PointField", "RIHS01_5c6a4750728c2bcfbbf7037225b20b02d4429634732146b742dee1726637ef01"},
      {"sensor_msgs/msg/PointCloud2", "RIHS01_9198cabf7da3796ae6fe19c4cb3bdd3525492988c70522628af5daa124bae2b5"},
      {"sensor_msgs/msg/Imu", "RIHS01_7d9a00ff131080897a5ec7e26e315954b8eae3353c3f995c55faf71574000b5b"},
      {"sensor_msgs/msg/NavSatFix", "RIHS01_62223ab3fe210a15976021da7afddc9e200dc9ec75231c1b6a557fc598a65404"},
      {"sensor_msgs/msg/NavSatStatus", "RIHS01_d1ed3befa628e09571bd273b888ba1c1fd187c9a5e0006b385d7e5e9095a3204"},
      {"sensor_msgs/msg/LaserScan", "RIHS01_64c191398013af96509d518dac71d5164f9382553fce5c1f8cca5be7924bd828"},
      {"tf2_msgs/msg/TFMessage", "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087"},
      {"nav_msgs/msg/Odometry", "RIHS01_3cc97dc7fb7502f8714462c526d369e35b603cfc34d946e3f2eda2766dfec6e0"},
      {"diagnostic_msgs/msg/DiagnosticArray", "RIHS01_5a8a36efb05fb25070fa0fb3810290c0e6cd4862b54a8fb975a1ee8dc55a333e"},
      {"rosgraph_msgs/msg/Clock", "RIHS01_692f7a66e93a3c83e71765d033b60349ba68023a8c689a79e48078bcb5c58564"},
      {"rmw_dds_common/msg/Gid", "RIHS01_ab6f21cfbb0a6dbb837161e1110c2051a2850ed9f9c53944d7115d9bcebedf71"},
      {"rmw_dds_common/msg/NodeEntitiesInfo", "RIHS01_8ffef65ee2d088c63b1e8fcd31e800ba9fc8dbe0ee15ca60d1676de5218087a7"},
      {"rmw_dds_common/msg/ParticipantEntitiesInfo",
       "RIHS01_91a0593bacdcc50ea9bdcf849a938b128412cc1ea821245c663bcd26f83c295e"},
  };
  for (const auto& [type, hash] : jazzy) EXPECT_EQ(transport::ros_type_hash(type), hash) << type;
  // Every type a topic may carry has one; an unknown type has none.
#define NDTLOC_HAS_HASH(T, ros) EXPECT_EQ(transport::ros_type_hash(ros).size(), 7u + 64u) << ros;
  NDTLOC_TOPIC_MESSAGES(NDTLOC_HAS_HASH)
#undef NDTLOC_HAS_HASH
  EXPECT_EQ(transport::ros_type_hash("sensor_msgs/msg/LaserScanX"), "");
}

TEST(RosGraph, DistributionsByName) {
  EXPECT_EQ(transport::ros_distro_from_name("humble"), RosDistro::Humble);
  EXPECT_EQ(transport::ros_distro_from_name("galactic"), RosDistro::Humble);
  for (const char* d : {"iron", "jazzy", "kilted", "rolling"}) EXPECT_EQ(transport::ros_distro_from_name(d), RosDistro::Jazzy);
  try {
    transport::ros_distro_from_name("noetic");
    ADD_FAILURE() << "a ROS 1 distribution taken";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("ROS_DISTRO='noetic'"), std::string::npos) << e.what();
  }
  setenv("ROS_DISTRO", "humble", 1);
  EXPECT_EQ(transport::ParticipantOptions::from_environment("n").ros_distro, RosDistro::Humble);
  unsetenv("ROS_DISTRO");
  EXPECT_EQ(transport::ParticipantOptions::from_environment("n").ros_distro, RosDistro::Jazzy);  // the newest LTS
}

TEST(RosGraph, UserDataCarriesTheTypeHashFromIronOn) {
  EXPECT_EQ(transport::endpoint_user_data("sensor_msgs/msg/PointCloud2", RosDistro::Jazzy),
            "typehash=RIHS01_9198cabf7da3796ae6fe19c4cb3bdd3525492988c70522628af5daa124bae2b5;");
  EXPECT_EQ(transport::endpoint_user_data("sensor_msgs/msg/PointCloud2", RosDistro::Humble), "");
  // A service's topics carry the service type's hash (tested on std_srvs/srv/SetBool against
  // Jazzy's by TypeHashes.AServiceHashesAsRos2JazzysDoes).
  const std::string service = "typehash=" + std::string(transport::ros_type_hash("autoware_map_msgs/srv/GetPartialPointCloudMap")) + ";";
  EXPECT_EQ(service.size(), 9u + 7 + 64 + 1);
  EXPECT_EQ(transport::endpoint_user_data("autoware_map_msgs/srv/GetPartialPointCloudMap_Request", RosDistro::Jazzy), service);
  EXPECT_EQ(transport::endpoint_user_data("autoware_map_msgs/srv/GetPartialPointCloudMap_Response", RosDistro::Jazzy), service);
  const std::string hash = "RIHS01_" + std::string(64, 'a');
  EXPECT_EQ(transport::type_hash_of_user_data("typehash=" + hash + ";"), hash);
  EXPECT_EQ(transport::type_hash_of_user_data("k=v;typehash=" + hash + ";x=y;"), hash);
  EXPECT_EQ(transport::type_hash_of_user_data("typehash=" + hash), hash);
  EXPECT_EQ(transport::type_hash_of_user_data("enclave=/;"), "");
  EXPECT_EQ(transport::type_hash_of_user_data("mytypehash=" + hash + ";"), "");
  EXPECT_EQ(transport::type_hash_of_user_data("typehash=RIHS01_abc;"), "");
  EXPECT_EQ(transport::type_hash_of_user_data("typehash=RIHS02_" + std::string(64, 'a') + ";"), "");
  EXPECT_EQ(transport::type_hash_of_user_data("typehash=RIHS01_" + std::string(64, 'G') + ";"), "");
}

Guid guid(std::uint8_t first) {
  Guid g{};
  for (std::size_t i = 0; i < g.size(); ++i) g[i] = static_cast<std::uint8_t>(first + i);
  return g;
}

// The CDR of rmw_dds_common/msg/ParticipantEntitiesInfo laid out by hand from its definition:
// gid (char[24] in Humble, char[16] from Iron on), sequence<NodeEntitiesInfo> (uint32 count), each
// with two bounded strings (uint32 length counting the NUL, the characters, NUL; aligned to 4) and
// two sequence<Gid>.
std::vector<std::uint8_t> expected_discovery_info(std::size_t gid_bytes) {
  std::vector<std::uint8_t> b{0x00, 0x01, 0x00, 0x00};  // CDR, little endian
  const auto gid = [&](std::uint8_t first) {
    const Guid g = guid(first);
    b.insert(b.end(), g.begin(), g.end());
    b.insert(b.end(), gid_bytes - 16, 0);
  };
  const auto u32 = [&](std::uint32_t v) {
    while ((b.size() - 4) % 4) b.push_back(0);
    for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(v >> (8 * i)));
  };
  const auto text = [&](const std::string& s) {
    u32(static_cast<std::uint32_t>(s.size() + 1));
    b.insert(b.end(), s.begin(), s.end());
    b.push_back(0);
  };
  gid(0x10);
  u32(1);
  text("/ns");
  text("ndt_scanmatcher");
  u32(1);
  gid(0x20);
  u32(2);
  gid(0x30);
  gid(0x40);
  return b;
}

TEST(RosGraph, DiscoveryInfoByteForByteInBothLayouts) {
  transport::NodeEntities node;
  node.node_namespace = "/ns", node.node_name = "ndt_scanmatcher";
  node.readers = {guid(0x20)};
  node.writers = {guid(0x30), guid(0x40)};
  const auto bytes = [&](RosDistro d) {
    const auto cdr = transport::participant_entities_cdr(guid(0x10), {node}, d);
    std::vector<std::uint8_t> out;
    for (std::byte x : cdr) out.push_back(static_cast<std::uint8_t>(x));
    return out;
  };
  EXPECT_EQ(bytes(RosDistro::Humble), expected_discovery_info(24));
  EXPECT_EQ(bytes(RosDistro::Jazzy), expected_discovery_info(16));
  EXPECT_EQ(bytes(RosDistro::Jazzy).size(), 4u + 16 + 4 + 8 + 20 + 4 + 16 + 4 + 32);

  // And as the fastddsgen code of idl/rmw_dds_common (Jazzy's layout) encodes and decodes it.
  rmw_dds_common::msg::ParticipantEntitiesInfo m;
  std::array<std::uint8_t, 16> g{};
  const auto gid16 = [&](std::uint8_t first) {
    rmw_dds_common::msg::Gid out;
    const Guid x = guid(first);
    std::copy(x.begin(), x.end(), g.begin());
    out.data(g);
    return out;
  };
  m.gid(gid16(0x10));
  rmw_dds_common::msg::NodeEntitiesInfo n;
  n.node_namespace("/ns"), n.node_name("ndt_scanmatcher");
  n.reader_gid_seq().push_back(gid16(0x20));
  n.writer_gid_seq() = {gid16(0x30), gid16(0x40)};
  m.node_entities_info_seq().push_back(n);
  std::vector<std::byte> generated;
  transport::to_cdr(m, generated);
  const auto ours = transport::participant_entities_cdr(guid(0x10), {node}, RosDistro::Jazzy);
  EXPECT_EQ(generated, ours);
  rmw_dds_common::msg::ParticipantEntitiesInfo back;
  ASSERT_TRUE(transport::from_cdr(ours, back));
  EXPECT_EQ(back, m);

  node.node_name = std::string(257, 'n');
  EXPECT_THROW(transport::participant_entities_cdr(guid(0x10), {node}, RosDistro::Jazzy), std::invalid_argument);
}

// What another participant's discovery sees of a Jazzy node and of a Humble one.
TEST(RosGraph, EndpointsSayTheirTypeHashOnTheWire) {
  auto jazzy_options = loopback("jazzy_node");
  auto humble_options = loopback("humble_node");
  humble_options.ros_distro = RosDistro::Humble;
  transport::Participant jazzy(jazzy_options), humble(humble_options), observer(loopback("observer"));
  auto pose = jazzy.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", Qos::system_default());
  auto clouds = jazzy.reader<sensor_msgs::msg::PointCloud2>("/downsampled_pointcloud", Qos::sensor_data(),
                                                            [](const auto&, const auto&) {});
  auto old_pose = humble.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/humble_pose", Qos::system_default());
  EXPECT_EQ(jazzy.gid().size(), 16u);
  EXPECT_EQ(humble.gid().size(), 24u);
  std::string pose_hash, cloud_hash, info_hash, humble_hash = "none seen";
  for (int tries = 0; tries < 200; ++tries) {
    for (const auto& t : observer.topics()) {
      if (t.topic == "rt/localized_pose") pose_hash = t.type_hash;
      if (t.topic == "rt/downsampled_pointcloud") cloud_hash = t.type_hash;
      if (t.topic == "ros_discovery_info" && !t.type_hash.empty()) info_hash = t.type_hash;
      if (t.topic == "rt/humble_pose") humble_hash = t.type_hash;
    }
    if (!pose_hash.empty() && !cloud_hash.empty() && !info_hash.empty() && humble_hash != "none seen") break;
    std::this_thread::sleep_for(50ms);
  }
  EXPECT_EQ(pose_hash, transport::ros_type_hash("geometry_msgs/msg/PoseWithCovarianceStamped"));
  EXPECT_EQ(cloud_hash, transport::ros_type_hash("sensor_msgs/msg/PointCloud2"));
  EXPECT_EQ(info_hash, transport::ros_type_hash("rmw_dds_common/msg/ParticipantEntitiesInfo"));
  EXPECT_EQ(humble_hash, "");  // Humble's graph has no type hashes
  // Humble's ros_discovery_info is no generated type: reading it typed there is refused, not misread.
  EXPECT_THROW(humble.reader<rmw_dds_common::msg::ParticipantEntitiesInfo>("dds:ros_discovery_info", Qos::latched(),
                                                                          [](const auto&, const auto&) {}),
               std::invalid_argument);
}

// An independent reader: Cyclone DDS with its own IDL of rmw_dds_common's Jazzy layout decodes our
// ros_discovery_info (node name, 16-byte gid, endpoint counts) and reads our writers' USER_DATA.
TEST(RosGraph, ACycloneJazzyGraphReadsOurNode) {
  transport::Participant us(loopback("ndt_scanmatcher"));
  auto pose = us.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", Qos::system_default());
  auto tf = us.writer<tf2_msgs::msg::TFMessage>("/tf", Qos::system_default());
  auto clouds = us.reader<sensor_msgs::msg::PointCloud2>("/downsampled_pointcloud", Qos::sensor_data(),
                                                         [](const auto&, const auto&) {});
  FILE* peer = popen(testing::cyclone_peer_command("graph", 6).c_str(), "r");
  ASSERT_NE(peer, nullptr);
  std::string out;
  char line[4096];
  while (std::fgets(line, sizeof line, peer)) out += line;
  EXPECT_EQ(pclose(peer), 0);
  std::string gid_hex;
  for (std::uint8_t b : us.gid()) {
    char h[3];
    std::snprintf(h, sizeof h, "%02x", b);
    gid_hex += h;
  }
  EXPECT_NE(out.find("node / ndt_scanmatcher gid=" + gid_hex + " readers=1 writers=2"), std::string::npos) << out;
  EXPECT_NE(out.find("writer rt/localized_pose geometry_msgs::msg::dds_::PoseWithCovarianceStamped_ typehash=" +
                     std::string(transport::ros_type_hash("geometry_msgs/msg/PoseWithCovarianceStamped")) + ";"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("writer rt/tf tf2_msgs::msg::dds_::TFMessage_ typehash=" +
                     std::string(transport::ros_type_hash("tf2_msgs/msg/TFMessage")) + ";"),
            std::string::npos)
      << out;
}

}  // namespace
}  // namespace ndtloc
