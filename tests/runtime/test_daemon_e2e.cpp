// End to end: a simulated 60 s VLP-32C drive through the demo town, replayed through `ndtloc run`
// (native driver, deskew, NDT, DDS on a test domain), against its ground truth. Slow (a simulation,
// made once per run, and full replays; the memory test simulates a 240 s drive of its own): labelled
// so, and left out of the sanitizer run.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <atomic>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <iterator>
#include <map>
#include <mutex>
#include <random>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include <nlohmann/json.hpp>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/stamp.hpp"
#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/io/pcap.hpp"
#include "ndtloc/io/pcap_writer.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/io/urdf.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "ndtloc/transport/transform_listener.hpp"
#include "dds_test_support.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

std::string cli(const std::string& args) { return std::string(NDTLOC_CLI) + " " + args; }

class DaemonEndToEnd : public ::testing::Test {
 protected:
  // The simulated map and drive are shared by every test of the run (the e2e_drive fixture makes
  // them; a binary run on its own makes them when missing); each test writes into its own folder,
  // where map.pcd and drive/ link to them.
  static void SetUpTestSuite() {
    const std::filesystem::path data = NDTLOC_E2E_DATA;
    if (!std::filesystem::exists(data / "complete")) {
      const auto r = testing::run_command(std::string(NDTLOC_CMAKE) + " -DCLI=" + NDTLOC_CLI + " -DDEMO=" +
                                          NDTLOC_SOURCE_DIR + "/maps/demo -DOUT=" + data.string() + " -P " +
                                          NDTLOC_E2E_SCRIPT);
      ASSERT_EQ(r.status, 0) << r.out;
    }
    dir_ = new testing::TempDir;
    std::filesystem::create_symlink(data / "map.pcd", dir_->path() / "map.pcd");
    std::filesystem::create_symlink(data / "map.datum.yaml", dir_->path() / "map.datum.yaml");
    std::filesystem::create_directory_symlink(data / "drive", dir_->path() / "drive");
  }
  static void TearDownTestSuite() {
    delete dir_;
    dir_ = nullptr;
  }

  // The demo configuration with this test's files; `extra` appended (YAML).
  static std::string config(const std::string& name, const std::string& initial_pose,
                            const std::string& motion = "odometry: {csv: drive/odom.csv}\n") {
    const std::string path = dir_->file(name + ".yaml");
    std::ofstream f(path);
    f << "map: {pcd: map.pcd, resolution: 1.0}\n"
      << "source: {type: pcap, pcap: drive/packets.pcap, speed: 0}\n"
      << "frames: {extrinsics: drive/extrinsics.yaml}\n"
      << "ground_truth: drive/ground_truth.tum\n"
      << "initial_pose: " << initial_pose << "\n"
      << motion
      << "filter: {leaf: 1.0, min_range: 2.0, max_range: 80}\n"
      << "ndt: {threads: 2}\n"
      << "output: {trajectory: " << name << ".tum, report_json: " << name << ".json}\n";
    return path;
  }
  // config(name, "ground_truth") for another drive folder and map (paths absolute, or relative to
  // the test's folder).
  static std::string config_of(const std::string& name, const std::string& drive, const std::string& map = "map.pcd") {
    std::stringstream text;
    text << std::ifstream(config(name, "ground_truth")).rdbuf();
    const std::string edited = std::regex_replace(std::regex_replace(text.str(), std::regex("drive/"), drive + "/"),
                                                  std::regex("pcd: map\\.pcd"), "pcd: " + map);
    std::ofstream(dir_->file(name + ".yaml")) << edited;
    return dir_->file(name + ".yaml");
  }
  static nlohmann::json run(const std::string& config_path) {
    const auto r = testing::run_command("ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " " +
                                        cli("run --quiet --config " + config_path));
    EXPECT_EQ(r.status, 0) << r.out;
    std::ifstream f(std::filesystem::path(config_path).replace_extension(".json"));
    return nlohmann::json::parse(f);
  }
  // Where the CLI and the node executables are.
  static std::string bin_dir() { return std::filesystem::path(NDTLOC_CLI).parent_path().string() + "/"; }
  // `command` in the background, its stdout and stderr into `log`; its pid.
  static int start_process(const std::string& command, const std::string& log) {
    const std::string pid_file = log + ".pid";
    std::system((command + " >" + log + " 2>&1 & echo $! > " + pid_file).c_str());
    int pid = 0;
    std::ifstream(pid_file) >> pid;
    return pid;
  }
  // SIGINT, as Ctrl-C or systemd would send, then wait until it has ended.
  static void stop_process(int pid) {
    const std::string p = std::to_string(pid);
    std::system(("kill -INT " + p + "; while kill -0 " + p + " 2>/dev/null; do sleep 0.1; done").c_str());
  }
  static testing::TempDir* dir_;
};
testing::TempDir* DaemonEndToEnd::dir_ = nullptr;

// The horizontal NEES of `name`.tum's tracking poses against `truth` (a drive's ground_truth.tum).
Consistency nees_of(const testing::TempDir& dir, const std::string& name, const std::string& truth) {
  return evaluate(io::read_tum(dir.file(name + ".tum")), io::read_tum(dir.file(truth))).nees;
}

TEST_F(DaemonEndToEnd, LocalizesTheDemoDrive) {
  const auto j = run(config("good", "ground_truth"));
  EXPECT_EQ(j["processed"], 600);
  EXPECT_EQ(j["dropped"], 0);  // as fast as possible: the replay waits, nothing is lost
  EXPECT_EQ(j["matched"], 600);
  EXPECT_LE(j["ate_rmse"].get<double>(), 0.05);
  EXPECT_LE(j["yaw_rmse_deg"].get<double>(), 0.2);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_GE(j["tracking"].get<int>(), 590);  // a few turn onsets score under min_nvtl and count as lost
  // The covariance is consistent with the error (issue 37: 90-99 % of the tracking poses' NEES within
  // its 95 % bound; mean 2). Here 99 %, mean 1.1: the deskew's part assumes the default odometry
  // error, 2 % of the distance, twice the simulated wheels'.
  const Consistency nees = nees_of(*dir_, "good", "drive/ground_truth.tum");
  EXPECT_GE(nees.count, 590u);
  EXPECT_GE(nees.within_95, 0.90);
  EXPECT_LE(nees.within_95, 0.995);
  EXPECT_GE(nees.mean, 0.5);
  // No false alarm of the monitors on the clean drive; an ERROR only where a scan was lost.
  EXPECT_EQ(j["monitors"]["error_ellipse"]["warn"], 0);
  EXPECT_EQ(j["monitors"]["error_ellipse"]["error"], 0);
  EXPECT_EQ(j["monitors"]["pose_instability"]["warn"], 0);
  EXPECT_EQ(j["monitors"]["pose_instability"]["error"], 0);
  EXPECT_GE(j["monitors"]["pose_instability"]["checked"].get<int>(), 580);
  EXPECT_LE(j["monitors"]["error"].get<int>(), j["lost"].get<int>());
  std::cout << j.dump(2) << "\nNEES within its 95 % bound " << nees.within_95 << ", mean " << nees.mean << "\n";
}

std::string text(const std::string& file) {
  std::ifstream in(file);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The shipped robot_localization file (maps/demo/fusion.param.yaml) with its estimates written into
// this test's folder under `prefix`.
std::string fusion_parameters(const std::string& dir, const std::string& prefix) {
  const std::string path = dir + "/" + prefix + ".param.yaml";
  std::ofstream(path) << std::regex_replace(text(std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/fusion.param.yaml"),
                                            std::regex("\\.\\./\\.\\./build/demo/fused_"), prefix + "_");
  return path;
}

std::string fused_motion(const std::string& parameters) {
  return "odometry: {csv: drive/odom.csv}\nimu: {csv: drive/imu.csv}\nfusion: {params_file: " + parameters + "}\n";
}

// The daemon's fusion section on the drive, the demo's two filters: the map instance's 50 Hz
// estimate stays within centimetres of the truth and jumps less from pose to pose than the NDT's
// 10 Hz one; the odom instance drifts but is smooth; on /tf, map -> odom (the map instance's) after
// odom -> base_link (the odom instance's) is the map instance's estimate; the same run gives the
// same estimates.
TEST_F(DaemonEndToEnd, FusionGivesANdtCorrectedFiftyHertzPose) {
  const std::string params = fusion_parameters(dir_->path().string(), "fused");
  transport::Participant us(testing::loopback("fusion_tf_listener"));
  TransformBufferOptions history;
  history.history_s = 70;
  transport::TransformListener tree(us, history);
  const auto r = testing::run_command("ROS_LOCALHOST_ONLY=1 ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " " +
                                      cli("run --quiet --config " + config("fused", "ground_truth", fused_motion(params))));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(text(dir_->file("fused.json")));
  const Trajectory fused = io::read_tum(dir_->file("fused_global.tum"));
  int compared = 0;
  double worst = 0;
  for (std::size_t i = fused.poses.size() / 2; i < fused.poses.size(); i += 50) {
    const auto tf = tree.lookup("map", "base_link", fused.poses[i].t);
    if (!tf) continue;
    ++compared;
    worst = std::max(worst, (tf->translation() - fused.poses[i].pose.translation()).norm());
  }
  std::cout << "map -> odom -> base_link on /tf vs the map instance's estimate: " << compared << " stamps, worst " << worst
            << " m\n";
  EXPECT_GE(compared, 20);  // of the last 30 s, once a second
  EXPECT_LT(worst, 1e-3);
  std::cout << j["fusion"].dump(2) << "\n";
  const auto& global = j["fusion"]["ekf_global"];
  EXPECT_GE(global["outputs"].get<int>(), 2950);  // 50 Hz over 60 s from the first NDT pose
  EXPECT_LE(global["ate_rmse"].get<double>(), 0.03);
  EXPECT_LE(global["ate_max"].get<double>(), 0.3);
  EXPECT_LT(global["error_step_p99"].get<double>(), j["error_step_p99"].get<double>());
  EXPECT_EQ(global["counts"].get<std::string>().find("no transform 1"), std::string::npos) << global["counts"];
  const auto& local = j["fusion"]["ekf_local"];
  EXPECT_GE(local["outputs"].get<int>(), 2990);
  EXPECT_LE(local["rpe_10m"].get<double>(), 0.5);  // wheels and gyro alone, 1 % scale error
  // Deterministic on the data clock: a second run, the same estimates to the last digit.
  std::filesystem::rename(dir_->file("fused_global.tum"), dir_->file("fused_global_first.tum"));
  run(config("fused", "ground_truth", fused_motion(params)));
  EXPECT_EQ(text(dir_->file("fused_global.tum")), text(dir_->file("fused_global_first.tum")));
}

// The NDT off for 10 s mid-drive (the capture's packets from 25 to 35 s left out): the fused pose
// goes on at 50 Hz from the wheels and the gyro; its error grows, and its own covariance says so: the
// truth stays inside 3 sigma. After it the matcher, predicting across the gap by the wheels' dead
// reckoning, is back within two scans and the fused pose with it.
TEST_F(DaemonEndToEnd, WithoutNdtForTenSecondsTheFusedPoseKeepsTheTruthInsideThreeSigma) {
  double t0 = -1;
  {
    io::PcapReader in(dir_->file("drive/packets.pcap"));
    io::PcapWriter out(dir_->file("gap.pcap"));
    io::UdpDatagram d;
    while (in.next(d)) {
      const double t = from_ns(d.stamp_ns);
      if (t0 < 0) t0 = t;
      if (t - t0 >= 25 && t - t0 < 35) continue;
      out.write(d.stamp_ns, d.src_ip, d.src_port, d.dst_ip, d.dst_port, d.payload);
    }
  }
  const std::string params = fusion_parameters(dir_->path().string(), "gap");
  const std::string path = config("gap", "ground_truth", fused_motion(params));
  const std::string with_gap = std::regex_replace(text(path), std::regex("drive/packets\\.pcap"), "gap.pcap");
  std::ofstream(path) << with_gap;
  const auto j = run(path);
  const Trajectory fused = io::read_tum(dir_->file("gap_global.tum"));
  const Trajectory truth = io::read_tum(dir_->file("drive/ground_truth.tum"));
  ASSERT_EQ(fused.extra_names, (std::vector<std::string>{"sd_x", "sd_y", "sd_z", "sd_yaw", "cov_xx", "cov_xy",
                                                         "cov_yy", "cov_yawyaw"}));
  double worst = 0, worst_sigmas = 0, sd_at_worst = 0, worst_after = 0;
  int in_gap = 0;
  for (const StampedPose& p : fused.poses) {
    const auto r = pose_at(truth, p.t, 0.5, kSameStamp);
    ASSERT_TRUE(r);
    const Eigen::Vector3d e = p.pose.translation() - r->translation();
    if (p.t - t0 > 36) worst_after = std::max(worst_after, e.norm());
    if (p.t - t0 < 25.2 || p.t - t0 > 35) continue;
    ++in_gap;
    worst_sigmas = std::max({worst_sigmas, std::abs(e.x()) / p.extra[0], std::abs(e.y()) / p.extra[1]});
    if (e.head<2>().norm() > worst) worst = e.head<2>().norm(), sd_at_worst = std::hypot(p.extra[0], p.extra[1]);
  }
  std::cout << "gap: " << in_gap << " estimates, worst error " << worst << " m (sd there " << sd_at_worst
            << " m), worst |e|/sd " << worst_sigmas << "; after 36 s worst " << worst_after << " m\n"
            << j["fusion"].dump(2) << "\n";
  EXPECT_GE(in_gap, 480);  // the estimate goes on at 50 Hz
  EXPECT_LE(worst_sigmas, 3.0);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);  // the NDT comes back right, or says lost
  EXPECT_GE(j["tracking"].get<int>(), 490);                 // of 500 scans: it does come back
  EXPECT_LE(worst_after, 0.1);
}

// A filter input the replay has nothing for is refused at the start, naming the filter, the input
// and what the daemon can feed.
TEST_F(DaemonEndToEnd, AFusionInputWithoutASourceIsNamed) {
  const std::string path = config("unfed", "ground_truth",
                                  "odometry: {csv: drive/odom.csv}\nfusion: {ekf: {odom0: /wheel_odom, frequency: 30}}\n");
  const auto r = testing::run_command(cli("run --quiet --no-dds --config " + path));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("fusion ekf: odom0 '/wheel_odom': a replay feeds its filters from recordings: not one of "
                       "/localized_pose (the NDT pose), /odom (odometry)"),
            std::string::npos)
      << r.out;
}

