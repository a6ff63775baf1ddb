// `ndtloc topic ...` and `ndtloc static-tf` against participants of the test, on loopback.
#include <gtest/gtest.h>

#include <future>
#include <map>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/runtime/matcher_session.hpp"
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
using transport::Qos;

std::string cli(const std::string& args) {
  return std::string(NDTLOC_CLI) + " " + args + " --localhost --domain " + std::to_string(testing::test_domain_id());
}


TEST(TopicCli, PubPcdPublishesTheFileLatched) {
  const std::string pcd = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/scan.pcd";
  auto pub = std::async(std::launch::async, [&] { return testing::run_command(cli("topic pub-pcd /map " + pcd + " --latched --duration 6")); });
  std::this_thread::sleep_for(1500ms);  // published before we join: latched delivery
  transport::Participant us(loopback("viewer"));
  std::promise<sensor_msgs::msg::PointCloud2> got;
  std::once_flag once;
  auto reader = us.reader<sensor_msgs::msg::PointCloud2>("/map", Qos::latched(), [&](const auto& m, const auto&) {
    std::call_once(once, [&] { got.set_value(m); });
  });
  auto f = got.get_future();
  ASSERT_EQ(f.wait_for(10s), std::future_status::ready);
  const auto m = f.get();
  EXPECT_EQ(m.header().frame_id(), "map");
  std::string error;
  const auto cloud = transport::to_point_cloud(m, error);
  ASSERT_TRUE(cloud) << error;
  const PointCloud file = io::read_pcd(pcd);
  ASSERT_EQ(cloud->size(), file.size());
  ASSERT_EQ(cloud->fields(), file.fields());
  for (std::size_t i = 0; i < file.fields().size(); ++i) {
    const auto a = file.column_bytes(i), b = cloud->column_bytes(i);
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size()));
  }
  const auto r = pub.get();
  EXPECT_EQ(r.status, 0) << r.out;
}

// The matcher's status as a person reads it with `ndtloc topic echo /diagnostics`: a session tracking
// the town block at 10 Hz says OK with Autoware's keys and its monitors'.
TEST(TopicCli, EchoShowsTheMatchersDiagnostics) {
  transport::Participant us(loopback("ndt_scanmatcher"));
  const std::vector<Eigen::Vector3f> map = finite_points(testing::make_town_block_cloud());
  const std::vector<Eigen::Vector3f> scan = finite_points(testing::make_town_block_scan());
  runtime::SessionOptions o;
  o.localizer.filter.leaf = Eigen::Vector3d::Constant(1.0);
  o.localizer.min_nvtl = 1.0;  // this generated block scores 1.27 at 1 m voxels
  o.localizer.background_search = false;
  o.deadline_ms = 1e4;  // the level is judged here, not the machine's speed (a sanitizer build's matches)
  const auto at = testing::demo_scan_pose();
  o.initial_pose = Vector6d();
  *o.initial_pose << at[0], at[1], at[2], at[3], at[4], at[5];
  runtime::MatcherSession session(o, &us, "ndtloc: ndt_scan_matcher", "test");
  session.build_map(map);
  std::atomic<bool> stop{false};
  std::thread matcher([&] {
    for (int k = 0; !stop; ++k) {
      const double t = 1000 + 0.1 * k;
      session.process(static_cast<std::uint64_t>(k), t - 0.1, t, scan, {}, runtime::MatcherSession::Clock::now());
      std::this_thread::sleep_for(100ms);
    }
  });
  const auto echo = testing::run_command(cli("topic echo /diagnostics --count 3 --json --timeout 20"));
  stop = true;
  matcher.join();
  ASSERT_EQ(echo.status, 0) << echo.out;
  // One JSON document a line; the last one.
  std::string last;
  std::istringstream lines(echo.out);
  for (std::string line; std::getline(lines, line);)
    if (!line.empty() && line[0] == '{') last = line;
  const auto j = nlohmann::json::parse(last);
  ASSERT_EQ(j["status"].size(), 1u) << last;
  const auto& status = j["status"][0];
  EXPECT_EQ(status["name"], "ndtloc: ndt_scan_matcher");
  EXPECT_EQ(status["level"], 0) << status.dump();
  EXPECT_EQ(status["message"], "tracking");
  std::map<std::string, std::string> values;
  for (const auto& kv : status["values"]) values[kv["key"]] = kv["value"];
  EXPECT_EQ(values["state"], "tracking");
  EXPECT_EQ(values["error_ellipse"], "OK");
  EXPECT_EQ(values["pose_instability"], "OK");
  EXPECT_EQ(values["instability_chi_square"], "nan");  // no wheels: nothing to compare with
  EXPECT_EQ(values["skipping_publish_num"], "0");
  EXPECT_LT(std::stod(values["error_ellipse_long_m"]), 0.3);
  for (const char* key : {"execution_time_ms", "iterations", "oscillation_count", "nvtl", "transform_probability",
                          "sensor_delay_ms", "distance_since_map_update_m", "error_ellipse_lateral_m"})
    EXPECT_TRUE(values.count(key)) << key;
}

