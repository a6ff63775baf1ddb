// Recorded data through the command line as a user runs it: bag info and convert on the shared
// recordings, a map built from a real keyframe sequence and the sequence localized in it (from its
// PCD folder, as KITTI .bin scans, and from an MCAP of PointCloud2 messages), eval of KITTI poses.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "ndtloc/core/stamp.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/io/scan_folder.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

testing::CommandResult run(const std::string& args) { return testing::run_command(std::string(NDTLOC_CLI) + " " + args); }

nlohmann::json run_json(const std::string& args) {
  const auto r = testing::run_command(std::string(NDTLOC_CLI) + " " + args + " 2>/dev/null");
  EXPECT_EQ(r.status, 0) << args << "\n" << r.out;
  try {
    return nlohmann::json::parse(r.out);
  } catch (const std::exception& e) {
    ADD_FAILURE() << args << ": not JSON: " << r.out;
    return {};
  }
}

std::string keyframes_config() { return std::string(NDTLOC_SOURCE_DIR) + "/packaging/config/keyframes.yaml"; }

TEST(BagCli, InfoJsonOfTheHuskyBag) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto j = run_json("bag info --json " + (data / "bags/ros1/robot_localization_test1.bag").string());
  EXPECT_EQ(j["storage"], "ros1");
  EXPECT_EQ(j["messages"], 16806);
  EXPECT_NEAR(j["duration_s"].get<double>(), 395.3, 0.05);
  EXPECT_EQ(j["start_ns"], 1432235498025043042);
  ASSERT_EQ(j["topics"].size(), 3u);
  EXPECT_EQ(j["topics"][0]["name"], "/imu/data");
  EXPECT_EQ(j["topics"][0]["type"], "sensor_msgs/Imu");
  EXPECT_EQ(j["topics"][0]["count"], 11865);
  EXPECT_EQ(j["topics"][2]["count"], 989);
}

TEST(BagCli, ConvertThenInfoKeepsTheCounts) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  testing::TempDir dir;
  const auto c = run_json("bag convert --json " + (data / "bags/rosbag2/nebula_vlp16").string() + " " + dir.file("v.mcap"));
  EXPECT_EQ(c["messages"], 4);
  const auto j = run_json("bag info --json " + dir.file("v.mcap"));
  EXPECT_EQ(j["storage"], "mcap");
  EXPECT_EQ(j["topics"][0]["type"], "velodyne_msgs/msg/VelodyneScan");
  EXPECT_EQ(j["end_ns"], 1673400472138016708);
}

TEST(BagCli, UnreadableInputNamesTheFile) {
  testing::TempDir dir;
  std::ofstream(dir.file("x.mcap")) << "not a recording";
  const auto r = run("bag info " + dir.file("x.mcap"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find(dir.file("x.mcap") + ": byte 0"), std::string::npos) << r.out;
}

struct Kaist {
  std::filesystem::path dir;
  std::string scans() const { return (dir / "scans").string(); }
  std::string poses() const { return (dir / "poses_kitti.txt").string(); }
};

nlohmann::json localize(const Kaist& k, const std::string& map, const std::string& source, const std::string& out) {
  return run_json("localize --json --config " + keyframes_config() + " --map " + map + " " + source + " --initial-from " +
                  k.poses() + " --trajectory " + out + " --reference " + k.poses() + " --reference-times " +
                  (k.dir / "times.txt").string());
}

// Keyframes tracked, ATE <= 0.10 m against the SLAM poses (themselves good to a few cm), with the map
// from all keyframes and from every other one. Of the odd keyframes (not in the map of every other
// one), two are refused by the bar a match from an uncertain prediction must clear (issue 35 wants
// them back); what is tracked is within 0.15 m.
TEST(LocalizeCli, RealOusterKeyframesTrackedInTheirOwnMap) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const Kaist k{data / "sequences/mulran_kaist03"};
  testing::TempDir dir;
  for (int every : {1, 2}) {
    SCOPED_TRACE("every " + std::to_string(every));
    const std::string map = dir.file("map" + std::to_string(every) + ".pcd");
    const auto b = run_json("map build --json --scans " + k.scans() + " --poses " + k.poses() + " --leaf 0.2 --every " +
                            std::to_string(every) + " --out " + map);
    EXPECT_EQ(b["scans"], every == 1 ? 21 : 11);
    const auto j = localize(k, map, "--scans " + k.scans(), dir.file("est.tum"));
    EXPECT_GE(j["tracking"].get<int>(), every == 1 ? 21 : 19);
    EXPECT_EQ(j["matched"], 21);
    EXPECT_LE(j["ate_rmse"].get<double>(), 0.10);
    EXPECT_LE(j["max_tracked_error_m"].get<double>(), 0.15);
    // eval reads the same KITTI reference to the same numbers.
    const auto e = run_json("eval --json --estimate " + dir.file("est.tum") + " --reference " + k.poses() +
                            " --reference-format kitti --reference-times " + (k.dir / "times.txt").string());
    EXPECT_NEAR(e["ate_rmse"].get<double>(), j["ate_rmse"].get<double>(), 1e-5);  // TUM keeps micrometres
  }
}