// initial_pose: gnss - no ground truth to start from: the map's datum, the simulated receiver's
// fixes (0.5 m noise, a wandering bias) and the heading along their track; the search does the rest.
TEST_F(DaemonEndToEnd, GnssStartsWithoutAGivenPose) {
  const auto j = run(config("gnss", "gnss\ngnss: {csv: drive/gnss.csv}"));
  EXPECT_EQ(j["processed"], 600);
  EXPECT_GE(j["tracking"].get<int>(), 540);  // the first ~4 s wait for 10 m of track
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_LE(j["ate_median"].get<double>(), 0.02);
}

// The drive as a recording (`sim bag`: packets, /odom, /imu, /fix, /tf_static) replayed with the
// filters fed from its topics and the GNSS start from its fixes: the estimates of the capture-and-CSV
// runs, to the last digit.
TEST_F(DaemonEndToEnd, ASimulatedRecordingGivesTheFusedAndGnssRunsOfTheFiles) {
  const auto sim = testing::run_command(cli("sim bag --quiet --drive " + dir_->file("drive") + " --out " + dir_->file("sim.mcap")));
  ASSERT_EQ(sim.status, 0) << sim.out;
  const auto from_bag = [&](std::string path) {
    std::string s = std::regex_replace(text(path), std::regex("source: \\{[^}]*\\}"),
                                       "source: {type: bag, bag: sim.mcap, cloud_topic: /velodyne_packets, speed: 0}");
    s = std::regex_replace(s, std::regex("odometry: \\{csv: drive/odom.csv\\}"), "odometry: {bag_topic: /odom}");
    s = std::regex_replace(s, std::regex("imu: \\{csv: drive/imu.csv\\}"), "imu: {bag_topic: /imu}");
    s = std::regex_replace(s, std::regex("gnss: \\{csv: drive/gnss.csv\\}"), "gnss: {bag_topic: /fix}");
    std::ofstream(path) << s;
    return path;
  };
  const auto poses = [&](const std::string& f) {  // t x y z q, without the latency columns
    return std::regex_replace(text(f), std::regex("^(\\S+( \\S+){7}).*$", std::regex::multiline), "$1");
  };
  const auto csv_fused = run(config("csv_fused", "ground_truth", fused_motion(fusion_parameters(dir_->path().string(), "csv_fused"))));
  const auto bag_fused =
      run(from_bag(config("bag_fused", "ground_truth", fused_motion(fusion_parameters(dir_->path().string(), "bag_fused")))));
  EXPECT_EQ(bag_fused["fusion"]["ekf_global"]["outputs"], csv_fused["fusion"]["ekf_global"]["outputs"]);
  EXPECT_EQ(text(dir_->file("bag_fused_global.tum")), text(dir_->file("csv_fused_global.tum")));
  EXPECT_EQ(text(dir_->file("bag_fused_local.tum")), text(dir_->file("csv_fused_local.tum")));
  run(config("csv_gnss", "gnss\ngnss: {csv: drive/gnss.csv}"));
  run(from_bag(config("bag_gnss", "gnss\ngnss: {csv: drive/gnss.csv}")));
  EXPECT_EQ(poses(dir_->file("bag_gnss.tum")), poses(dir_->file("csv_gnss.tum")));
}

// A start 2 m and 10 degrees off: the multi-start search finds the pose, or the daemon says lost;
// no scan is ever published as tracking with a wrong pose.
// The same drive recorded as a bag - VelodyneScan messages of the capture's packets, Odometry
// messages of its CSV - and replayed from it (source.type: bag, odometry.bag_topic):
// the poses of the pcap and CSV run, bit for bit.
// The poses (t x y z q) of a trajectory file as written; the latency columns differ between runs.
std::vector<std::string> tum_poses(const std::string& file) {
  std::ifstream in(file);
  std::vector<std::string> out;
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] == '#') continue;
    std::istringstream cols(line);
    std::string c, kept;
    for (int k = 0; k < 8 && cols >> c; ++k) kept += c + " ";
    out.push_back(kept);
  }
  return out;
}

// The config `name` with its map line replaced.
std::string with_map(const std::string& path, const std::string& map) {
  std::ifstream in(path);
  std::stringstream text;
  text << in.rdbuf();
  std::ofstream(path) << std::regex_replace(text.str(), std::regex("map: \\{[^}]*\\}\n"), map + "\n");
  return path;
}

