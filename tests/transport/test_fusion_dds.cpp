// robot_localization's acceptance test as it runs there: the Husky bag played with /clock into
// ekf_node (and ukf_node) with the test's parameter files and static transform, over DDS, in separate
// processes; the last /odometry/filtered must be within the test's tolerance of its final position.
#include <gtest/gtest.h>

#include <Eigen/Core>

#include <atomic>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <thread>

#include "dds_test_support.hpp"
#include "ndtloc/core/stamp.hpp"
#include "ndtloc/runtime/fusion_node.hpp"
#include "ndtloc/runtime/ros_parameters.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

std::string bin(const std::string& name) { return (std::filesystem::path(NDTLOC_CLI).parent_path() / name).string(); }
std::string env() { return "ROS_LOCALHOST_ONLY=1 ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " "; }

int start(const std::string& command, const std::string& log) {
  const std::string pid_file = log + ".pid";
  std::system((command + " >" + log + " 2>&1 & echo $! > " + pid_file).c_str());
  int pid = 0;
  std::ifstream(pid_file) >> pid;
  return pid;
}
void stop(int pid) {
  const std::string p = std::to_string(pid);
  std::system(("kill -INT " + p + "; while kill -0 " + p + " 2>/dev/null; do sleep 0.1; done").c_str());
}
std::string read(const std::string& path) {
  std::ifstream f(path);
  return {std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>()};
}

struct Case {
  const char* node;
  const char* params;
  Eigen::Vector3d final;
  double tolerance;
};

TEST(FusionOverDds, HuskyBagThroughTheFilterNodesEndsWithinTheTolerance) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto dir = data / "bags/ros1";
  testing::TempDir tmp;
  transport::Participant p(testing::loopback("fusion_test"));
  std::mutex mutex;
  std::optional<nav_msgs::msg::Odometry> last;
  std::atomic<int> received{0};
  auto reader = p.reader<nav_msgs::msg::Odometry>("/odometry/filtered", transport::Qos::system_default(),
                                                  [&](const nav_msgs::msg::Odometry& m, const auto&) {
                                                    std::lock_guard lock(mutex);
                                                    last = m;
                                                    ++received;
                                                  });
  // navsat_transform_node beside the EKF: the bag's /imu/data and /fix remapped to its /imu and
  // /gps/fix, the heading from the track (this IMU's yaw is not ENU).
  std::atomic<int> gps_fixes{0};
  auto gps_reader = p.reader<nav_msgs::msg::Odometry>("/odometry/gps", transport::Qos::system_default(),
                                                      [&](const nav_msgs::msg::Odometry&, const auto&) { ++gps_fixes; });
  {
    std::ofstream f(tmp.file("navsat.yaml"));
    f << "navsat_transform_node:\n  ros__parameters:\n    align_by_track: true\n    use_sim_time: true\n";
  }
  // The test launch's static transform base_link -> imu_link (x y z qx qy qz qw of roll -pi/2, yaw pi/2).
  const int tf_pid = start(env() + NDTLOC_CLI + " static-tf 0 -0.3 0.52 -0.5 -0.5 0.5 0.5 base_link imu_link",
                           tmp.file("static_tf.log"));
  for (const Case& c : {Case{"ekf_node", "robot_localization_test1_ekf.yaml", {-40.0454, -76.9988, -2.6974}, 1.0452},
                        Case{"ukf_node", "robot_localization_test1_ukf.yaml", {-39.7333, -76.9820, -2.4427}, 1.2910}}) {
    SCOPED_TRACE(c.node);
    {
      std::lock_guard lock(mutex);
      last.reset();
    }
    const std::string log = tmp.file(std::string(c.node) + ".log");
    const int node_pid = start(env() + bin(c.node) + " --ros-args --params-file " + (dir / c.params).string(), log);
    ASSERT_TRUE(reader.wait_for_writers(1, std::chrono::seconds(30))) << read(log);
    const bool with_navsat = std::string(c.node) == "ekf_node";
    const std::string navsat_log = tmp.file("navsat.log");
    const int navsat_pid = with_navsat ? start(env() + bin("navsat_transform_node") + " --ros-args --params-file " +
                                                   tmp.file("navsat.yaml") + " -r /imu:=/imu/data -r /gps/fix:=/fix",
                                               navsat_log)
                                       : 0;
    if (with_navsat) { ASSERT_TRUE(gps_reader.wait_for_writers(1, std::chrono::seconds(30))) << read(navsat_log); }
    // 395 s of recording at 10x (a sanitizer build beside another test keeps up; at 40x it lost half
    // the messages); play waits 8 s for its subscribers to be discovered first (2 s missed the first
    // 7 s of the drive once on a loaded machine, 5.6 m at the end).
    const auto played = testing::run_command(std::string(NDTLOC_CLI) + " bag play --clock --clock-hz 100 --rate 10 --wait 8 " +
                                             (dir / "robot_localization_test1.bag").string() +
                                             " --localhost --domain " + std::to_string(testing::test_domain_id()));
    ASSERT_EQ(played.status, 0) << played.out;
    // The filter publishes what it fused last within a period or two of the last message.
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    stop(node_pid);
    if (with_navsat) {
      stop(navsat_pid);
      // 989 fixes, the first ~77 before the fixes span 15 m of track.
      std::printf("navsat_transform_node: %d fixes on /odometry/gps\n%s", gps_fixes.load(), read(navsat_log).c_str());
      EXPECT_GT(gps_fixes.load(), 800) << read(navsat_log);
    }
    std::optional<nav_msgs::msg::Odometry> odom;
    {
      std::lock_guard lock(mutex);
      odom = last;
    }
    ASSERT_TRUE(odom) << read(log);
    const auto& q = odom->pose().pose().position();
    const double distance = (Eigen::Vector3d(q.x(), q.y(), q.z()) - c.final).norm();
    std::printf("%s over DDS: final (%.4f, %.4f, %.4f), %.3f m from the reference (tolerance %.4f)\n%s", c.node, q.x(),
                q.y(), q.z(), distance, c.tolerance, read(log).c_str());
    EXPECT_LT(distance, c.tolerance) << read(log);
    EXPECT_EQ(odom->header().frame_id(), "odom");
    EXPECT_EQ(odom->child_frame_id(), "base_link");
  }
  stop(tf_pid);
  EXPECT_GT(received.load(), 1000);
}

