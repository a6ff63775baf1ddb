// End to end: a simulated 60 s VLP-32C drive through the demo town, replayed through `ndtloc run`
// (native driver, deskew, NDT, DDS on a test domain), against its ground truth. Slow (a simulation and
// full replays): labelled so, and left out of the sanitizer run.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "ndtloc/core/pose.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

std::string cli(const std::string& args) { return std::string(NDTLOC_CLI) + " " + args; }

class DaemonEndToEnd : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new testing::TempDir;
    const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
    auto r = testing::run_command(cli("sim map --world " + demo + "world.yaml --spacing 0.2 --out " + dir_->file("map.pcd")));
    ASSERT_EQ(r.status, 0) << r.out;
    r = testing::run_command(cli("sim drive --world " + demo + "world.yaml --route " + demo +
                                 "route.yaml --sensor vlp32c --duration 60 --out " + dir_->file("drive")));
    ASSERT_EQ(r.status, 0) << r.out;
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  // The demo configuration with this test's files; `extra` appended (YAML).
  static std::string config(const std::string& name, const std::string& initial_pose, bool odometry = true) {
    const std::string path = dir_->file(name + ".yaml");
    std::ofstream f(path);
    f << "map: {pcd: map.pcd, resolution: 1.0}\n"
      << "source: {type: pcap, pcap: drive/packets.pcap, speed: 0}\n"
      << "frames: {extrinsics: drive/extrinsics.yaml}\n"
      << "ground_truth: drive/ground_truth.tum\n"
      << "initial_pose: " << initial_pose << "\n"
      << (odometry ? "odometry: {csv: drive/odom.csv}\n" : "")
      << "filter: {leaf: 1.0, min_range: 2.0, max_range: 80}\n"
      << "ndt: {threads: 2}\n"
      << "output: {trajectory: " << name << ".tum, report_json: " << name << ".json}\n";
    return path;
  }
  static nlohmann::json run(const std::string& config_path) {
    const auto r = testing::run_command("ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " " +
                                        cli("run --quiet --config " + config_path));
    EXPECT_EQ(r.status, 0) << r.out;
    std::ifstream f(std::filesystem::path(config_path).replace_extension(".json"));
    return nlohmann::json::parse(f);
  }
  static testing::TempDir* dir_;
};
testing::TempDir* DaemonEndToEnd::dir_ = nullptr;

TEST_F(DaemonEndToEnd, LocalizesTheDemoDrive) {
  const auto j = run(config("good", "ground_truth"));
  EXPECT_EQ(j["processed"], 600);
  EXPECT_EQ(j["dropped"], 0);  // as fast as possible: the replay waits, nothing is lost
  EXPECT_EQ(j["matched"], 600);
  EXPECT_LE(j["ate_rmse"].get<double>(), 0.05);
  EXPECT_LE(j["yaw_rmse_deg"].get<double>(), 0.2);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_GE(j["tracking"].get<int>(), 590);  // a few turn onsets score under min_nvtl and count as lost
  std::cout << j.dump(2) << "\n";
}

// A start 2 m and 10 degrees off: the multi-start search finds the pose, or the daemon says lost;
// no scan is ever published as tracking with a wrong pose.
TEST_F(DaemonEndToEnd, WrongInitialPoseIsRecoveredNeverReportedAsGood) {
  const Trajectory truth = io::read_tum(dir_->file("drive/ground_truth.tum"));
  Vector6d p = vector_from_pose(truth.poses.front().pose);
  const double c = std::cos(p[5]), s = std::sin(p[5]);
  p[0] += 2 * c - 0 * s, p[1] += 2 * s;  // 2 m ahead ...
  p[5] += 10 * M_PI / 180;               // ... and 10 degrees to the left
  char pose[160];
  std::snprintf(pose, sizeof pose, "[%.4f, %.4f, %.4f, %.4f, %.4f, %.4f]", p[0], p[1], p[2], p[3] * 180 / M_PI,
                p[4] * 180 / M_PI, p[5] * 180 / M_PI);
  const auto j = run(config("wrong_start", pose));
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_GE(j["tracking"].get<int>(), 590);  // recovered at once
  EXPECT_LE(j["ate_median"].get<double>(), 0.05);
}

// Without odometry the constant-velocity model predicts and deskews. It tracks the straights but
// loses the pose in the first sharp corner (29 deg/s) and does not find it again; what must hold is
// that it says so: no scan is published as tracking with a wrong pose.
TEST_F(DaemonEndToEnd, ConstantVelocityWithoutOdometryNeverReportsAWrongPoseAsGood) {
  const auto j = run(config("no_odometry", "ground_truth", false));
  EXPECT_EQ(j["processed"], 600);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_GE(j["tracking"].get<int>(), 200);  // the first 24 s
}

}  // namespace
}  // namespace ndtloc