TEST_F(DaemonEndToEnd, ABagOfTheDriveGivesThePcapRunsPoses) {
  const std::string bag = dir_->file("drive.mcap");
  {
    io::McapWriter w(bag);
    const auto scans = w.add_channel({"/velodyne_packets", "velodyne_msgs/msg/VelodyneScan", io::msg::ros2msg_definition(io::msg::Type::VelodyneScan)});
    const auto odom = w.add_channel({"/odom", "nav_msgs/msg/Odometry", io::msg::ros2msg_definition(io::msg::Type::Odometry)});
    std::vector<std::byte> bytes;
    io::PcapReader pcap(dir_->file("drive/packets.pcap"));
    std::vector<std::vector<std::byte>> payloads;
    io::msg::VelodyneScan scan;
    io::UdpDatagram d;
    const auto flush = [&] {
      if (scan.packets.empty()) return;
      scan.header.stamp_ns = scan.packets.back().stamp_ns;
      io::msg::encode(scan, io::MessageEncoding::Cdr, bytes);
      w.write(scans, scan.header.stamp_ns, scan.header.stamp_ns, bytes);
      scan.packets.clear();
      payloads.clear();
    };
    payloads.reserve(64);
    while (pcap.next(d)) {
      if (d.payload.size() != 1206) continue;
      payloads.emplace_back(d.payload.begin(), d.payload.end());
      scan.packets.push_back({d.stamp_ns, payloads.back()});
      if (scan.packets.size() == 60) flush();  // not a whole rotation: the decoder cuts the scans
    }
    flush();
    for (const auto& s : io::read_odometry_samples(dir_->file("drive/odom.csv"))) {
      io::msg::Odometry o;
      o.header.stamp_ns = to_ns(s.t);
      o.twist.linear.x() = s.speed;
      o.twist.angular.z() = s.yaw_rate;
      io::msg::encode(o, io::MessageEncoding::Cdr, bytes);
      w.write(odom, o.header.stamp_ns, o.header.stamp_ns, bytes);
    }
    w.close();
  }
  const auto pcap_run = run(config("pcap_for_bag", "ground_truth"));
  std::string path = config("bag", "ground_truth", "odometry: {bag_topic: /odom}\n");
  {
    std::ifstream in(path);
    std::stringstream text;
    text << in.rdbuf();
    std::ofstream(path) << std::regex_replace(text.str(), std::regex("source: \\{[^}]*\\}"),
                                              "source: {type: bag, bag: drive.mcap, cloud_topic: /velodyne_packets, speed: 0}");
  }
  const auto bag_run = run(path);
  EXPECT_EQ(bag_run["processed"], pcap_run["processed"]);
  EXPECT_EQ(bag_run["tracking"], pcap_run["tracking"]);
  // Poses (t x y z q) equal as written; the latency columns differ from run to run.
  const auto a = tum_poses(dir_->file("pcap_for_bag.tum")), b = tum_poses(dir_->file("bag.tum"));
  ASSERT_EQ(a.size(), 600u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "scan " << i;
}

TEST_F(DaemonEndToEnd, TiledMapGivesTheWholeMapsPoses) {
  // The demo map cut into 20 m tiles, compiled at the daemon's levels, loaded 120 m around the car
  // (the scan reaches 80 m; a set is replaced every 20 m).
  const std::string tiles = dir_->file("tiles"), ndt = dir_->file("tiled.ndt");
  auto r = testing::run_command(cli("map tile " + dir_->file("map.pcd") + " --size 20 --out " + tiles));
  ASSERT_EQ(r.status, 0) << r.out;
  r = testing::run_command(cli("map compile " + tiles + " --resolutions 4,2,1 --out " + ndt));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto whole = run(config("whole_map", "ground_truth"));
  const auto tiled = run(with_map(config("tiled_map", "ground_truth"),
                                  "map: {path: tiled.ndt, tiles: {radius_m: 120, update_distance_m: 20, prefetch_s: 0}}"));
  std::cout << tiled.dump(2) << "\n";
  ASSERT_TRUE(tiled.contains("tiles"));
  EXPECT_GT(tiled["tiles"]["sets"].get<int>(), 3);  // the sets changed along the drive
  EXPECT_LT(tiled["tiles"]["held"].get<int>(), tiled["tiles"]["read"].get<int>());
  const auto a = tum_poses(dir_->file("whole_map.tum")), b = tum_poses(dir_->file("tiled_map.tum"));
  ASSERT_EQ(a.size(), 600u);
  ASSERT_EQ(b.size(), a.size());
  for (std::size_t i = 0; i < a.size(); ++i) ASSERT_EQ(a[i], b[i]) << "scan " << i;

  // A budget that holds part of what is in reach: the nearest tiles, and the drive still tracked.
  const auto budget = run(with_map(config("tiled_budget", "ground_truth"),
                                   "map: {path: tiled.ndt, max_memory_mb: 12, tiles: {radius_m: 120, update_distance_m: 10}}"));
  EXPECT_LE(budget["tiles"]["planned_peak_mb"].get<double>(), 12 * 1.048576);
  EXPECT_LT(budget["tiles"]["held"].get<int>(), budget["tiles"]["in_reach"].get<int>());
  EXPECT_GE(budget["tracking"].get<int>(), 560);

  // A damaged tile (one byte of its voxels flipped) is refused, named, and the rest is used.
  const std::string damaged = dir_->file("damaged.ndt");
  std::filesystem::copy_file(ndt, damaged);
  {
    std::fstream f(damaged, std::ios::in | std::ios::out | std::ios::binary);
    f.seekg(160 + 1000);
    char c = 0;
    f.read(&c, 1);
    c ^= 0x40;
    f.seekp(160 + 1000);
    f.write(&c, 1);
  }
  const auto hurt = run(with_map(config("tiled_damaged", "ground_truth"),
                                 "map: {path: damaged.ndt, tiles: {radius_m: 120, update_distance_m: 20}}"));
  ASSERT_EQ(hurt["tiles"]["refused"], 1);
  EXPECT_NE(hurt["tiles"]["errors"][0].get<std::string>().find("checksum is wrong"), std::string::npos);
  EXPECT_EQ(hurt["processed"], 600);
  EXPECT_GE(hurt["tracking"].get<int>(), 560);
}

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

// initial_pose: search - no pose, no GNSS: the first scan is searched for over the whole map (a
// replay at speed 0 searches inline), and every scan after it tracks.
TEST_F(DaemonEndToEnd, SearchStartsWithoutAnyPose) {
  // No time budget: the search runs to its end, so that a slow machine finds the same start.
  const auto j = run(config("search", "search", "odometry: {csv: drive/odom.csv}\nglobal_search: {budget_ms: 0}\n"));
  EXPECT_EQ(j["processed"], 600);
  EXPECT_EQ(j["matched"], 599);               // the first scan has no pose to report
  EXPECT_GE(j["tracking"].get<int>(), 595);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_LE(j["ate_median"].get<double>(), 0.02);
}

// Kidnapped: 16 s into the drive the vehicle is carried 209 m across the town (the replay jumps from
// the west street to the east one), its wheels saying nothing of it (the simulated odometry's sample
// of the jump is taken out). The matcher must lose it rather than track a wrong pose, widen to the
// global search once lost for 2 s, and track again from there.
TEST_F(DaemonEndToEnd, KidnappedRecoversWithoutAWrongTrackingPose) {
  const std::string world = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/world.yaml";
  {
    std::ofstream(dir_->file("east.yaml")) << "speed: 8\nwaypoints:\n  - [90, -88]\n  - [90, 88]\n";
  }
  auto r = testing::run_command(cli("sim drive --world " + world + " --route " + dir_->file("east.yaml") +
                                    " --duration 14 --out " + dir_->file("east")));
  ASSERT_EQ(r.status, 0) << r.out;
  const Trajectory west = io::read_tum(dir_->file("drive/ground_truth.tum"));
  const Trajectory east = io::read_tum(dir_->file("east/ground_truth.tum"));
  const double t0 = west.poses.front().t, jump = t0 + 16;
  Trajectory kidnap;
  for (const StampedPose& p : west.poses)
    if (p.t <= jump) kidnap.poses.push_back(p);
  for (const StampedPose& p : east.poses)
    kidnap.poses.push_back({p.t - east.poses.front().t + jump + 0.005, p.pose, {}});
  ASSERT_GT((kidnap.poses.back().pose.translation() - west.poses.front().pose.translation()).norm(), 100);
  io::write_tum(dir_->file("kidnap.tum"), kidnap);
  r = testing::run_command(cli("sim drive --world " + world + " --trajectory " + dir_->file("kidnap.tum") +
                               " --duration 29.5 --out " + dir_->file("kidnap")));
  ASSERT_EQ(r.status, 0) << r.out;
  {
    std::ifstream in(dir_->file("kidnap/odom.csv"));
    std::ofstream out(dir_->file("kidnap/odom_no_jump.csv"));
    for (std::string line; std::getline(in, line);)
      if (line.empty() || !std::isdigit(static_cast<unsigned char>(line[0])) || std::abs(std::stod(line) - jump) > 0.02)
        out << line << "\n";
  }
  const std::string path = dir_->file("kidnap.yaml");
  {
    std::ofstream f(path);
    f << "map: {pcd: map.pcd, resolution: 1.0}\n"
      << "source: {type: pcap, pcap: kidnap/packets.pcap, speed: 0}\n"
      << "frames: {extrinsics: kidnap/extrinsics.yaml}\n"
      << "ground_truth: kidnap/ground_truth.tum\n"
      << "initial_pose: ground_truth\n"
      << "odometry: {csv: kidnap/odom_no_jump.csv}\n"
      << "global_search: {after_lost_s: 2, budget_ms: 0}\n"  // no time budget: the same on a slow machine
      << "filter: {leaf: 1.0, min_range: 2.0, max_range: 80}\n"
      << "ndt: {threads: 2}\n"
      << "output: {trajectory: kidnap_estimate.tum, report_json: kidnap.json}\n";
  }
  const auto j = run(path);
  EXPECT_EQ(j["processed"], 295);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);  // never a wrong pose reported as tracking
  // Lost at the jump, found within 2 s plus a few searches, tracking to the end.
  const Trajectory estimate = io::read_tum(dir_->file("kidnap_estimate.tum"));
  ASSERT_FALSE(estimate.poses.empty());
  int lost_after = 0, tracked_after = 0;
  double first_tracked_after = 0;
  for (const StampedPose& p : estimate.poses) {
    if (p.t <= jump + 0.1) continue;
    const bool tracking = testing::tracking_in(estimate, p);
    if (tracking && !first_tracked_after) first_tracked_after = p.t;
    (tracking ? tracked_after : lost_after)++;
  }
  EXPECT_GT(lost_after, 0);
  EXPECT_GT(first_tracked_after, jump + 2.0);
  EXPECT_LT(first_tracked_after, jump + 5.0);
  EXPECT_GE(tracked_after, 100);
  std::printf("kidnapped at %.1f s: tracking again at %.1f s, %d scans lost, %d tracked after\n", jump - t0,
              first_tracked_after - t0, lost_after, tracked_after);
}

// Without odometry the constant-velocity model predicts and deskews. It tracks the straights and
// (deskewing again with the motion a match shows) the first sharp corners, but loses a turn that
// tightens and does not find it again; what must hold is that it says so: no scan is published as
// tracking with a wrong pose.
TEST_F(DaemonEndToEnd, ConstantVelocityWithoutOdometryNeverReportsAWrongPoseAsGood) {
  const auto j = run(config("no_odometry", "ground_truth", ""));
  EXPECT_EQ(j["processed"], 600);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_GE(j["tracking"].get<int>(), 300);  // the first 34 s
}

// A gyro and no wheels: the IMU's rotation with the constant-velocity model's translation keeps
// every corner.
TEST_F(DaemonEndToEnd, ImuWithoutOdometryKeepsTheCorners) {
  const auto j = run(config("imu_only", "ground_truth", "imu: {csv: drive/imu.csv}\n"));
  EXPECT_EQ(j["processed"], 600);
  EXPECT_GE(j["tracking"].get<int>(), 590);
  EXPECT_LE(j["ate_rmse"].get<double>(), 0.05);
  EXPECT_LE(j["yaw_rmse_deg"].get<double>(), 0.2);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
}

// Nothing grows with running time: two laps round the town (tests/runtime/long_route.yaml, 240 s)
// peak within 5 % of one lap's resident memory (120 s). One lap, not the 60 s demo drive: a lap
// crosses the open field, where the matches do not fix the pose along the road and the car is
// reported lost (the wheels dead-reckon, a search runs), so both runs hold the same kinds of state.
// Each run is its own process, so each peak is its own. What the long drive does carry more of is
// its ground truth and odometry file, read whole (recorded inputs; a live daemon has neither).
TEST_F(DaemonEndToEnd, PeakMemoryDoesNotGrowWithDriveLength) {
  const auto drive = [&](const std::string& name, int seconds) {
    const auto sim = testing::run_command(cli("sim drive --world " + std::string(NDTLOC_SOURCE_DIR) +
                                              "/maps/demo/world.yaml --route " + NDTLOC_SOURCE_DIR +
                                              "/tests/runtime/long_route.yaml --sensor vlp32c --duration " +
                                              std::to_string(seconds) + " --out " + dir_->file(name)));
    EXPECT_EQ(sim.status, 0) << sim.out;
    return run(config_of("memory_" + name, name));
  };
  const auto short_run = drive("lap_drive", 120);
  const auto long_run = drive("two_laps_drive", 240);
  EXPECT_EQ(short_run["processed"], 1200);
  EXPECT_EQ(long_run["processed"], 2400);
  EXPECT_GE(long_run["tracking"].get<int>(), 1900);  // all but the open field's ~20 s a lap
  EXPECT_LE(long_run["max_tracked_error_m"].get<double>(), 0.3);
  const double short_mb = short_run["peak_rss_mb"].get<double>(), long_mb = long_run["peak_rss_mb"].get<double>();
  std::cout << "peak RSS: one lap (120 s) " << short_mb << " MB, two laps (240 s) " << long_mb << " MB; tracking "
            << short_run["tracking"] << " and " << long_run["tracking"] << "\n";
  EXPECT_GT(short_mb, 0);
  EXPECT_LE(long_mb, 1.05 * short_mb);
}

// A replay sped up beyond what the machine can match: the queue drops the oldest scans and counts
// them, the daemon keeps pace with the replay instead of falling behind, and what it does publish as
// tracking is still right.
TEST_F(DaemonEndToEnd, OverloadDropsScansCountedWithoutFallingBehind) {
  const std::string path = config("overload", "ground_truth");
  {
    std::ofstream f(path, std::ios::app);
    f << "realtime: {queue: 2}\n";
  }
  std::string yaml;
  {
    std::ifstream in(path);
    yaml.assign((std::istreambuf_iterator<char>(in)), {});
  }
  const auto at = yaml.find("speed: 0");
  ASSERT_NE(at, std::string::npos);
  yaml.replace(at, 8, "speed: 200");  // 60 s of scans in 0.3 s: 2,000 a second
  std::ofstream(path) << yaml;
  const auto j = run(path);
  EXPECT_EQ(j["scans"], 600);
  EXPECT_GT(j["dropped"].get<int>(), 100);
  EXPECT_EQ(j["processed"].get<int>() + j["dropped"].get<int>(), 600);
  // Keeping pace, in the daemon's own terms rather than seconds (the machine may be slow or loaded):
  // the queue never held more than its bound, and once the replay had ended only what was queued and
  // the scan in hand were left to match.
  EXPECT_LE(j["queue_high_water"].get<int>(), 2);
  EXPECT_LE(j["processed_after_source_end"].get<int>(), 2 + 1);
  std::cout << j["processed"] << " processed, " << j["dropped"] << " dropped, queue high water " << j["queue_high_water"]
            << ", " << j["processed_after_source_end"] << " matched after the replay ended, wall " << j["wall_s"] << " s\n";
  // Which scans survive the queue depends on the machine's speed; they come ~2 s apart, so a good
  // match carries what the odometry misses over such a gap (0.32 m seen). Wrong would be metres off
  // (a jump beyond max_jump, 1 m, is never reported as good).
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.5);
}

