// Interoperability with an independent DDS implementation: a Cyclone DDS peer (its own
// idlc-generated types, as rmw_cyclonedds uses them) receives our pose, tf and a 100k-point cloud,
// and publishes a PointCloud2 that we receive and convert. This is what a ROS 2 node on
// rmw_cyclonedds sees of us.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <cstdio>
#include <thread>

#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "dds_test_support.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using namespace std::chrono_literals;
using testing::loopback;
using testing::cyclone_peer_command;
using transport::Qos;

TEST(CyclonePeer, ReceivesPoseTfAndALargeCloud) {
  transport::Participant us(loopback("ndt_scanmatcher"));
  auto pose_writer = us.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", Qos::system_default());
  auto tf_writer = us.writer<tf2_msgs::msg::TFMessage>("/tf", Qos::system_default());
  auto cloud_writer = us.writer<sensor_msgs::msg::PointCloud2>("/lidar_points", Qos::system_default());

  geometry_msgs::msg::PoseWithCovarianceStamped pose;
  pose.header().frame_id("map");
  pose.header().stamp(transport::to_time(1'700'000'000'250'000'000));
  Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
  p.translation() = Eigen::Vector3d(10, 20, 1);
  pose.pose().pose(transport::to_pose(p));
  pose.pose().covariance()[35] = 0.35;
  tf2_msgs::msg::TFMessage tf;
  tf.transforms().push_back(transport::to_transform_stamped(p, 1, "map", "base_link"));
  tf.transforms().push_back(transport::to_transform_stamped(p, 1, "base_link", "velodyne"));
  std_msgs::msg::Header h;
  h.frame_id("velodyne");
  const auto cloud = transport::to_point_cloud2(testing::make_xyzi_cloud(100'000, 9), h);
  std::uint64_t checksum = 0;
  for (std::uint8_t b : cloud.data()) checksum = checksum * 31 + b;

  FILE* peer = popen(cyclone_peer_command("listen", 20).c_str(), "r");
  ASSERT_NE(peer, nullptr);
  std::atomic<bool> stop{false};
  std::thread publisher([&] {
    while (!stop) {  // until the peer has heard everything (it joins at its own pace)
      pose_writer.write(pose), tf_writer.write(tf), cloud_writer.write(cloud);
      std::this_thread::sleep_for(100ms);
    }
  });
  std::string out;
  char line[512];
  while (std::fgets(line, sizeof line, peer)) out += line;
  const int status = pclose(peer);
  stop = true;
  publisher.join();
  EXPECT_EQ(status, 0) << out;
  EXPECT_NE(out.find("pose frame=map sec=1700000000 nanosec=250000000 x=10.000 y=20.000 z=1.000 qw=1.000000 "
                     "cov0=0.0000 cov35=0.3500"),
            std::string::npos)
      << out;
  EXPECT_NE(out.find("tf transforms=2 map->base_link base_link->velodyne"), std::string::npos) << out;
  EXPECT_NE(out.find("cloud frame=velodyne width=100000 height=1 fields=4 point_step=16 bytes=1600000 checksum=" +
                     std::to_string(checksum)),
            std::string::npos)
      << out;
}

TEST(CyclonePeer, PublishesACloudWeConvert) {
  transport::Participant us(loopback("listener"));
  std::mutex mutex;
  std::condition_variable cv;
  std::optional<sensor_msgs::msg::PointCloud2> got;
  auto reader = us.reader<sensor_msgs::msg::PointCloud2>(
      "/cyclone_points", Qos::system_default(), [&](const sensor_msgs::msg::PointCloud2& m, const auto&) {
        std::lock_guard lock(mutex);
        if (!got) got = m;
        cv.notify_all();
      });
  FILE* peer = popen(cyclone_peer_command("publish", 10).c_str(), "r");
  ASSERT_NE(peer, nullptr);
  {
    std::unique_lock lock(mutex);
    cv.wait_for(lock, 15s, [&] { return got.has_value(); });
  }
  EXPECT_EQ(pclose(peer), 0) << "the Cyclone peer never matched our reader";
  ASSERT_TRUE(got) << "nothing arrived from the Cyclone peer";
  EXPECT_EQ(got->header().frame_id(), "cyclone");
  EXPECT_EQ(got->header().stamp().sec(), 42);
  std::string error;
  const auto cloud = transport::to_point_cloud(*got, error);
  ASSERT_TRUE(cloud) << error;
  ASSERT_EQ(cloud->size(), 1000u);
  const auto x = cloud->column<float>("x"), y = cloud->column<float>("y"), z = cloud->column<float>("z");
  for (std::size_t i = 0; i < 1000; ++i) {
    EXPECT_EQ(x[i], float(i));
    EXPECT_EQ(y[i], float(i) * 0.5f);
    EXPECT_EQ(z[i], -1.0f);
  }
}

}  // namespace
}  // namespace ndtloc
