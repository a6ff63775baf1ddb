// The localization_monitor node beside a localizer that is not ours: the test publishes a straight
// drive's poses (10 Hz, 1 cm covariance) and its wheels' /odom (50 Hz, 10 m/s); half a metre jumped
// across the road that the wheels did not make is an ERROR at the first pose after it, the poses
// before it OK.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <thread>

#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"
#include "dds_test_support.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using namespace std::chrono_literals;

TEST(LocalizationMonitorNode, AJumpTheWheelsDidNotMakeIsAnErrorAtOnce) {
  testing::TempDir dir;
  const std::string params = dir.file("monitor.param.yaml");
  std::ofstream(params) << "localization_monitor:\n  ros__parameters:\n    odometry_topic: /odom\n";
  const std::string bin = std::filesystem::path(NDTLOC_CLI).parent_path().string() + "/";
  const std::string log = dir.file("monitor.log"), pid_file = dir.file("monitor.pid");
  std::system(("ROS_LOCALHOST_ONLY=1 ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " " + bin +
               "localization_monitor --params-file " + params + " >" + log + " 2>&1 & echo $! > " + pid_file).c_str());
  int pid = 0;
  std::ifstream(pid_file) >> pid;
  ASSERT_GT(pid, 0);

  transport::Participant us(testing::loopback("localizer"));
  auto poses = us.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", transport::Qos::system_default());
  auto odometry = us.writer<nav_msgs::msg::Odometry>("/odom", transport::Qos::system_default());
  std::mutex mutex;
  std::map<std::int64_t, int> levels;  // by the pose's stamp
  auto reader = us.reader<diagnostic_msgs::msg::DiagnosticArray>(
      "/diagnostics", transport::Qos::system_default(),
      [&](const diagnostic_msgs::msg::DiagnosticArray& m, const transport::ReceiveInfo&) {
        std::lock_guard lock(mutex);
        for (const auto& s : m.status())
          if (s.name() == "ndtloc: localization_monitor") levels[transport::to_nanoseconds(m.header().stamp())] = s.level();
      });
  for (int i = 0; i < 100 && (poses.matched() == 0 || odometry.matched() == 0 || reader.matched() == 0); ++i)
    std::this_thread::sleep_for(100ms);
  ASSERT_GT(poses.matched(), 0u);

  const double t0 = 1000;
  const int jump = 30;
  geometry_msgs::msg::PoseWithCovarianceStamped pose;
  pose.header().frame_id("map");
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity() * 1e-4;
  pose.pose().covariance(transport::to_covariance(covariance));
  nav_msgs::msg::Odometry wheels;
  wheels.header().frame_id("odom");
  wheels.child_frame_id("base_link");
  wheels.twist().twist().linear().x(10.0);
  for (int k = 0; k < 50; ++k) {
    const double t = t0 + 0.1 * k;
    for (int j = 0; j < 5; ++j) {  // the wheels' samples up to a little past the pose
      wheels.header().stamp(transport::to_time(static_cast<std::int64_t>((t + 0.02 * (j + 1)) * 1e9)));
      odometry.write(wheels);
    }
    Eigen::Isometry3d p = Eigen::Isometry3d::Identity();
    p.translation() = Eigen::Vector3d(10 * (t - t0), k >= jump ? 0.5 : 0.0, 0);
    pose.header().stamp(transport::to_time(static_cast<std::int64_t>(t * 1e9)));
    pose.pose().pose(transport::to_pose(p));
    poses.write(pose);
    std::this_thread::sleep_for(20ms);
  }
  for (int i = 0; i < 50; ++i) {
    {
      std::lock_guard lock(mutex);
      if (levels.size() >= 50) break;
    }
    std::this_thread::sleep_for(100ms);
  }
  std::system(("kill -INT " + std::to_string(pid) + "; while kill -0 " + std::to_string(pid) + " 2>/dev/null; do sleep 0.1; done").c_str());
  std::ifstream in(log);
  const std::string said((std::istreambuf_iterator<char>(in)), {});
  std::lock_guard lock(mutex);
  ASSERT_GE(levels.size(), 45u) << said;
  // The status of the pose at t0 + 0.1 k (its stamp through seconds and back: within a microsecond).
  const auto level_at = [&](int k) {
    const auto ns = static_cast<std::int64_t>((t0 + 0.1 * k) * 1e9);
    const auto l = levels.lower_bound(ns - 1000);
    return l != levels.end() && l->first <= ns + 1000 ? l : levels.end();
  };
  int ok_before = 0;
  for (int k = 0; k < jump; ++k)
    if (const auto l = level_at(k); l != levels.end()) {
      EXPECT_EQ(l->second, 0) << k << "\n" << said;
      ++ok_before;
    }
  EXPECT_GE(ok_before, 25);
  const auto at_jump = level_at(jump);
  ASSERT_NE(at_jump, levels.end()) << said;
  EXPECT_EQ(at_jump->second, 2) << said;
  EXPECT_NE(said.find("localization_monitor: "), std::string::npos);
  std::cout << said;
}

}  // namespace
}  // namespace ndtloc