// The node pipeline's parameter file for 15 s of the drive: the map loader's parameters and the
// scan matcher's extra ones given, the matcher's poses streamed to `trajectory`.
std::string pipeline_params(const std::string& loader, const std::string& matcher_extra, const std::string& trajectory) {
  return "lidar_driver:\n  ros__parameters:\n    pcap: drive/packets.pcap\n    speed: 1.0\n    duration: 15\n"
         "    odometry_csv: drive/odom.csv\n    wait_for_subscribers: 1\n    wait_for_odometry_subscribers: 2\n    reliable: true\n"
         "pointcloud_map_loader:\n  ros__parameters:\n" + loader +
         "voxel_filter:\n  ros__parameters:\n    leaf_size: [1.0, 1.0, 1.0]\n    min_range: 2.0\n    max_range: 80.0\n"
         "    extrinsics: drive/extrinsics.yaml\n    odometry_topic: /odom\n    odometry_wait_ms: 5000\n    reliable: true\n    queue_size: 300\n"
         "ndt_scanmatcher:\n  ros__parameters:\n    map: {resolution: 1.0}\n    ndt: {threads: 2}\n" + matcher_extra +
         "    odometry: {topic: /odom, wait_ms: 5000}\n    ground_truth: drive/ground_truth.tum\n    initial_pose: ground_truth\n"
         "    reliable: true\n    output: {trajectory: " + trajectory + "}\n    realtime: {queue: 300}\n";
}

// The poses of `a` at the stamps of `b` too: how many, and the worst distance (m) and angle (deg).
struct PoseComparison {
  std::size_t compared = 0;
  double worst_m = 0, worst_deg = 0;
};
PoseComparison compare_poses(const Trajectory& a, const Trajectory& b) {
  PoseComparison c;
  for (const auto& n : a.poses)
    for (const auto& d : b.poses)
      if (std::abs(d.t - n.t) < 1e-6) {
        ++c.compared;
        c.worst_m = std::max(c.worst_m, (d.pose.translation() - n.pose.translation()).norm());
        c.worst_deg = std::max(c.worst_deg, Eigen::AngleAxisd(d.pose.linear().transpose() * n.pose.linear()).angle() * 180 / M_PI);
      }
  return c;
}