// The daemon's live fusion: a FusionNode whose NDT input is handed over in-process (not subscribed:
// a pose published on its topic does not reach it), which neither fuses nor publishes before its
// first set_pose, and calls on_output for each estimate it publishes.
TEST(FusionNodeInProcess, WaitsForItsFirstPoseThenFusesWhatItIsHanded) {
  testing::TempDir tmp;
  std::ofstream(tmp.file("ekf.yaml")) << "ekf:\n  ros__parameters:\n    frequency: 50.0\n    two_d_mode: true\n"
                                      << "    world_frame: map\n    publish_tf: false\n    pose0: /localized_pose\n"
                                      << "    smooth_lagged_data: true\n    history_length: 1.0\n"
                                      << "    pose0_config: [true, true, false, false, false, true, false, false, false,"
                                         " false, false, false, false, false, false]\n";
  transport::Participant p(testing::loopback("fusion_in_process"));
  runtime::FusionNodeOptions o;
  o.config = runtime::read_fusion_config(runtime::RosParameters(tmp.file("ekf.yaml"), "ekf"));
  o.node_name = "in_process";
  o.odometry_topic = "/odometry/in_process";
  o.in_process_topics = {"/localized_pose"};
  o.wait_for_set_pose = true;
  std::atomic<int> outputs{0};
  o.on_output = [&](const runtime::FusionOutput&) { ++outputs; };
  runtime::FusionNode node(p, o);
  const auto now = [] { return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count(); };
  const auto pose = [&](double x, double y) {
    io::msg::PoseWithCovarianceStamped m;
    m.header.stamp_ns = to_ns(now());
    m.header.frame_id = "map";
    m.pose.position = Eigen::Vector3d(x, y, 0);
    m.pose.covariance.fill(0);
    for (int i = 0; i < 6; ++i) m.pose.covariance[i * 7] = 0.01;
    return m;
  };
  // Over DDS on its topic: not subscribed.
  auto writer = p.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", transport::Qos::system_default());
  geometry_msgs::msg::PoseWithCovarianceStamped dds_pose;
  dds_pose.header().stamp(transport::to_time(to_ns(now())));
  dds_pose.header().frame_id("map");
  dds_pose.pose().pose().position().x(100);
  for (int i = 0; i < 5; ++i, std::this_thread::sleep_for(std::chrono::milliseconds(40))) writer.write(dds_pose);
  EXPECT_EQ(node.published(), 0u);
  EXPECT_FALSE(node.latest());
  node.set_pose(pose(5, 3));
  for (int k = 1; k <= 10; ++k) {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    node.add(0, pose(5 + 0.1 * k, 3));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const auto last = node.latest();
  ASSERT_TRUE(last);
  EXPECT_NEAR(last->state.x(fusion::kX), 6.0, 0.2);
  EXPECT_NEAR(last->state.x(fusion::kY), 3.0, 0.05);
  EXPECT_GT(node.published(), 10u);
  EXPECT_EQ(static_cast<std::uint64_t>(outputs.load()), node.published());
  EXPECT_NE(node.counts_text().find("pose0: used 10,"), std::string::npos) << node.counts_text();
}

}  // namespace
}  // namespace ndtloc