TEST(TopicCli, EchoJsonListAndHz) {
  transport::Participant us(loopback("localizer"));
  auto writer = us.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/localized_pose", Qos::system_default());
  geometry_msgs::msg::PoseWithCovarianceStamped pose;
  pose.header().frame_id("map");
  pose.header().stamp(transport::to_time(12'000'000'345));
  pose.pose().pose().position().x(4.5);
  pose.pose().pose().orientation().w(1);
  pose.pose().covariance()[0] = 0.01;
  std::atomic<bool> stop{false};
  // 20 Hz on a schedule; what it achieves on this machine (a loaded one may fall short) is what
  // `topic hz` must report.
  double published_hz = 0;
  std::thread publisher([&] {
    const auto start = std::chrono::steady_clock::now();
    int sent = 0;
    while (!stop) {
      writer.write(pose);
      ++sent;
      std::this_thread::sleep_until(start + sent * 50ms);
    }
    published_hz = (sent - 1) / std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  });
  const auto echo = testing::run_command(cli("topic echo /localized_pose --count 1 --json --timeout 10"));
  // Discovery takes what it takes on a loaded machine: a listing that has not yet seen the writer is
  // asked again (a bounded number of times), not failed.
  auto lists_pose = [](const std::string& out) {
    try {
      for (const auto& t : nlohmann::json::parse(out))
        if (t["topic"] == "/localized_pose" && t["type"] == "geometry_msgs/msg/PoseWithCovarianceStamped" &&
            t["publishers"] == 1)
          return true;
    } catch (const nlohmann::json::exception&) {
    }
    return false;
  };
  auto list = testing::run_command(cli("topic list --json --wait 1.5"));
  for (int attempt = 1; attempt < 8 && list.status == 0 && !lists_pose(list.out); ++attempt)
    list = testing::run_command(cli("topic list --json --wait 1.5"));
  const auto hz = testing::run_command(cli("topic hz /localized_pose --duration 3 --json"));
  stop = true;
  publisher.join();

  ASSERT_EQ(echo.status, 0) << echo.out;
  const auto j = nlohmann::json::parse(echo.out);
  EXPECT_EQ(j["header"]["frame_id"], "map");
  EXPECT_EQ(j["header"]["stamp"]["sec"], 12);
  EXPECT_EQ(j["header"]["stamp"]["nanosec"], 345);
  EXPECT_EQ(j["pose"]["pose"]["position"]["x"], 4.5);
  EXPECT_EQ(j["pose"]["covariance"][0], 0.01);
  EXPECT_EQ(j["pose"]["covariance"].size(), 36u);
  // Field order as in the .msg file.
  EXPECT_LT(echo.out.find("\"header\""), echo.out.find("\"pose\""));

  ASSERT_EQ(list.status, 0) << list.out;
  EXPECT_TRUE(lists_pose(list.out)) << list.out;

  ASSERT_EQ(hz.status, 0) << hz.out;
  const auto h = nlohmann::json::parse(hz.out);
  EXPECT_NEAR(h["rate_hz"].get<double>(), published_hz, 0.2 * published_hz) << hz.out;
  EXPECT_GT(h["messages"].get<int>(), 10) << hz.out;
  EXPECT_GT(h["bandwidth_bytes_per_s"].get<double>(), 0.0);
}

TEST(TopicCli, StaticTfAndErrors) {
  auto tf = std::async(std::launch::async, [&] {
    return testing::run_command(cli("static-tf 1 2 3 0 0 0.7071068 0.7071068 base_link velodyne --duration 5"));
  });
  transport::Participant us(loopback("tf_listener"));
  std::promise<tf2_msgs::msg::TFMessage> got;
  std::once_flag once;
  auto reader = us.reader<tf2_msgs::msg::TFMessage>("/tf_static", Qos::tf_static(), [&](const auto& m, const auto&) {
    std::call_once(once, [&] { got.set_value(m); });
  });
  auto f = got.get_future();
  ASSERT_EQ(f.wait_for(10s), std::future_status::ready);
  const auto m = f.get();
  ASSERT_EQ(m.transforms().size(), 1u);
  const auto& t = m.transforms()[0];
  EXPECT_EQ(t.header().frame_id(), "base_link");
  EXPECT_EQ(t.child_frame_id(), "velodyne");
  EXPECT_EQ(t.transform().translation().z(), 3.0);
  EXPECT_NEAR(t.transform().rotation().z(), std::sqrt(0.5), 1e-6);
  EXPECT_EQ(tf.get().status, 0);

  const auto bad_number = testing::run_command(cli("static-tf 1 2 x 0 0 0 1 a b"));
  EXPECT_NE(bad_number.status, 0);
  EXPECT_NE(bad_number.out.find("'x' is not a number"), std::string::npos) << bad_number.out;
  const auto nobody = testing::run_command(cli("topic echo /nobody_publishes --wait 0.5"));
  EXPECT_NE(nobody.status, 0);
  EXPECT_NE(nobody.out.find("no publisher of /nobody_publishes"), std::string::npos) << nobody.out;
  const auto bad_topic = testing::run_command(cli("topic echo '/bad topic' --type std_msgs/msg/String"));
  EXPECT_NE(bad_topic.status, 0);
  EXPECT_NE(bad_topic.out.find("not a ROS name"), std::string::npos) << bad_topic.out;
}

}  // namespace
}  // namespace ndtloc