// The same drive through the separate processes (lidar_driver -> voxel_filter -> ndt_scanmatcher,
// pointcloud_map_loader for /map) gives the daemon's poses; the map loader restarted mid-run changes
// nothing; an empty and a malformed cloud on /lidar_points, and one no odometry can deskew, are
// skipped and the filter carries on.
TEST_F(DaemonEndToEnd, NodeProcessesGiveTheDaemonsPoses) {
  const std::string bin = bin_dir();
  const std::string params = dir_->file("nodes.param.yaml");
  std::ofstream(params) << pipeline_params("    pcd_paths: [map.pcd]\n", "", "nodes.tum");
  const std::string domain = "ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " ";
  auto start = [&](const std::string& node) {
    return start_process(domain + bin + node + " --params-file " + params, dir_->file(node + ".log"));
  };
  auto stop = stop_process;
  int map_pid = start("pointcloud_map_loader");
  const int filter_pid = start("voxel_filter"), matcher_pid = start("ndt_scanmatcher");
  // The drive starts once the matcher has built its map (a loaded machine takes longer: a scan
  // before it would find no map and be skipped).
  auto matcher_has_map = [&] {
    std::ifstream l(dir_->file("ndt_scanmatcher.log"));
    return std::string((std::istreambuf_iterator<char>(l)), {}).find("ndt_scanmatcher: map of") != std::string::npos;
  };
  for (int i = 0; i < 1200 && !matcher_has_map(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_TRUE(matcher_has_map());
  // Halfway through the drive, the map loader goes and comes back.
  std::thread restart([&] {
    std::this_thread::sleep_for(std::chrono::seconds(5));
    stop(map_pid);
    map_pid = start("pointcloud_map_loader");
  });
  // The test listens to the poses, to stop the matcher once it has answered every scan.
  transport::ParticipantOptions listener_options = transport::ParticipantOptions::from_environment("pose_listener");
  listener_options.domain_id = testing::test_domain_id();
  transport::Participant listener(listener_options);
  std::atomic<int> poses{0};
  auto pose_reader = listener.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
      "/localized_pose", transport::Qos::system_default(),
      [&](const geometry_msgs::msg::PoseWithCovarianceStamped&, const transport::ReceiveInfo&) { ++poses; });
  const auto driver = testing::run_command(domain + bin + "lidar_driver --params-file " + params);
  restart.join();
  for (int i = 0; i < 300 && poses < 150; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(driver.status, 0) << driver.out;
  {  // Bad input for the filter.
    transport::ParticipantOptions o = transport::ParticipantOptions::from_environment("bad_cloud_publisher");
    o.domain_id = testing::test_domain_id();
    transport::Participant bad(o);
    auto w = bad.writer<sensor_msgs::msg::PointCloud2>("/lidar_points", transport::Qos::system_default());
    ASSERT_TRUE(w.wait_for_readers(1, std::chrono::seconds(10)));
    std_msgs::msg::Header h;
    h.frame_id("velodyne");
    w.write(transport::to_point_cloud2(std::span<const Eigen::Vector3f>(), h));  // empty
    auto malformed = transport::to_point_cloud2(std::vector<Eigen::Vector3f>{{1, 2, 3}, {4, 5, 6}}, h);
    malformed.data().resize(5);  // shorter than width * point_step
    w.write(malformed);
    // Points with firing times, after the drive: no odometry will ever cover them, so they cannot
    // be deskewed (the filter waits its odometry_wait_ms, 5 s, for it).
    PointCloud timed({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1},
                      {"time", ScalarType::Float32, 1}}, 3);
    for (int i = 0; i < 3; ++i) {
      timed.column<float>("x")[i] = 10.0F * static_cast<float>(i + 1);
      timed.column<float>("time")[i] = -0.05F * static_cast<float>(2 - i);
    }
    h.stamp(transport::to_time(to_ns(io::read_tum(dir_->file("drive/ground_truth.tum")).poses.back().t + 100)));
    w.write(transport::to_point_cloud2(timed, h));
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  stop(filter_pid), stop(matcher_pid), stop(map_pid);
  std::ifstream log(dir_->file("voxel_filter.log"));
  const std::string filter_log((std::istreambuf_iterator<char>(log)), {});
  EXPECT_NE(filter_log.find("3 skipped: 1 did not convert, 1 without points, 1 without odometry to deskew them"),
            std::string::npos) << filter_log;
  EXPECT_NE(filter_log.find("skipped the cloud of"), std::string::npos) << filter_log;

  const Trajectory nodes = io::read_tum(dir_->file("nodes.tum"));
  run(config("reference", "ground_truth"));
  const Trajectory daemon = io::read_tum(dir_->file("reference.tum"));
  std::ifstream matcher_log(dir_->file("ndt_scanmatcher.log"));
  ASSERT_GE(nodes.poses.size(), 150u) << std::string((std::istreambuf_iterator<char>(matcher_log)), {});  // 15 s at 10 Hz
  const auto [compared, worst_m, worst_deg] = compare_poses(nodes, daemon);
  EXPECT_EQ(compared, nodes.poses.size());
  // The same session on the same points: equal to the trajectory files' precision (1e-6 m).
  EXPECT_LE(worst_m, 1e-6);
  EXPECT_LE(worst_deg, 1e-4);
  std::cout << compared << " poses compared: worst " << worst_m << " m, " << worst_deg << " deg\n";
  for (const char* node : {"ndt_scanmatcher", "pointcloud_map_loader"}) {
    std::ifstream l(dir_->file(std::string(node) + ".log"));
    std::cout << std::string((std::istreambuf_iterator<char>(l)), {});
  }
  std::cout << filter_log;
  for (const auto& n : nodes.poses)
    for (const auto& d : daemon.poses)
      if (std::abs(d.t - n.t) < 1e-6 && (d.pose.translation() - n.pose.translation()).norm() > 1e-4) {
        std::printf("first difference at %.3f: %.4f m\n", n.t, (d.pose.translation() - n.pose.translation()).norm());
        return;
      }
}


// Autoware's dynamic map loading between our nodes: pointcloud_map_loader serves the demo map's
// 20 m tiles on /map/get_differential_pointcloud_map (no /map), ndt_scanmatcher holds those within
// 100 m of the car (the scan reaches 80 m; asked again every 10 m). Same poses as the daemon with the
// whole map.
TEST_F(DaemonEndToEnd, NodesWithTheDifferentialMapServiceGiveTheDaemonsPoses) {
  const std::string bin = bin_dir(), tiles = dir_->file("tiles_dynamic"), params = dir_->file("dynamic.param.yaml");
  const auto tiled = testing::run_command(cli("map tile " + dir_->file("map.pcd") + " --size 20 --out " + tiles));
  ASSERT_EQ(tiled.status, 0) << tiled.out;
  std::ofstream(params) << pipeline_params("    pcd_paths: [" + tiles + "]\n    enable_whole_load: false\n",
                                           "    dynamic_map_loading: true\n    dynamic_map: {radius_m: 100.0, update_distance_m: 10.0}\n",
                                           "dynamic.tum");
  const std::string domain = "ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " ";
  auto start = [&](const std::string& node) {
    return start_process(domain + bin + node + " --params-file " + params, dir_->file(node + "_dynamic.log"));
  };
  auto log_of = [&](const std::string& node) {
    std::ifstream l(dir_->file(node + "_dynamic.log"));
    return std::string((std::istreambuf_iterator<char>(l)), {});
  };
  const int map_pid = start("pointcloud_map_loader"), filter_pid = start("voxel_filter"), matcher_pid = start("ndt_scanmatcher");
  // The matcher asks for the tiles around the ground truth's first pose before the first scan.
  for (int i = 0; i < 1200 && log_of("ndt_scanmatcher").find("map of") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_NE(log_of("ndt_scanmatcher").find("map of"), std::string::npos) << log_of("ndt_scanmatcher");
  const auto driver = testing::run_command(domain + bin + "lidar_driver --params-file " + params);
  EXPECT_EQ(driver.status, 0) << driver.out;
  for (int i = 0; i < 300 && io::read_tum(dir_->file("dynamic.tum")).poses.size() < 150; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  stop_process(filter_pid), stop_process(matcher_pid), stop_process(map_pid);
  const std::string matcher_log = log_of("ndt_scanmatcher"), loader_log = log_of("pointcloud_map_loader");
  std::cout << matcher_log << loader_log;

  const Trajectory nodes = io::read_tum(dir_->file("dynamic.tum"));
  ASSERT_GE(nodes.poses.size(), 150u) << matcher_log;
  run(config("reference_dynamic", "ground_truth"));
  const auto c = compare_poses(nodes, io::read_tum(dir_->file("reference_dynamic.tum")));
  EXPECT_EQ(c.compared, nodes.poses.size());
  EXPECT_LE(c.worst_m, 1e-6);
  EXPECT_LE(c.worst_deg, 1e-4);
  std::cout << c.compared << " poses compared: worst " << c.worst_m << " m, " << c.worst_deg << " deg\n";
  // The map followed the car: asked again on the way, tiles dropped and added, none refused.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(matcher_log, m, std::regex(R"(map service: (\d+) requests \((\d+) failed\), (\d+) cells added, (\d+) removed)")))
      << matcher_log;
  EXPECT_GE(std::stoi(m[1]), 2);
  EXPECT_EQ(std::stoi(m[2]), 0);
  EXPECT_GT(std::stoi(m[4]), 0);
  EXPECT_NE(loader_log.find("serving"), std::string::npos);
  EXPECT_EQ(loader_log.find("published"), std::string::npos);  // no /map: enable_whole_load is off
}

// The viewer as a person opens it: the daemon on the drive in real time with `viewer:` on, the page
// loaded in headless Chromium (Debian's chromium, which the install script brings for the tests),
// and the page's own counters (#counters in its DOM) show the map, scans scored against it, poses,
// the reference and the status arrived. A screenshot is left in the build directory to look at.
TEST_F(DaemonEndToEnd, TheViewerPageShowsTheDrive) {
  const char* chromium = std::getenv("NDTLOC_CHROMIUM");
  const std::string browser = chromium ? chromium : "/usr/bin/chromium";
  if (!std::filesystem::exists(browser)) GTEST_SKIP() << browser << " is absent (scripts/install-deps.sh installs it)";
  const int port = 20000 + testing::test_domain_id() % 20000;
  const std::string path = config("viewer", "ground_truth");
  {
    std::string yaml = text(path);
    yaml.replace(yaml.find("speed: 0"), 8, "speed: 1");
    std::ofstream(path) << yaml << "viewer: {listen: 127.0.0.1:" << port << ", map_leaf: 1.0}\n";
  }
  const int daemon = start_process("ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " " +
                                       cli("run --quiet --config " + path),
                                   dir_->file("viewer.log"));
  for (int i = 0; i < 300 && text(dir_->file("viewer.log")).find("viewer on") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  std::this_thread::sleep_for(std::chrono::seconds(3));  // the map built, the first scans matched
  const std::string url = "'http://127.0.0.1:" + std::to_string(port) + "/?hold=8000'";
  const std::string flags = " --headless=new --no-sandbox --disable-gpu --use-gl=swiftshader --enable-unsafe-swiftshader "
                            "--window-size=1280,800 ";
  const auto dom = testing::run_command("timeout 90 " + browser + flags + "--dump-dom " + url + " 2>/dev/null");
  const std::string screenshot = std::filesystem::path(NDTLOC_CLI).parent_path().parent_path().string() + "/viewer-screenshot.png";
  const auto shot = testing::run_command("timeout 90 " + browser + flags + "--screenshot=" + screenshot + " " + url + " 2>&1");
  stop_process(daemon);
  const std::size_t at = dom.out.find("<pre id=\"counters\"");
  ASSERT_NE(at, std::string::npos) << dom.out.substr(0, 2000);
  const std::size_t open = dom.out.find('>', at) + 1, close = dom.out.find('<', open);
  const nlohmann::json counters = nlohmann::json::parse(dom.out.substr(open, close - open));
  std::cout << counters.dump() << "\n";
  EXPECT_EQ(counters["connected"], 1);
  EXPECT_GE(counters["channels"].get<int>(), 8);
  EXPECT_EQ(counters["maps"], 1);
  EXPECT_GT(counters["map_points"].get<int>(), 50000);
  // 8 s at 10 Hz; a software-rendering browser beside a real-time daemon on 2 busy cores takes in
  // far fewer (7 seen while a build ran beside): that they came is what is checked.
  EXPECT_GE(counters["poses"].get<int>(), 3);
  EXPECT_GE(counters["scored_scans"].get<int>(), 1);
  EXPECT_GE(counters["statuses"].get<int>(), 3);
  EXPECT_GE(counters["references"].get<int>(), 3);
  EXPECT_EQ(counters["last_state"], "tracking");
  EXPECT_EQ(counters["last_level"], "OK");  // the matcher's diagnostics, from /diagnostics
  EXPECT_EQ(counters["errors"], 0);
  EXPECT_GE(counters["frames"].get<int>(), 1);
  EXPECT_TRUE(std::filesystem::exists(screenshot)) << shot.out;
  std::cout << "screenshot: " << screenshot << "\n";
}

// REP-105 from the ROS graph: a wheel-odometry node (lidar_driver's publish_odom_tf) owns
// odom -> base_link on /tf; the daemon takes its motion from there, the mount from the drive's URDF
// (and publishes the URDF's fixed joints on /tf_static), and publishes map -> odom. A Cyclone DDS
// peer hears /localized_pose, /tf and /tf_static with the right frames and stamps, and the tree it
// makes (map -> odom -> base_link) puts base_link where /localized_pose says.
TEST_F(DaemonEndToEnd, FramesFromTheRosGraphReachACyclonePeer) {
  const std::string bin = bin_dir();
  // On loopback only: the Cyclone peer listens on 127.0.0.1.
  const std::string domain = "ROS_LOCALHOST_ONLY=1 ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " ";
  const std::string params = dir_->file("odom_tf.param.yaml");
  std::ofstream(params) << "lidar_driver:\n  ros__parameters:\n    pcap: drive/packets.pcap\n    speed: 1.0\n    duration: 12\n"
                        << "    odometry_csv: drive/odom.csv\n    publish_odom_tf: true\n    reliable: true\n"
                        << "    wait_for_subscribers: 1\n";
  const std::string config = dir_->file("graph.yaml");
  std::ofstream(config) << "map: {pcd: map.pcd, resolution: 1.0}\n"
                        << "source: {type: topic, topic: /lidar_points, reliable: true}\n"
                        << "frames: {urdf: drive/robot.urdf, publish_tf: map_to_odom}\n"
                        << "odometry: {tf: true, wait_ms: 200}\n"
                        << "ground_truth: drive/ground_truth.tum\ninitial_pose: ground_truth\n"
                        << "filter: {leaf: 1.0, min_range: 2.0, max_range: 80}\nndt: {threads: 2}\n"
                        // A deep queue: on a slow or loaded machine the daemon falls behind the live
                        // replay and catches up after it, instead of dropping scans.
                        << "realtime: {queue: 300}\n"
                        << "output: {trajectory: graph.tum, report_json: graph.json, print_scans: false}\n";

  // What the test hears itself: the poses, the map -> odom stamps, and the whole tree.
  transport::Participant us(testing::loopback("tree_listener"));
  TransformBufferOptions history;
  history.history_s = 60;
  transport::TransformListener tree(us, history);
  std::mutex mutex;
  std::map<std::int64_t, Eigen::Isometry3d> poses;
  std::set<std::int64_t> map_to_odom;
  auto pose_reader = us.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
      "/localized_pose", transport::Qos::system_default(),
      [&](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const transport::ReceiveInfo&) {
        std::lock_guard lock(mutex);
        poses[transport::to_nanoseconds(m.header().stamp())] = transport::to_isometry(m.pose().pose());
      });
  auto tf_reader = us.reader<tf2_msgs::msg::TFMessage>(
      "/tf", transport::Qos::tf(), [&](const tf2_msgs::msg::TFMessage& m, const transport::ReceiveInfo&) {
        std::lock_guard lock(mutex);
        for (const auto& t : m.transforms())
          if (t.header().frame_id() == "map") map_to_odom.insert(transport::to_nanoseconds(t.header().stamp()));
      });

  const int daemon_pid = start_process(domain + cli("run --quiet --config " + config), dir_->file("graph.log"));
  FILE* peer = popen(testing::cyclone_peer_command("localizer", 60).c_str(), "r");
  ASSERT_NE(peer, nullptr);
  std::string heard;
  std::thread peer_reader([&] {
    char line[512];
    while (std::fgets(line, sizeof line, peer)) heard += line;
  });
  const auto driver = testing::run_command(domain + bin + "lidar_driver --params-file " + params);
  EXPECT_EQ(driver.status, 0) << driver.out;
  peer_reader.join();
  const int peer_status = pclose(peer);
  // Stop the daemon once it has answered every scan the driver published (it may still be working
  // through its queue).
  std::size_t published = 0;
  if (const auto at = driver.out.find("lidar_driver: "); at != std::string::npos)
    published = std::strtoul(driver.out.c_str() + at + 14, nullptr, 10);
  EXPECT_GT(published, 100u) << driver.out;
  auto answered = [&] {
    std::lock_guard lock(mutex);
    return poses.size();
  };
  for (int i = 0; i < 1200 && answered() < published; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  stop_process(daemon_pid);
  std::ifstream log_file(dir_->file("graph.log"));
  const std::string log((std::istreambuf_iterator<char>(log_file)), {});
  EXPECT_EQ(peer_status, 0) << heard;

  // The daemon: localized with the graph's odometry and the URDF's mount.
  std::ifstream report(dir_->file("graph.json"));
  ASSERT_TRUE(report) << log;
  const auto j = nlohmann::json::parse(report);
  EXPECT_EQ(j["processed"].get<std::size_t>(), published) << log;  // 12 s at 10 Hz, every scan
  EXPECT_EQ(j["dropped"].get<int>(), 0) << log;
  EXPECT_GE(j["tracking"].get<int>(), j["processed"].get<int>() - 3) << log;
  EXPECT_LE(j["ate_rmse"].get<double>(), 0.05) << log;
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3) << log;

  // The Cyclone peer: the URDF's mount on /tf_static, poses in map, map -> odom on /tf at the poses'
  // stamps, and never map -> base_link (odom -> base_link is the odometry's).
  const auto mount = io::fixed_joints(io::read_urdf(dir_->file("drive/robot.urdf"))).at(0).parent_from_child;
  char mount_line[128];
  std::snprintf(mount_line, sizeof mount_line, "tf_static base_link->velodyne sec=0 nanosec=0 x=%.6f y=%.6f z=%.6f",
                mount.translation().x(), mount.translation().y(), mount.translation().z());
  EXPECT_NE(heard.find(mount_line), std::string::npos) << heard;
  EXPECT_EQ(heard.find("tf map->base_link"), std::string::npos);
  std::set<std::string> pose_stamps;
  int peer_poses = 0, peer_map_to_odom = 0, odometry = 0;
  const std::regex pose_line(R"(pose frame=(\S+) (sec=\d+ nanosec=\d+))"), tf_line(R"(^tf (\S+)->(\S+) (sec=\d+ nanosec=\d+))");
  std::istringstream lines(heard);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, pose_line)) {
      EXPECT_EQ(m[1], "map");
      pose_stamps.insert(m[2]);
      ++peer_poses;
    } else if (std::regex_search(line, m, tf_line)) {
      if (m[1] == "map") {
        EXPECT_EQ(m[2], "odom") << line;
        EXPECT_TRUE(pose_stamps.count(m[3])) << line << ": no pose with this stamp came before it";
        ++peer_map_to_odom;
      } else if (m[1] == "odom") {
        EXPECT_EQ(m[2], "base_link") << line;
        ++odometry;
      }
    }
  }
  EXPECT_GE(peer_poses, 30);
  EXPECT_GE(peer_map_to_odom, 30);
  EXPECT_GT(odometry, 0);
  // The matcher's diagnostics on /diagnostics, as a diagnostic_aggregator reads them: OK while it
  // tracks, with Autoware's keys and the monitors'.
  const std::regex diagnostics_line(R"(diagnostics level=(\d) name=(.+?) message=(.*?) keys=(\S+))");
  int diagnostics_ok = 0;
  for (std::sregex_iterator m(heard.begin(), heard.end(), diagnostics_line), end; m != end; ++m) {
    if ((*m)[1] != "0") continue;
    ++diagnostics_ok;
    for (const char* key : {"execution_time_ms", "iterations", "oscillation_count", "nvtl", "transform_probability",
                            "skipping_publish_num", "sensor_delay_ms", "distance_since_map_update_m",
                            "error_ellipse_long_m", "error_ellipse", "pose_instability"})
      EXPECT_NE((*m)[4].str().find(key), std::string::npos) << key << " in " << (*m)[0];
  }
  EXPECT_GE(diagnostics_ok, 1) << heard;

  // The tree: map -> odom (ours) times odom -> base_link (the odometry's) is the published pose.
  std::lock_guard lock(mutex);
  std::size_t compared = 0;
  double worst = 0;
  for (const std::int64_t ns : map_to_odom) {
    std::string error;
    const auto t = tree.lookup("map", "base_link", static_cast<double>(ns) * 1e-9, &error);
    ASSERT_TRUE(t) << error;
    ASSERT_TRUE(poses.count(ns));
    worst = std::max(worst, (t->translation() - poses[ns].translation()).norm());
    ++compared;
  }
  EXPECT_GE(compared, 90u);
  EXPECT_LT(worst, 1e-4);
  std::cout << compared << " map -> base_link lookups against /localized_pose: worst " << worst << " m\n" << log;
}

// ---- Injected faults: the process keeps running, nothing accepted is lost, and no pose is reported
// as tracking while it is wrong by more than 0.3 m.

// The drive's capture rewritten: `each(datagram, writer)` writes what the new capture holds.
template <class Each>
void rewrite_capture(const std::string& from, const std::string& to, Each&& each) {
  io::PcapReader in(from);
  io::PcapWriter out(to);
  io::UdpDatagram d;
  while (in.next(d)) each(d, out);
}
// The test's configuration with another capture or trajectory file in place of the drive's.
std::string with_replaced(const std::string& path, const std::string& from, const std::string& to) {
  std::ifstream in(path);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find(from), from.size(), to);
  std::ofstream(path) << text;
  return path;
}