// The same keyframes as KITTI .bin files, and as PointCloud2 messages in an MCAP: the same poses.
TEST(LocalizeCli, KittiBinFolderAndMcapCloudsGiveTheSamePoses) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const Kaist k{data / "sequences/mulran_kaist03"};
  testing::TempDir dir;
  const std::string map = dir.file("map.pcd");
  ASSERT_EQ(run("map build --scans " + k.scans() + " --poses " + k.poses() + " --out " + map).status, 0);
  const io::ScanFolder folder = io::read_scan_folder(k.scans());
  std::filesystem::create_directories(dir.path() / "bin");
  std::filesystem::copy_file(k.dir / "times.txt", dir.path() / "bin/times.txt");
  {
    io::McapWriter mcap(dir.file("clouds.mcap"));
    const auto ch = mcap.add_channel({"/points", "sensor_msgs/msg/PointCloud2", io::msg::ros2msg_definition(io::msg::Type::PointCloud2)});
    std::vector<std::byte> bytes;
    for (std::size_t i = 0; i < folder.files.size(); ++i) {
      const PointCloud cloud = io::read_pcd(folder.files[i]);
      // KITTI records: x y z intensity float32.
      char name[32];
      std::snprintf(name, sizeof name, "%06zu.bin", i);
      std::ofstream bin(dir.path() / "bin" / name, std::ios::binary);
      std::vector<float> rec(4 * cloud.size());
      for (std::size_t f = 0; f < 4; ++f) {
        const auto col = cloud.column<float>(cloud.fields()[f].name);
        for (std::size_t p = 0; p < cloud.size(); ++p) rec[4 * p + f] = col[p];
      }
      bin.write(reinterpret_cast<const char*>(rec.data()), static_cast<std::streamsize>(rec.size() * 4));
      io::msg::PointCloud2 m;
      m.header = {to_ns(folder.times[i]), "base_link"};
      for (std::uint32_t f = 0; f < 4; ++f) m.fields.push_back({cloud.fields()[f].name, 4 * f, 7, 1});
      m.layout.width = static_cast<std::uint32_t>(cloud.size());
      m.layout.height = 1;
      m.layout.point_step = 16;
      m.layout.row_step = static_cast<std::uint32_t>(16 * cloud.size());
      m.layout.data = std::as_bytes(std::span(rec));
      io::msg::encode(m, io::MessageEncoding::Cdr, bytes);
      mcap.write(ch, to_ns(folder.times[i]), to_ns(folder.times[i]), bytes);
    }
    mcap.close();
  }
  localize(k, map, "--scans " + k.scans(), dir.file("pcd.tum"));
  const auto bin = localize(k, map, "--scans " + dir.file("bin"), dir.file("bin.tum"));
  const auto bag = localize(k, map, "--bag " + dir.file("clouds.mcap") + " --cloud-topic /points", dir.file("bag.tum"));
  EXPECT_EQ(bin["tracking"], 21);
  EXPECT_EQ(bag["tracking"], 21);
  const auto a = io::read_tum(dir.file("pcd.tum")), b = io::read_tum(dir.file("bin.tum")), c = io::read_tum(dir.file("bag.tum"));
  ASSERT_EQ(a.poses.size(), 21u);
  ASSERT_EQ(b.poses.size(), 21u);
  ASSERT_EQ(c.poses.size(), 21u);
  for (std::size_t i = 0; i < 21; ++i) {
    EXPECT_TRUE(a.poses[i].pose.isApprox(b.poses[i].pose, 1e-12)) << i;
    EXPECT_TRUE(a.poses[i].pose.isApprox(c.poses[i].pose, 1e-12)) << i;
    EXPECT_NEAR(a.poses[i].t, c.poses[i].t, 1e-6);
  }
}

