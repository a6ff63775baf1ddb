// Fast DDS on loopback: every message type through a writer and a reader, latched topics for late
// joiners, a 2-million-point cloud, a slow best-effort reader, and what the ROS 2 graph sees.
// Domain ids come from the process id, so that tests run in parallel do not hear each other.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <fstream>
#include <mutex>
#include <thread>

#include <fastdds/rtps/common/SerializedPayload.h>

#include "geometry_msgs/msg/PoseWithCovarianceStampedPubSubTypes.h"
#include "nav_msgs/msg/OdometryPubSubTypes.h"
#include "ndtloc/transport/cloud_subscriber.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "ndtloc/transport/static_transforms.hpp"
#include "ndtloc/transport/transform_listener.hpp"
#include "sensor_msgs/msg/ImuPubSubTypes.h"
#include "sensor_msgs/msg/NavSatFixPubSubTypes.h"
#include "sensor_msgs/msg/PointCloud2PubSubTypes.h"
#include "std_msgs/msg/StringPubSubTypes.h"
#include "dds_test_support.hpp"
#include "test_support.hpp"
#include "tf2_msgs/msg/TFMessagePubSubTypes.h"

namespace ndtloc {
namespace {

using namespace std::chrono_literals;
using testing::loopback;
using transport::Participant;
using transport::ParticipantOptions;
using transport::Qos;


// Collects what a reader receives; waits for a count.
template <class M>
struct Inbox {
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<M> messages;
  auto callback() {
    return [this](const M& m, const transport::ReceiveInfo&) {
      std::lock_guard lock(mutex);
      messages.push_back(m);
      cv.notify_all();
    };
  }
  bool wait(std::size_t n, std::chrono::milliseconds timeout = 10s) {
    std::unique_lock lock(mutex);
    return cv.wait_for(lock, timeout, [&] { return messages.size() >= n; });
  }
};

template <class PubSub, class M>
std::vector<std::uint8_t> bytes_of(const M& m) {
  PubSub type;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(type.getSerializedSizeProvider(const_cast<M*>(&m))());
  type.serialize(const_cast<M*>(&m), &payload);
  return {payload.data, payload.data + payload.length};
}

template <class PubSub, class M>
void round_trip(Participant& a, Participant& b, const std::string& topic, const M& sent) {
  Inbox<M> inbox;
  auto reader = b.reader<M>(topic, Qos::system_default(), inbox.callback());
  auto writer = a.writer<M>(topic, Qos::system_default());
  ASSERT_TRUE(writer.wait_for_readers(1, 10s)) << topic;
  ASSERT_TRUE(writer.write(sent));
  ASSERT_TRUE(inbox.wait(1)) << topic;
  EXPECT_EQ((bytes_of<PubSub>(inbox.messages[0])), (bytes_of<PubSub>(sent))) << topic;
}

sensor_msgs::msg::PointCloud2 cloud_message(std::size_t points) {
  std_msgs::msg::Header h;
  h.frame_id("velodyne");
  h.stamp(transport::to_time(1'700'000'000'500'000'000));
  return transport::to_point_cloud2(testing::make_xyzi_cloud(points, 3), h);
}

TEST(Dds, EveryMessageTypeRoundTrips) {
  Participant a(loopback("writer_node")), b(loopback("reader_node"));
  round_trip<sensor_msgs::msg::PointCloud2PubSubType>(a, b, "/lidar_points", cloud_message(1000));

  geometry_msgs::msg::PoseWithCovarianceStamped pose;
  pose.header().frame_id("map");
  pose.header().stamp(transport::to_time(123'456'789'012));
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(10, 20, 1);
  pose.pose().pose(transport::to_pose(p));
  for (int i = 0; i < 36; ++i) pose.pose().covariance()[i] = i * 0.01;
  round_trip<geometry_msgs::msg::PoseWithCovarianceStampedPubSubType>(a, b, "/localized_pose", pose);

  tf2_msgs::msg::TFMessage tf;
  tf.transforms().push_back(transport::to_transform_stamped(p, 5, "map", "base_link"));
  tf.transforms().push_back(transport::to_transform_stamped(p.inverse(), 6, "base_link", "velodyne"));
  round_trip<tf2_msgs::msg::TFMessagePubSubType>(a, b, "/tf", tf);

  nav_msgs::msg::Odometry odom;
  odom.header().frame_id("odom");
  odom.child_frame_id("base_link");
  odom.twist().twist().linear().x(3.0);
  round_trip<nav_msgs::msg::OdometryPubSubType>(a, b, "/odom", odom);

  sensor_msgs::msg::Imu imu;
  imu.linear_acceleration().z(9.81);
  imu.orientation().w(1.0);
  round_trip<sensor_msgs::msg::ImuPubSubType>(a, b, "/imu", imu);

  sensor_msgs::msg::NavSatFix fix;
  fix.latitude(48.1), fix.longitude(11.5), fix.altitude(520);
  fix.status().status(0), fix.status().service(1);
  round_trip<sensor_msgs::msg::NavSatFixPubSubType>(a, b, "/fix", fix);

  std_msgs::msg::String s;
  s.data("tracking");
  round_trip<std_msgs::msg::StringPubSubType>(a, b, "/status", s);
}

// Every type of messages.hpp works as a topic type (the nested ones included), under its ROS 2 name.
// Every reader and writer is kept until all 33 pairs have met: Fast DDS 2.9 can crash (a null read
// in EDP::pairing_remote_writer_with_local_reader_after_security, seen once under ASan in CI) when a
// local reader is deleted while the discovery thread pairs a newly discovered writer with the
// participant's readers. Deleting each pair before the next topic's writer appeared invited that.
struct KeptEndpoints {
  std::vector<std::shared_ptr<void>> writers, readers, inboxes;
  ~KeptEndpoints() {  // writers first, so that no sample arrives at a reader whose inbox is gone
    writers.clear();
    readers.clear();
    inboxes.clear();
  }
};

template <class M>
void arrives(Participant& a, Participant& b, const std::string& topic, KeptEndpoints& kept) {
  auto inbox = std::make_shared<Inbox<M>>();
  auto reader = b.reader<M>(topic, Qos::system_default(), inbox->callback());
  auto writer = a.writer<M>(topic, Qos::system_default());
  kept.inboxes.push_back(inbox);
  kept.readers.push_back(std::make_shared<decltype(reader)>(reader));
  kept.writers.push_back(std::make_shared<decltype(writer)>(writer));
  ASSERT_TRUE(writer.wait_for_readers(1, 10s)) << topic;
  ASSERT_TRUE(writer.write(M{}));
  EXPECT_TRUE(inbox->wait(1)) << topic;
}

TEST(Dds, EveryTypeIsATopicType) {
  Participant a(loopback("all_writer")), b(loopback("all_reader"));
  KeptEndpoints kept;
  int n = 0;
#define NDTLOC_ARRIVES(T, ros) arrives<T>(a, b, "/all_types_" + std::to_string(n++), kept);
  NDTLOC_TOPIC_MESSAGES(NDTLOC_ARRIVES)
#undef NDTLOC_ARRIVES
  EXPECT_EQ(n, 34);
}

// UDP only (no shared memory: containers without a shared IPC namespace) and shared memory only.
TEST(Dds, TransportModes) {
  for (const auto mode : {transport::TransportMode::Udp, transport::TransportMode::SharedMemory}) {
    auto oa = loopback("mode_writer"), ob = loopback("mode_reader");
    oa.transport = ob.transport = mode;
    if (mode == transport::TransportMode::SharedMemory) oa.localhost_only = ob.localhost_only = false;
    Participant a(oa), b(ob);
    round_trip<sensor_msgs::msg::PointCloud2PubSubType>(a, b, "/mode_cloud", cloud_message(50'000));
  }
}

// A Fast DDS XML profiles file: loaded, its participant profile used; errors name the file or profile.
TEST(Dds, ProfilesFile) {
  testing::TempDir dir;
  const std::string xml = dir.file("profiles.xml");
  std::ofstream(xml) << R"(<?xml version="1.0" encoding="UTF-8" ?>
<profiles xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <participant profile_name="ndtloc_test_profile">
    <rtps><name>from_xml</name></rtps>
  </participant>
</profiles>
)";
  auto o = loopback("profiled");
  o.profiles_file = xml;
  o.profile = "ndtloc_test_profile";
  Participant a(o), b(loopback("plain"));
  round_trip<std_msgs::msg::StringPubSubType>(a, b, "/profiled", std_msgs::msg::String{});
  o.profile = "no_such_profile";
  try {
    Participant p(o);
    ADD_FAILURE() << "an unknown profile must fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_profile"), std::string::npos) << e.what();
  }
  o.profiles_file = dir.file("missing.xml");
  o.profile.clear();
  try {
    Participant p(o);
    ADD_FAILURE() << "a missing profiles file must fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("missing.xml"), std::string::npos) << e.what();
  }
}

TEST(Dds, LatchedTopicReachesALateSubscriber) {
  Participant a(loopback("map_loader"));
  auto writer = a.writer<sensor_msgs::msg::PointCloud2>("/map", Qos::latched());
  ASSERT_TRUE(writer.write(cloud_message(5000)));
  std::this_thread::sleep_for(200ms);
  Participant b(loopback("late_viewer"));
  Inbox<sensor_msgs::msg::PointCloud2> inbox;
  auto reader = b.reader<sensor_msgs::msg::PointCloud2>("/map", Qos::latched(), inbox.callback());
  ASSERT_TRUE(inbox.wait(1));
  EXPECT_EQ(inbox.messages[0].width(), 5000u);
  // A volatile reader is served by the transient-local writer too (ROS 2 compatibility rules).
  Inbox<sensor_msgs::msg::PointCloud2> live;
  auto volatile_reader = b.reader<sensor_msgs::msg::PointCloud2>("/map", Qos::system_default(), live.callback());
  ASSERT_TRUE(volatile_reader.wait_for_writers(1, 10s));
}

// A robot_state_publisher's /tf_static (sent before we joined) and a wheel-odometry node's /tf,
// looked up through the listener at a time between two odometry samples.
TEST(Dds, TransformListenerHearsStaticAndMovingFrames) {
  Participant graph(loopback("robot_state_publisher"));
  transport::StaticTransformBroadcaster statics(graph);
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(1.2, 0, 1.8);
  ASSERT_TRUE(statics.send(transport::to_transform_stamped(mount, 0, "base_link", "velodyne")));
  auto tf_writer = graph.writer<tf2_msgs::msg::TFMessage>("/tf", Qos::tf());
  Participant us(loopback("ndtloc"));
  transport::TransformListener listener(us);
  std::string error;
  const auto static_mount = listener.wait_for("base_link", "velodyne", 0, 10s, &error);
  ASSERT_TRUE(static_mount) << error;
  EXPECT_TRUE(static_mount->isApprox(mount));
  ASSERT_TRUE(tf_writer.wait_for_readers(1, 10s));
  for (int k = 0; k < 2; ++k) {
    Eigen::Isometry3d odom = Eigen::Isometry3d::Identity();
    odom.translation().x() = 10.0 * k;
    tf2_msgs::msg::TFMessage m;
    m.transforms().push_back(transport::to_transform_stamped(odom, 1'000'000'000LL * (100 + k), "odom", "base_link"));
    // A bad one in the same message: refused and counted, the rest stands.
    m.transforms().push_back(transport::to_transform_stamped(odom, 0, "velodyne", "odom"));
    ASSERT_TRUE(tf_writer.write(m));
  }
  const auto between = listener.wait_for("odom", "velodyne", 100.25, 10s, &error);
  ASSERT_TRUE(between) << error;
  EXPECT_NEAR(between->translation().x(), 2.5 + 1.2, 1e-9);
  EXPECT_NEAR(between->translation().z(), 1.8, 1e-9);
  EXPECT_FALSE(listener.lookup("odom", "velodyne", 102, &error));
  EXPECT_EQ(error, "extrapolation into the future: odom -> base_link is known until 101.000000, asked for 102.000000");
  EXPECT_EQ(listener.rejected(), 2u);
  EXPECT_EQ(listener.last_rejection(), "velodyne -> odom would close a loop (odom is an ancestor of velodyne)");
}

TEST(Dds, TwoMillionPointCloudArrivesIntact) {
  Participant a(loopback("big_writer")), b(loopback("big_reader"));
  const auto sent = cloud_message(2'000'000);  // 32 MB of data
  Inbox<sensor_msgs::msg::PointCloud2> inbox;
  auto reader = b.reader<sensor_msgs::msg::PointCloud2>("/big_cloud", Qos::system_default(), inbox.callback());
  auto writer = a.writer<sensor_msgs::msg::PointCloud2>("/big_cloud", Qos::system_default());
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  ASSERT_TRUE(writer.write(sent));
  ASSERT_TRUE(inbox.wait(1, 60s));
  const auto& got = inbox.messages[0];
  ASSERT_EQ(got.data().size(), sent.data().size());
  EXPECT_TRUE(got.data() == sent.data());
  std::string error;
  const auto cloud = transport::to_point_cloud(got, error);
  ASSERT_TRUE(cloud) << error;
  EXPECT_EQ(cloud->size(), 2'000'000u);
}

// LiDAR-sized clouds (1.1 MB: 18 fragments) best effort at 10 Hz, as a driver publishes them, reach a
// reader on the same host whole: over shared memory and over UDP alone. With Fast DDS' defaults (a
// 512 KB segment, ~208 KB socket buffers) the same run delivered ~72 % (12 % over UDP).
TEST(Dds, LargeBestEffortCloudsArriveAtTenHertz) {
  for (const auto mode : {transport::TransportMode::Default, transport::TransportMode::Udp}) {
    SCOPED_TRACE(mode == transport::TransportMode::Udp ? "udp" : "default");
    auto wo = loopback("cloud_writer"), ro = loopback("cloud_reader");
    wo.transport = ro.transport = mode;
    Participant a(wo), b(ro);
    std::atomic<int> received{0};
    auto reader = b.reader<sensor_msgs::msg::PointCloud2>(
        "/lidar_points", Qos::sensor_data(),
        [&](const sensor_msgs::msg::PointCloud2& m, const transport::ReceiveInfo&) { received += m.data().size() == 70000 * 16; });
    auto writer = a.writer<sensor_msgs::msg::PointCloud2>("/lidar_points", Qos::sensor_data());
    ASSERT_TRUE(writer.wait_for_readers(1, 10s));
    auto m = cloud_message(70000);
    ASSERT_EQ(m.data().size(), 70000u * 16);
    for (int i = 0; i < 20; ++i) {
      writer.write(m);
      std::this_thread::sleep_for(100ms);
    }
    std::this_thread::sleep_for(500ms);
    std::printf("%d of 20 clouds of 1.1 MB\n", received.load());
    EXPECT_GE(received.load(), 18);  // 90 %: the first may go before the reader has matched
  }
}

// A best-effort writer never waits for a reader that cannot keep up: the writes return at once and
// the reader simply misses samples. Shown by counts, not by time: the reader's callback is held shut
// until the writer has written everything, so a writer that waited for the reader would never finish.
TEST(Dds, SlowBestEffortReaderNeverBlocksTheWriter) {
  Participant a(loopback("fast_writer")), b(loopback("slow_reader"));
  std::mutex gate_mutex;
  std::condition_variable gate_cv;
  bool gate_open = false;
  std::atomic<int> entered{0}, received{0};
  auto reader = b.reader<sensor_msgs::msg::PointCloud2>(
      "/lidar_points", Qos::sensor_data(), [&](const sensor_msgs::msg::PointCloud2&, const transport::ReceiveInfo&) {
        ++entered;
        std::unique_lock lock(gate_mutex);
        gate_cv.wait(lock, [&] { return gate_open; });
        ++received;
      });
  auto open_gate = [&] {
    std::lock_guard lock(gate_mutex);
    gate_open = true;
    gate_cv.notify_all();
  };
  auto writer = a.writer<sensor_msgs::msg::PointCloud2>("/lidar_points", Qos::sensor_data());
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  const auto m = cloud_message(20000);
  // Only a guard against hanging the suite if the writer does wait: it opens the gate and the test fails.
  std::atomic<bool> writes_done{false}, guard_opened{false};
  std::thread guard([&] {
    for (int i = 0; i < 1200 && !writes_done; ++i) std::this_thread::sleep_for(50ms);
    if (!writes_done) guard_opened = true, open_gate();
  });
  int written = 0;
  for (; written < 100; ++written)
    if (!writer.write(m)) break;
  writes_done = true;
  guard.join();
  EXPECT_EQ(written, 100);
  EXPECT_FALSE(guard_opened) << "the writer waited for a reader stuck in its callback";
  // While the writer wrote, the reader was held in (at most) its first callback and finished none.
  EXPECT_LE(entered.load(), 1);
  EXPECT_EQ(received.load(), 0);
  open_gate();
  // The reader then gets samples (a burst of fragmented clouds may all be lost: trickle a few more),
  // but not all of them: best effort kept no backlog for it.
  for (int i = 0; i < 50 && received.load() == 0; ++i, ++written) {
    writer.write(m);
    std::this_thread::sleep_for(100ms);
  }
  EXPECT_GT(received.load(), 0);
  EXPECT_LT(received.load(), written);
}

// What `ros2 node list` and `ros2 topic list` read: ros_discovery_info names our node and its
// endpoints' gids; discovery sees our topics under their ROS 2 type names.
TEST(Dds, TheRosGraphSeesNodeAndTopics) {
  Participant node(loopback("ndt_scanmatcher"));
  auto pose_writer = node.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", Qos::system_default());
  auto cloud_reader = node.reader<sensor_msgs::msg::PointCloud2>(
      "/downsampled_pointcloud", Qos::sensor_data(), [](const auto&, const auto&) {});
  Participant observer(loopback("observer"));
  Inbox<rmw_dds_common::msg::ParticipantEntitiesInfo> inbox;
  auto info_reader = observer.reader<rmw_dds_common::msg::ParticipantEntitiesInfo>("dds:ros_discovery_info",
                                                                                  Qos::latched(), inbox.callback());
  const auto gid = node.gid();
  bool seen = false;
  for (int tries = 0; tries < 200 && !seen; ++tries) {
    inbox.wait(inbox.messages.size() + 1, 200ms);
    std::lock_guard lock(inbox.mutex);
    for (const auto& m : inbox.messages)
      if (std::equal(gid.begin(), gid.end(), m.gid().data().begin()) && !m.node_entities_info_seq().empty()) {
        const auto& n = m.node_entities_info_seq()[0];
        seen = n.node_name() == "ndt_scanmatcher" && n.node_namespace() == "/" && n.writer_gid_seq().size() == 1 &&
               n.reader_gid_seq().size() == 1;
      }
  }
  EXPECT_TRUE(seen);
  bool topics = false;
  for (int tries = 0; tries < 400 && !topics; ++tries) {
    std::this_thread::sleep_for(50ms);
    bool pose = false, cloud = false;
    for (const auto& t : observer.topics()) {
      pose |= t.topic == "rt/localized_pose" && t.type == "geometry_msgs::msg::dds_::PoseWithCovarianceStamped_" && t.writers == 1;
      cloud |= t.topic == "rt/downsampled_pointcloud" && t.type == "sensor_msgs::msg::dds_::PointCloud2_" && t.readers == 1;
    }
    topics = pose && cloud;
  }
  EXPECT_TRUE(topics);
}

// A message whose sizes do not add up is counted with its reason and skipped; the next one arrives.
TEST(Dds, MalformedCloudsAreCountedAndTheSubscriberKeepsGoing) {
  Participant a(loopback("driver")), b(loopback("voxel_filter"));
  std::mutex mutex;
  std::condition_variable cv;
  std::vector<std::size_t> sizes;
  transport::CloudSubscriber sub(b, "/lidar_points", Qos::system_default(), [&](PointCloud&& c, const auto& header) {
    std::lock_guard lock(mutex);
    EXPECT_EQ(header.frame_id(), "velodyne");
    sizes.push_back(c.size());
    cv.notify_all();
  });
  auto writer = a.writer<sensor_msgs::msg::PointCloud2>("/lidar_points", Qos::system_default());
  ASSERT_TRUE(writer.wait_for_readers(1, 10s));
  auto short_data = cloud_message(100);
  short_data.data().resize(short_data.data().size() / 2);
  auto bad_type = cloud_message(100);
  bad_type.fields()[1].datatype(42);
  ASSERT_TRUE(writer.write(short_data));
  ASSERT_TRUE(writer.write(bad_type));
  ASSERT_TRUE(writer.write(cloud_message(300)));
  std::unique_lock lock(mutex);
  ASSERT_TRUE(cv.wait_for(lock, 10s, [&] { return !sizes.empty(); }));
  EXPECT_EQ(sizes, std::vector<std::size_t>{300});
  EXPECT_EQ(sub.received(), 3u);
  EXPECT_EQ(sub.rejected(), 2u);
  EXPECT_NE(sub.last_error().find("unknown datatype 42"), std::string::npos) << sub.last_error();
}

TEST(Dds, EnvironmentSettingsAndErrors) {
  setenv("ROS_DOMAIN_ID", "42", 1);
  setenv("ROS_LOCALHOST_ONLY", "1", 1);
  auto o = ParticipantOptions::from_environment("n");
  EXPECT_EQ(o.domain_id, 42);
  EXPECT_TRUE(o.localhost_only);
  setenv("ROS_DOMAIN_ID", "forty", 1);
  EXPECT_THROW(ParticipantOptions::from_environment("n"), std::invalid_argument);
  unsetenv("ROS_DOMAIN_ID");
  unsetenv("ROS_LOCALHOST_ONLY");
  EXPECT_EQ(ParticipantOptions::from_environment("n").socket_buffer_bytes, 4u << 20);
  setenv("NDTLOC_DDS_SHM_SEGMENT", "1048576", 1);
  EXPECT_EQ(ParticipantOptions::from_environment("n").shm_segment_bytes, 1u << 20);
  setenv("NDTLOC_DDS_SOCKET_BUFFER", "4MB", 1);
  EXPECT_THROW(ParticipantOptions::from_environment("n"), std::invalid_argument);
  unsetenv("NDTLOC_DDS_SHM_SEGMENT");
  unsetenv("NDTLOC_DDS_SOCKET_BUFFER");
  // More than any kernel allows: said, with what to set; one byte, or shared memory only: nothing.
  auto greedy = loopback("n");
  greedy.socket_buffer_bytes = 0xffffffffu;
  const std::string warning = transport::socket_buffer_warning(greedy);
  EXPECT_NE(warning.find("net.core.rmem_max is "), std::string::npos) << warning;
  EXPECT_NE(warning.find("sudo sysctl -w net.core.rmem_max=4294967295 net.core.wmem_max=4294967295"), std::string::npos)
      << warning;
  greedy.transport = transport::TransportMode::SharedMemory;
  EXPECT_EQ(transport::socket_buffer_warning(greedy), "");
  greedy.transport = transport::TransportMode::Default;
  greedy.socket_buffer_bytes = 1;
  EXPECT_EQ(transport::socket_buffer_warning(greedy), "");
  EXPECT_FALSE(ParticipantOptions::from_environment("n").localhost_only);
  auto bad = loopback("n");
  bad.security_enclave = "/nonexistent/enclave";
  try {
    Participant p(bad);
    ADD_FAILURE() << "a missing enclave must fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("identity_ca.cert.pem"), std::string::npos) << e.what();
  }
  Participant p(loopback("typed"));
  auto w = p.writer<std_msgs::msg::String>("/status", Qos::system_default());
  EXPECT_THROW(p.writer<sensor_msgs::msg::PointCloud2>("/status", Qos::system_default()), std::invalid_argument);
  EXPECT_THROW(p.writer<std_msgs::msg::String>("/bad topic", Qos::system_default()), std::invalid_argument);
}

}  // namespace
}  // namespace ndtloc