// The sensor goes silent for 5 s (no packet from 20 s to 25 s) and comes back: the rotation before
// the silence is cut there, the wheels dead-reckon across it, and the scans after it track again.
TEST_F(DaemonEndToEnd, TheSensorSilentForFiveSecondsTracksAgainAfter) {
  const Trajectory truth = io::read_tum(dir_->file("drive/ground_truth.tum"));
  const std::int64_t t0 = to_ns(truth.poses.front().t);
  std::size_t left_out = 0;
  rewrite_capture(dir_->file("drive/packets.pcap"), dir_->file("silent.pcap"), [&](const io::UdpDatagram& d, io::PcapWriter& w) {
    if (d.stamp_ns >= t0 + 20'000'000'000 && d.stamp_ns < t0 + 25'000'000'000) return void(++left_out);
    w.write(d.stamp_ns, d.src_ip, d.src_port, d.dst_ip, d.dst_port, d.payload);
  });
  EXPECT_GT(left_out, 7000u);  // 5 s of a VLP-32C's ~1,500 packets a second
  const auto j = run(with_replaced(config("silent", "ground_truth"), "drive/packets.pcap", "silent.pcap"));
  const int processed = j["processed"].get<int>();
  EXPECT_GE(processed, 545);  // 600 less the 50 of the silence, one cut short each side
  EXPECT_LE(processed, 551);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_GE(j["tracking"].get<int>(), processed - 3);
  EXPECT_LE(j["ate_median"].get<double>(), 0.05);
}

// Ten malformed datagrams to the sensor's port after every real one (truncated, oversized, empty,
// random bytes, a block's flag broken): each refused whole and counted by its reason, and the poses
// are those of the clean capture, to the bit.
TEST_F(DaemonEndToEnd, AFloodOfMalformedPacketsChangesNoPose) {
  std::mt19937 rng(7);
  std::vector<std::byte> bad;
  std::size_t real = 0;
  rewrite_capture(dir_->file("drive/packets.pcap"), dir_->file("flood.pcap"), [&](const io::UdpDatagram& d, io::PcapWriter& w) {
    w.write(d.stamp_ns, d.src_ip, d.src_port, d.dst_ip, d.dst_port, d.payload);
    if (d.payload.size() != 1206) return;
    ++real;
    for (int k = 0; k < 10; ++k) {
      bad.assign(d.payload.begin(), d.payload.end());
      switch (k % 5) {
        case 0: bad.resize(std::uniform_int_distribution<std::size_t>(1, 1205)(rng)); break;
        case 1: bad.resize(1206 + std::uniform_int_distribution<std::size_t>(1, 200)(rng)); break;
        case 2: bad.clear(); break;
        case 3: for (auto& b : bad) b = static_cast<std::byte>(rng()); break;
        default: bad[100 * std::uniform_int_distribution<std::size_t>(0, 11)(rng)] = std::byte{0}; break;  // a block's 0xFFEE
      }
      w.write(d.stamp_ns, d.src_ip, d.src_port, d.dst_ip, d.dst_port, bad);
    }
  });
  const auto clean = run(config("flood_clean", "ground_truth"));
  const auto j = run(with_replaced(config("flood", "ground_truth"), "drive/packets.pcap", "flood.pcap"));
  std::uint64_t skipped = 0;
  for (const auto& [reason, n] : j["skipped_packets"].items()) {
    std::printf("skipped: %llu %s\n", static_cast<unsigned long long>(n.get<std::uint64_t>()), reason.c_str());
    skipped += n.get<std::uint64_t>();
  }
  EXPECT_EQ(skipped, 10 * real);
  EXPECT_EQ(j["processed"], clean["processed"]);
  EXPECT_EQ(j["tracking"], clean["tracking"]);
  // The same poses, iterations and scores (the latency column is the machine's).
  const Trajectory flooded = io::read_tum(dir_->file("flood.tum")), reference = io::read_tum(dir_->file("flood_clean.tum"));
  ASSERT_EQ(flooded.poses.size(), reference.poses.size());
  for (std::size_t i = 0; i < flooded.poses.size(); ++i) {
    EXPECT_EQ(flooded.poses[i].t, reference.poses[i].t) << i;
    EXPECT_EQ(flooded.poses[i].pose.matrix(), reference.poses[i].pose.matrix()) << i;
    EXPECT_EQ(flooded.poses[i].extra[1], reference.poses[i].extra[1]) << i;  // iterations
    EXPECT_EQ(flooded.poses[i].extra[2], reference.poses[i].extra[2]) << i;  // NVTL
  }
}

// The trajectory file's disk is full from the start (/dev/full: every write fails with ENOSPC): said
// at the 1st, 10th, 100th lost pose, counted in the report, and the drive is localized as ever.
TEST_F(DaemonEndToEnd, TheTrajectoryDiskFullIsReportedAndLocalizationGoesOn) {
  const std::string path = with_replaced(config("disk_full", "ground_truth"), "disk_full.tum", "/dev/full");
  const auto r = testing::run_command("ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " " +
                                      cli("run --quiet --config " + path));
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(text(dir_->file("disk_full.json")));
  EXPECT_EQ(j["processed"], 600);
  EXPECT_GE(j["tracking"].get<int>(), 595);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
  EXPECT_EQ(j["trajectory_lost"], 600);  // every pose reported
  std::size_t said = 0;
  for (std::size_t at = 0; (at = r.out.find("No space left on device", at)) != std::string::npos; ++at) ++said;
  EXPECT_EQ(said, 3u) << r.out;  // the 1st, 10th and 100th
  EXPECT_NE(r.out.find("/dev/full: 1 poses not written"), std::string::npos) << r.out;
}

// A map of another place (the mirrored town), the drive started at its true coordinates. There is no
// right pose in this map, so every scan reported as tracking would be a wrong one: the daemon must
// say lost or low confidence throughout.
// Another place: the demo town in a mirror (x -> -x). Its streets are where the town's are, but its
// buildings stand mirrored, and no rigid motion takes a scan of the town onto them (a turned copy
// would be the same place in another frame: the search finds the car in it, rightly).
std::string write_mirrored_map(const testing::TempDir& dir) {
  PointCloud map = io::read_pcd(dir.file("map.pcd"));
  for (float& x : map.column<float>("x")) x = -x;
  io::write_pcd(dir.file("mirrored.pcd"), map, io::PcdData::Binary);
  return dir.file("mirrored.pcd");
}

TEST_F(DaemonEndToEnd, AMapOfAnotherPlaceIsNeverTracked) {
  write_mirrored_map(*dir_);
  const auto j = run(with_replaced(config("another_place", "ground_truth"), "map.pcd", "mirrored.pcd"));
  run(config("right_place", "ground_truth"));
  for (const char* name : {"right_place", "another_place"}) {  // the NVTL of the scans reported as tracking
    std::vector<double> nvtl;
    const Trajectory run_poses = io::read_tum(dir_->file(std::string(name) + ".tum"));
    for (const StampedPose& p : run_poses.poses)
      if (testing::tracking_in(run_poses, p)) nvtl.push_back(p.extra[2]);
    std::sort(nvtl.begin(), nvtl.end());
    if (!nvtl.empty())
      std::printf("%s: %zu tracking, NVTL p1 %.3f p10 %.3f median %.3f p90 %.3f\n", name, nvtl.size(), nvtl[nvtl.size() / 100],
                  nvtl[nvtl.size() / 10], nvtl[nvtl.size() / 2], nvtl[nvtl.size() * 9 / 10]);
  }
  EXPECT_EQ(j["processed"], 600);
  EXPECT_LE(j["tracking"].get<int>(), 0) << j.dump(2);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3);
}

// A scene of tests/runtime/scenes simulated into the test's folder: `map` (a PCD, made when
// missing) and a VLP-32C drive `name`_drive/ of `seconds` along `route` through `world`.
void simulate_scene(const testing::TempDir& dir, const std::string& name, const std::string& world,
                    const std::string& route, double seconds, const std::string& map) {
  if (!std::filesystem::exists(map)) {
    const auto m = testing::run_command(cli("sim map --world " + world + " --spacing 0.2 --out " + map));
    EXPECT_EQ(m.status, 0) << m.out;
  }
  const auto d = testing::run_command(cli("sim drive --world " + world + " --route " + route + " --sensor vlp32c --duration " +
                                          std::to_string(seconds) + " --out " + dir.file(name + "_drive")));
  EXPECT_EQ(d.status, 0) << d.out;
}

std::string scene(const std::string& file) { return std::string(NDTLOC_SOURCE_DIR) + "/tests/runtime/scenes/" + file; }