TEST(Datasets, KittiPosesTimesAndBinsAreCheckedAndNamed) {
  testing::TempDir dir;
  std::ofstream(dir.file("poses.txt")) << "1 0 0 1 0 1 0 2 0 0 1 3\n1 0 0 4 0 1 0 5 0 0 1 6\n";
  std::ofstream(dir.file("times.txt")) << "# seconds\n10.0\n10.5\n";
  const auto t = io::read_kitti_poses(dir.file("poses.txt"), io::read_times(dir.file("times.txt")));
  ASSERT_EQ(t.poses.size(), 2u);
  EXPECT_DOUBLE_EQ(t.poses[1].t, 10.5);
  EXPECT_TRUE(t.poses[1].pose.translation().isApprox(Eigen::Vector3d(4, 5, 6)));
  std::ofstream(dir.file("short.txt")) << "1 0 0 1 0 1 0 2 0 0 1\n";
  EXPECT_THROW(io::read_kitti_poses(dir.file("short.txt"), {}), io::TrajectoryError);
  try {
    io::read_kitti_poses(dir.file("poses.txt"), std::vector<double>{1.0});
    ADD_FAILURE();
  } catch (const io::TrajectoryError& e) {
    EXPECT_NE(std::string(e.what()).find("more poses than the 1 times"), std::string::npos) << e.what();
  }
  std::ofstream(dir.file("back.txt")) << "2\n1\n";
  EXPECT_THROW(io::read_times(dir.file("back.txt")), io::TrajectoryError);
  std::ofstream(dir.file("x.bin"), std::ios::binary) << "0123456789";
  try {
    io::read_kitti_bin(dir.file("x.bin"));
    ADD_FAILURE();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("16-byte"), std::string::npos) << e.what();
  }
  std::filesystem::create_directories(dir.path() / "seq");
  std::ofstream(dir.path() / "seq/000000.bin", std::ios::binary).write("0123456789abcdef", 16);
  std::ofstream(dir.path() / "seq/times.txt") << "1\n2\n";
  EXPECT_THROW(io::read_scan_folder((dir.path() / "seq").string()), std::runtime_error);  // 1 scan, 2 times
}

}  // namespace
}  // namespace ndtloc

namespace ndtloc {
namespace {

// `ndtloc fuse` as robot_localization's users would run it on its own test bag and files.
TEST(FuseCli, HuskyBagJsonAndTrajectory) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  testing::TempDir dir;
  const auto d = data / "bags/ros1";
  const auto j = run_json("fuse --bag " + (d / "robot_localization_test1.bag").string() + " --params-file " +
                          (d / "robot_localization_test1_ukf.yaml").string() +
                          " --static-tf '0 -0.3 0.52 -1.5707963267948966 0 1.5707963267948966 base_link imu_link' --out " +
                          dir.file("filtered.tum") + " --json");
  EXPECT_EQ(j["filter"], "ukf");
  EXPECT_EQ(j["node"], "test_ukf_localization_node_bag1_ukf");
  const Eigen::Vector3d final(j["final"]["x"].get<double>(), j["final"]["y"].get<double>(), j["final"]["z"].get<double>());
  EXPECT_LT((final - Eigen::Vector3d(-39.7333, -76.9820, -2.4427)).norm(), 1.2910);
  EXPECT_EQ(j["messages"]["odom0"]["received"], 3952);
  EXPECT_EQ(j["messages"]["imu0"]["received"], 11865);
  for (const char* key : {"used", "rejected", "late", "too_old", "bad_stamp", "invalid", "no_transform", "malformed"})
    EXPECT_TRUE(j["messages"]["imu0"].contains(key)) << key;
  // The trajectory: one TUM line per estimate, ending at the final position.
  const Trajectory t = io::read_poses(dir.file("filtered.tum"), io::PoseFormat::Tum);
  EXPECT_EQ(t.poses.size(), j["outputs"].get<std::size_t>());
  ASSERT_FALSE(t.poses.empty());
  EXPECT_LT((t.poses.back().pose.translation() - final).norm(), 1e-6);

  // Without the IMU's mounting every IMU reading is refused for want of a transform, and said so.
  const auto no_tf = run_json("fuse --bag " + (d / "robot_localization_test1.bag").string() + " --params-file " +
                              (d / "robot_localization_test1_ekf.yaml").string() + " --json");
  EXPECT_EQ(no_tf["messages"]["imu0"]["no_transform"], 11865);
  EXPECT_EQ(no_tf["messages"]["imu0"]["used"], 0);
}

TEST(FuseCli, BadParameterFilesAreNamed) {
  testing::TempDir dir;
  {
    std::ofstream f(dir.file("bad.yaml"));
    f << "my_ekf:\n  ros__parameters:\n    odom0: /odom\n    odom0_config: [true, false]\n    frequncy: 30\n";
  }
  const auto r = run("fuse --bag " + dir.file("missing.bag") + " --params-file " + dir.file("bad.yaml") + " 2>&1");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("odom0_config"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("15 booleans"), std::string::npos) << r.out;
  {
    std::ofstream f(dir.file("typo.yaml"));
    f << "my_ekf:\n  ros__parameters:\n    odom0: /odom\n    frequncy: 30\n";
  }
  const auto typo = run("fuse --bag " + dir.file("missing.bag") + " --params-file " + dir.file("typo.yaml") + " 2>&1");
  EXPECT_NE(typo.status, 0);  // the bag is missing
  EXPECT_NE(typo.out.find("unknown parameter 'frequncy'"), std::string::npos) << typo.out;
  EXPECT_NE(typo.out.find("missing.bag"), std::string::npos) << typo.out;
}

}  // namespace
}  // namespace ndtloc