// A long symmetric corridor (160 m between two plain walls 8 m apart, a square with buildings at
// each end): inside it a scan fixes the pose across the corridor, never along it, and NDT slid
// 0.2 m a scan along it (33 m off at its end, every scan "tracking") until degenerate matches were
// refused. Now: lost while the walls are all it sees (the wheels dead-reckon), tracking at both
// ends, and no pose reported as tracking more than 0.3 m off.
TEST_F(DaemonEndToEnd, ALongSymmetricCorridorIsReportedLostNeverTrackedWrong) {
  simulate_scene(*dir_, "corridor", scene("corridor.world.yaml"), scene("corridor.route.yaml"), 34, dir_->file("corridor_map.pcd"));
  const auto j = run(config_of("corridor", "corridor_drive", "corridor_map.pcd"));
  EXPECT_EQ(j["processed"], 340);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.3) << j.dump(2);
  const Trajectory truth = io::read_tum(dir_->file("corridor_drive/ground_truth.tum"));
  int inside = 0, inside_tracked = 0, after = 0, after_tracked = 0, before = 0, before_tracked = 0;
  const Trajectory corridor = io::read_tum(dir_->file("corridor.tum"));
  for (const StampedPose& p : corridor.poses) {
    const auto at = pose_at(truth, p.t, 0.5, 1e-6);
    ASSERT_TRUE(at);
    const double x = at->translation().x();
    const bool tracking = testing::tracking_in(corridor, p);
    if (x < 20) ++before, before_tracked += tracking;
    if (x > 60 && x < 140) ++inside, inside_tracked += tracking;
    if (x > 180) ++after, after_tracked += tracking;
  }
  std::printf("corridor: tracked %d of %d before it, %d of %d in its middle 80 m, %d of %d after it\n", before_tracked,
              before, inside_tracked, inside, after_tracked, after);
  EXPECT_EQ(before_tracked, before);
  EXPECT_EQ(inside_tracked, 0);
  EXPECT_GE(after_tracked, after * 9 / 10);
  // Where it tracks, its covariance is not over-confident (issue 37: 98.6 % within here).
  EXPECT_GE(nees_of(*dir_, "corridor", "corridor_drive/ground_truth.tum").within_95, 0.9);
}

// Four trucks driving with the car (tests/runtime/scenes/trucks.yaml) hide about 60 % of its view
// for a 20 s drive east through the town: matches that slid up to 1.85 m were "tracking" until
// matches that do not pin the pose down were refused. Now: what is tracked is right (within 0.3 m),
// the rest is reported lost; the same drive without the trucks tracks every scan.
TEST_F(DaemonEndToEnd, TrucksHidingMostOfTheViewNeverGiveAWrongTrackingPose) {
  std::string world = ndtloc::text(std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/world.yaml");
  world.replace(world.find("boxes:\n"), 7, "boxes:\n" + ndtloc::text(scene("trucks.yaml")));
  std::ofstream(dir_->file("trucks.world.yaml")) << world;
  simulate_scene(*dir_, "trucks", dir_->file("trucks.world.yaml"), scene("straight.route.yaml"), 20, dir_->file("map.pcd"));
  simulate_scene(*dir_, "no_trucks", std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/world.yaml", scene("straight.route.yaml"),
                 20, dir_->file("map.pcd"));
  const auto occluded = run(config_of("trucks", "trucks_drive"));
  const auto clear = run(config_of("no_trucks", "no_trucks_drive"));
  std::printf("trucks: %d of %d tracked, worst tracked error %.3f m; without them %d of %d, %.3f m\n",
              occluded["tracking"].get<int>(), occluded["processed"].get<int>(),
              occluded["max_tracked_error_m"].get<double>(), clear["tracking"].get<int>(),
              clear["processed"].get<int>(), clear["max_tracked_error_m"].get<double>());
  EXPECT_EQ(occluded["processed"], 200);
  EXPECT_LE(occluded["max_tracked_error_m"].get<double>(), 0.3) << occluded.dump(2);
  EXPECT_LT(occluded["tracking"].get<int>(), 200);
  EXPECT_EQ(clear["tracking"], 200);
  EXPECT_LE(clear["max_tracked_error_m"].get<double>(), 0.1);
  // What is tracked carries a covariance that is not over-confident (100 % within on both here).
  EXPECT_GE(nees_of(*dir_, "trucks", "trucks_drive/ground_truth.tum").within_95, 0.9);
  EXPECT_GE(nees_of(*dir_, "no_trucks", "no_trucks_drive/ground_truth.tum").within_95, 0.9);
}

// The planar demo end to end: `ndtloc sim drive2d` through the indoor flat (a 270-degree LaserScan
// recording, its occupancy map), localized by `ndtloc run` with the bundled 2-D configuration
// (ndt.mode: 2d, the map's YAML + PGM) as fast as it can: every scan tracked, close to the truth.
// The planar drive of maps/indoor (sim drive2d), made once for the tests that use it.
void simulate_planar_drive(const testing::TempDir& dir) {
  if (std::filesystem::exists(dir.file("indoor/scans.mcap"))) return;
  const std::string indoor = std::string(NDTLOC_SOURCE_DIR) + "/maps/indoor/";
  const auto d = testing::run_command(cli("sim drive2d --quiet --world " + indoor + "world.yaml --route " + indoor +
                                          "route.yaml --out " + dir.file("indoor")));
  ASSERT_EQ(d.status, 0) << d.out;
}

TEST_F(DaemonEndToEnd, APlanarDriveIsLocalizedInItsOccupancyMap) {
  const std::string indoor = std::string(NDTLOC_SOURCE_DIR) + "/maps/indoor/";
  simulate_planar_drive(*dir_);
  std::string c = std::regex_replace(ndtloc::text(indoor + "config.yaml"), std::regex("\\.\\./\\.\\./build/indoor/"),
                                     dir_->file("indoor") + "/");
  c = std::regex_replace(c, std::regex("speed: 1\\.0"), "speed: 0");
  c = std::regex_replace(c, std::regex("trajectory: .*"), "trajectory: indoor.tum");
  c = std::regex_replace(c, std::regex("report_json: .*"), "report_json: indoor.json");
  std::ofstream(dir_->file("indoor.yaml")) << c;
  const auto j = run(dir_->file("indoor.yaml"));
  std::printf("planar drive: %d of %d scans tracked, ATE %.4f m, worst tracked %.4f m, yaw %.3f deg\n", j["tracking"].get<int>(),
              j["processed"].get<int>(), j["ate_rmse"].get<double>(), j["max_tracked_error_m"].get<double>(),
              j["yaw_rmse_deg"].get<double>());
  EXPECT_GT(j["processed"].get<int>(), 200);
  EXPECT_EQ(j["dropped"], 0);
  EXPECT_EQ(j["tracking"], j["processed"]) << j.dump(2);
  EXPECT_LE(j["ate_rmse"].get<double>(), 0.05) << j.dump(2);
  EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.1);
}

// ndt_scanmatcher with ndt.mode: 2d: the planar drive's recording played over DDS (`ndtloc bag play`:
// /scan as sensor_msgs/LaserScan, /odom, the scanner's mount on /tf_static), /map from pointcloud_map_loader
// (the flat's survey map, a 3-D PCD) sliced at the scanner's height: the poses follow the truth.
TEST_F(DaemonEndToEnd, TheScanmatcherIn2dTracksALaserScanTopic) {
  simulate_planar_drive(*dir_);
  const std::string world = std::string(NDTLOC_SOURCE_DIR) + "/maps/indoor/world.yaml";
  const auto m = testing::run_command(cli("sim map --world " + world + " --spacing 0.05 --out " + dir_->file("indoor_map.pcd")));
  ASSERT_EQ(m.status, 0) << m.out;
  const std::string bin = bin_dir(), params = dir_->file("nodes2d.param.yaml");
  std::ofstream(params) << "pointcloud_map_loader:\n  ros__parameters:\n    pcd_paths: [indoor_map.pcd]\n"
                           "ndt_scanmatcher:\n  ros__parameters:\n    ndt: {mode: 2d, threads: 2}\n"
                           "    map: {cell: 0.5, z_min: 0.2, z_max: 0.4}\n    input_topic: /scan\n    odometry: {topic: /odom}\n"
                           "    ground_truth: indoor/ground_truth.tum\n    initial_pose: ground_truth\n"
                           "    output: {trajectory: nodes2d.tum}\n    realtime: {queue: 300}\n";
  const std::string domain = "ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " ";
  auto start = [&](const std::string& node) {
    return start_process(domain + bin + node + " --params-file " + params, dir_->file(node + "_2d.log"));
  };
  const int map_pid = start("pointcloud_map_loader"), matcher_pid = start("ndt_scanmatcher");
  auto matcher_log = [&] {
    std::ifstream l(dir_->file("ndt_scanmatcher_2d.log"));
    return std::string((std::istreambuf_iterator<char>(l)), {});
  };
  for (int i = 0; i < 1200 && matcher_log().find("2-D cells") == std::string::npos; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_NE(matcher_log().find("2-D cells"), std::string::npos) << matcher_log();
  const auto play = testing::run_command(domain + cli("bag play --wait 5 " + dir_->file("indoor/scans.mcap")));
  EXPECT_EQ(play.status, 0) << play.out;
  std::this_thread::sleep_for(std::chrono::seconds(1));
  stop_process(matcher_pid), stop_process(map_pid);
  const Trajectory poses = io::read_tum(dir_->file("nodes2d.tum"));
  const Trajectory truth = io::read_tum(dir_->file("indoor/ground_truth.tum"));
  ASSERT_GE(poses.poses.size(), 200u) << matcher_log();
  double worst = 0, sum = 0;
  std::size_t tracked = 0;
  for (const StampedPose& p : poses.poses) {
    const auto at = pose_at(truth, p.t, 0.05);
    ASSERT_TRUE(at);
    if (!testing::tracking_in(poses, p)) continue;
    ++tracked;
    const double e = (p.pose.translation() - at->translation()).head<2>().norm();
    worst = std::max(worst, e), sum += e;
  }
  std::printf("ndt_scanmatcher 2-D: %zu of %zu poses tracking, mean error %.4f m, worst %.4f m\n", tracked,
              poses.poses.size(), sum / static_cast<double>(std::max<std::size_t>(1, tracked)), worst);
  EXPECT_GE(tracked, poses.poses.size() * 95 / 100) << matcher_log();
  EXPECT_LE(worst, 0.1);
}

// The node pipeline under faults: 8 s into the drive the voxel_filter is killed (SIGKILL: a DDS
// peer dying mid-stream, its participant never saying goodbye) and started again 3 s later; at 18 s
// pointcloud_map_loader is restarted with a map of another place (the mirrored town), which /map now
// latches. The matcher runs on throughout: tracking again once the filter is back (the wheels
// dead-reckon the gap), and once it has the other map, never tracking again; no pose reported as
// tracking is more than 0.3 m off.
TEST_F(DaemonEndToEnd, APeerDyingAndAnotherMapRepublishedNeverGiveAWrongTrackingPose) {
  const std::string bin = bin_dir(), params = dir_->file("faults.param.yaml"), other = dir_->file("other_map.param.yaml");
  std::string faults_params = pipeline_params("    pcd_paths: [map.pcd]\n", "", "faults.tum");
  faults_params.replace(faults_params.find("duration: 15"), 12, "duration: 30");
  std::ofstream(params) << faults_params;
  write_mirrored_map(*dir_);
  std::ofstream(other) << pipeline_params("    pcd_paths: [mirrored.pcd]\n", "", "unused.tum");
  const std::string domain = "ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " ";
  auto start = [&](const std::string& node, const std::string& file, const std::string& log) {
    return start_process(domain + bin + node + " --params-file " + file, dir_->file(log));
  };
  int map_pid = start("pointcloud_map_loader", params, "loader.log");
  int filter_pid = start("voxel_filter", params, "filter.log");
  const int matcher_pid = start("ndt_scanmatcher", params, "ndt_scanmatcher.log");
  auto maps_built = [&] {
    const std::string l = ndtloc::text(dir_->file("ndt_scanmatcher.log"));
    std::size_t n = 0;
    for (std::size_t at = 0; (at = l.find("ndt_scanmatcher: map of", at)) != std::string::npos; ++at) ++n;
    return n;
  };
  for (int i = 0; i < 1200 && maps_built() < 1; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  ASSERT_EQ(maps_built(), 1u);
  std::thread faults([&] {
    std::this_thread::sleep_for(std::chrono::seconds(8));
    std::system(("kill -KILL " + std::to_string(filter_pid)).c_str());
    std::this_thread::sleep_for(std::chrono::seconds(3));
    filter_pid = start("voxel_filter", params, "filter_again.log");
    std::this_thread::sleep_for(std::chrono::seconds(7));
    stop_process(map_pid);
    map_pid = start("pointcloud_map_loader", other, "loader_other.log");
  });
  const auto driver = testing::run_command(domain + bin + "lidar_driver --params-file " + params);
  faults.join();
  EXPECT_EQ(driver.status, 0) << driver.out;
  std::this_thread::sleep_for(std::chrono::seconds(2));
  stop_process(filter_pid), stop_process(matcher_pid), stop_process(map_pid);
  const std::string matcher_log = ndtloc::text(dir_->file("ndt_scanmatcher.log"));
  EXPECT_EQ(maps_built(), 2u) << matcher_log;

  const Trajectory truth = io::read_tum(dir_->file("drive/ground_truth.tum"));
  const Trajectory estimate = io::read_tum(dir_->file("faults.tum"));
  const double t0 = truth.poses.front().t;
  // The filter's absence: the longest stretch without a pose.
  double gap = 0, gap_end = 0, worst = 0, worst_at = 0;
  for (std::size_t i = 1; i < estimate.poses.size(); ++i)
    if (const double d = estimate.poses[i].t - estimate.poses[i - 1].t; d > gap) gap = d, gap_end = estimate.poses[i].t;
  int before = 0, tracked_after_gap = 0, tracked_last = 0;
  for (const StampedPose& p : estimate.poses) {
    const bool tracking = testing::tracking_in(estimate, p);
    const auto at = pose_at(truth, p.t, 0.5, 1e-6);
    ASSERT_TRUE(at);
    if (const double e = (at->translation() - p.pose.translation()).norm(); tracking && e > worst) worst = e, worst_at = p.t - t0;
    if (p.t < gap_end - gap) ++before;
    if (p.t >= gap_end && p.t < gap_end + 4 && tracking) ++tracked_after_gap;
    if (p.t - t0 > 26 && tracking) ++tracked_last;
  }
  // The restarted filter's own account (its first clouds may come before any odometry to deskew them).
  const std::string again = ndtloc::text(dir_->file("filter_again.log"));
  const std::size_t at = again.find(" clouds published");
  const std::size_t line = at == std::string::npos ? at : again.rfind('\n', at) + 1;  // npos + 1 == 0: the first line
  const std::string summary = at == std::string::npos ? "?" : again.substr(line, again.find('\n', at) - line);
  std::printf("faults: %d poses before the kill, none for %.1f s, %d tracked in the 4 s after, %d tracked after 26 s, "
              "worst tracked %.3f m (%.1f s in); the filter again: %s\n", before, gap, tracked_after_gap, tracked_last,
              worst, worst_at, summary.c_str());
  EXPECT_GE(before, 40);
  EXPECT_GE(gap, 1.5);               // 3 s gone, less the scans it had and the time to be found again
  EXPECT_GE(tracked_after_gap, 36);  // tracking again at once
  EXPECT_EQ(tracked_last, 0) << matcher_log;
  EXPECT_LE(worst, 0.3) << again << matcher_log;
}

// ---- Faults the monitors must flag (matcher_diagnostics.hpp): within 200 ms of the first data that
// shows them, and never on the clean drive before.

// The drive's scans as they are where, from `fault_s` into the drive on, the world the sensor sees no
// longer sits where the map has it: `fault` applied to the base_link poses the sensor is simulated
// from, the wheels and the ground truth the drive's own. Each scan ends on a tenth of a second, so
// the first scan showing the fault ends 0.1 s after fault_s.
struct FaultRun {
  std::vector<std::pair<double, std::string>> alarms;  // (seconds into the drive, the scan's line) of each WARN or ERROR
  nlohmann::json report;
};

template <class Fault>
FaultRun run_fault(testing::TempDir& dir, const std::string& name, double fault_s, Fault&& fault) {
  const Trajectory truth = io::read_tum(dir.file("drive/ground_truth.tum"));
  const double t0 = truth.poses.front().t;
  Trajectory faulty;
  for (const StampedPose& p : truth.poses)
    faulty.poses.push_back({p.t, p.t - t0 >= fault_s ? fault(p.pose) : p.pose, {}});
  io::write_tum(dir.file(name + ".tum"), faulty);
  const std::string world = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/world.yaml";
  const auto sim = testing::run_command(cli("sim drive --world " + world + " --trajectory " + dir.file(name + ".tum") +
                                            " --duration " + std::to_string(fault_s + 5) + " --out " + dir.file(name)));
  EXPECT_EQ(sim.status, 0) << sim.out;
  const std::string path = dir.file(name + ".yaml");
  std::ofstream(path) << "map: {pcd: map.pcd, resolution: 1.0}\n"
                      << "source: {type: pcap, pcap: " << name << "/packets.pcap, speed: 0}\n"
                      << "frames: {extrinsics: drive/extrinsics.yaml}\n"
                      << "ground_truth: drive/ground_truth.tum\ninitial_pose: ground_truth\n"
                      << "odometry: {csv: drive/odom.csv}\nimu: {csv: drive/imu.csv}\n"
                      << "filter: {leaf: 1.0, min_range: 2.0, max_range: 80}\nndt: {threads: 2}\n"
                      << "output: {trajectory: " << name << "_estimate.tum, report_json: " << name << ".json}\n";
  const auto r = testing::run_command("ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " " +
                                      cli("run --config " + path));
  EXPECT_EQ(r.status, 0) << r.out;
  FaultRun out;
  std::istringstream lines(r.out);
  const std::regex alarm(R"(^(\d+\.\d+) .*\[(WARN|ERROR)[^\]]*\]$)");
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (std::regex_search(line, m, alarm)) out.alarms.emplace_back(std::stod(m[1]) - t0, line);
  }
  out.report = nlohmann::json::parse(std::ifstream(dir.file(name + ".json")));
  return out;
}

// The first alarm is within 200 ms of the fault, and there is none before it.
void expect_flagged_in_time(const FaultRun& run, double fault_s) {
  ASSERT_FALSE(run.alarms.empty());
  const auto& [first, line] = run.alarms.front();
  EXPECT_GT(first, fault_s) << "a false alarm before the fault: " << line;
  EXPECT_LE(first, fault_s + 0.2 + 1e-6) << line;
  std::printf("flagged %.0f ms after the fault: %s\n", (first - fault_s) * 1e3, line.c_str());
}

// The map 0.5 m off the world from 20 s on (a tile misplaced, a survey's seam): the match off the
// wheels' motion is refused at once (ERROR: lost), and when the search then places the scans where the
// map has them, the pose instability monitor sees a jump the wheels did not make.
TEST_F(DaemonEndToEnd, AMapShiftedHalfAMetreIsFlaggedWithinTwoHundredMilliseconds) {
  const FaultRun run = run_fault(*dir_, "shifted", 20.0, [](const Eigen::Isometry3d& p) {
    return Eigen::Translation3d(0.5, 0, 0) * p;
  });
  expect_flagged_in_time(run, 20.0);
  EXPECT_GE(run.report["monitors"]["pose_instability"]["error"].get<int>(), 1) << run.report.dump();
}

// The sensor turned 2 degrees in its mount at 20 s (knocked): its scans say base_link turned where
// the gyro and the wheels say it did not.
TEST_F(DaemonEndToEnd, ASensorTurnedTwoDegreesInItsMountIsFlaggedWithinTwoHundredMilliseconds) {
  const FaultRun run = run_fault(*dir_, "turned", 20.0, [](const Eigen::Isometry3d& p) {
    return p * Eigen::AngleAxisd(2 * M_PI / 180, Eigen::Vector3d::UnitZ());
  });
  expect_flagged_in_time(run, 20.0);
}

// A wrong /initialpose to a daemon tracking in real time (an operator's click 15 m and 40 degrees
// off): the scans matched from there are flagged at once - the first alarm within 200 ms of data
// after the scan that was in hand when the pose came, and none before it.
TEST_F(DaemonEndToEnd, AWrongInitialPoseOverDdsIsFlaggedWithinTwoHundredMilliseconds) {
  const std::string path = config("wrong_click", "ground_truth");
  {
    std::string yaml = text(path);
    yaml.replace(yaml.find("speed: 0"), 8, "speed: 1");
    std::ofstream(path) << yaml;
  }
  transport::Participant us(testing::loopback("rviz"));
  auto click = us.writer<geometry_msgs::msg::PoseWithCovarianceStamped>("/initialpose", transport::Qos::system_default());
  std::mutex mutex;
  double newest = 0;  // the newest pose's stamp heard on /localized_pose
  Eigen::Isometry3d newest_pose = Eigen::Isometry3d::Identity();
  auto poses = us.reader<geometry_msgs::msg::PoseWithCovarianceStamped>(
      "/localized_pose", transport::Qos::system_default(),
      [&](const geometry_msgs::msg::PoseWithCovarianceStamped& m, const transport::ReceiveInfo&) {
        std::lock_guard lock(mutex);
        newest = from_ns(transport::to_nanoseconds(m.header().stamp()));
        newest_pose = transport::to_isometry(m.pose().pose());
      });
  const std::string log = dir_->file("wrong_click.log");
  const int daemon = start_process("ROS_LOCALHOST_ONLY=1 ROS_DOMAIN_ID=" + std::to_string(testing::test_domain_id()) + " " +
                                       cli("run --config " + path),
                                   log);
  const Trajectory truth = io::read_tum(dir_->file("drive/ground_truth.tum"));
  const double t0 = truth.poses.front().t;
  const auto heard = [&] {
    std::lock_guard lock(mutex);
    return newest;
  };
  for (int i = 0; i < 600 && heard() < t0 + 8; ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  ASSERT_GE(heard(), t0 + 8) << text(log);
  geometry_msgs::msg::PoseWithCovarianceStamped wrong;
  wrong.header().frame_id("map");
  double anchor = 0;
  {
    std::lock_guard lock(mutex);
    anchor = newest;
    wrong.pose().pose(transport::to_pose(newest_pose * pose_from_vector((Vector6d() << 15, -4, 0, 0, 0, 40 * M_PI / 180).finished())));
  }
  click.write(wrong);
  std::this_thread::sleep_for(std::chrono::seconds(2));
  stop_process(daemon);
  const std::string said = text(log);
  const std::regex alarm(R"(^(\d+\.\d+) .*\[(WARN|ERROR)[^\]]*\]$)");
  std::optional<double> first;
  std::istringstream lines(said);
  for (std::string line; std::getline(lines, line);) {
    std::smatch m;
    if (!std::regex_search(line, m, alarm)) continue;
    const double t = std::stod(m[1]);
    EXPECT_GT(t, anchor) << "an alarm before the click: " << line;
    if (!first && t > anchor) first = t;
  }
  ASSERT_TRUE(first) << said.substr(said.size() > 4000 ? said.size() - 4000 : 0);
  // The scan in hand when the click came is matched from before it; the next one from the click.
  EXPECT_LE(*first - anchor, 0.3 + 1e-6);
  std::printf("a wrong /initialpose flagged %.0f ms of data after the last pose before it\n", (*first - anchor) * 1e3);
}

}  // namespace
}  // namespace ndtloc
