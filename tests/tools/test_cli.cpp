// The ndtloc command line as a user runs it.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include <nlohmann/json.hpp>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/io/urdf.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using CliResult = testing::CommandResult;

CliResult run(const std::string& args) { return testing::run_command(std::string(NDTLOC_CLI) + " " + args); }

TEST(Cli, PcdInfoJson) {
  testing::TempDir dir;
  const PointCloud cloud = testing::make_all_types_cloud(5, 2, 3, true);
  io::write_pcd(dir.file("c.pcd"), cloud, io::PcdData::BinaryCompressed);
  const CliResult r = run("pcd info --json " + dir.file("c.pcd"));
  ASSERT_EQ(r.status, 0) << r.out;
  for (const char* key : {"\"points\":10", "\"width\":5", "\"height\":2", "\"data\":\"binary_compressed\"",
                          "\"fields\":[{\"name\":\"x\",\"size\":4,\"type\":\"F\",\"count\":1}",
                          "{\"name\":\"normal\",\"size\":4,\"type\":\"F\",\"count\":3}",
                          "{\"name\":\"i64\",\"size\":8,\"type\":\"I\",\"count\":1}",
                          "\"viewpoint\":{\"origin\":[1.5,-2.25,0.125],\"orientation\":[0.5,0.5,-0.5,0.5]}",
                          "\"nan_points\":4", "\"bbox\":{\"min\":["})
    EXPECT_NE(r.out.find(key), std::string::npos) << key << "\n" << r.out;
  EXPECT_EQ(r.out.front(), '{');
}

TEST(Cli, PcdConvertKeepsEveryField) {
  testing::TempDir dir;
  const PointCloud cloud = testing::make_all_types_cloud(50, 1, 4, false);
  io::write_pcd(dir.file("in.pcd"), cloud, io::PcdData::Binary);
  for (const char* data : {"ascii", "binary_compressed", "binary"}) {
    const std::string out = dir.file(std::string("out_") + data + ".pcd");
    const CliResult r = run("pcd convert " + dir.file("in.pcd") + " " + out + " --data " + data);
    ASSERT_EQ(r.status, 0) << r.out;
    io::PcdHeader h;
    const PointCloud back = io::read_pcd(out, {}, &h);
    EXPECT_EQ(std::string(io::to_string(h.data)), data);
    EXPECT_EQ(back.fields(), cloud.fields());
    EXPECT_EQ(back.column<std::uint64_t>("u64")[49], cloud.column<std::uint64_t>("u64")[49]);
  }
}

// `ndtloc globalize`: the bundled scan found in the bundled block with no prior; a disk where it was
// not taken refuses, saying why.
TEST(Cli, GlobalizeFindsTheBundledScan) {
  const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
  const std::string args = "globalize --map " + demo + "block.pcd --scan " + demo + "scan.pcd --min-nvtl 1.1 --json";
  CliResult r = run(args);
  ASSERT_EQ(r.status, 0) << r.out;
  nlohmann::json j = nlohmann::json::parse(r.out);
  EXPECT_TRUE(j["accepted"].get<bool>()) << r.out;
  const auto pose = testing::demo_scan_pose();
  const auto& t = j["hypotheses"][0]["transform"];
  EXPECT_NEAR(t[3].get<double>(), pose[0], 0.1);
  EXPECT_NEAR(t[7].get<double>(), pose[1], 0.1);
  EXPECT_NEAR(std::atan2(t[4].get<double>(), t[0].get<double>()), pose[5], 0.01);
  for (const char* key : {"ambiguity", "time_ms", "evaluated", "nvtl", "score"})
    EXPECT_NE(r.out.find(std::string("\"") + key + "\""), std::string::npos) << key;
  r = run(args + " --area -45,40,4");
  ASSERT_EQ(r.status, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_FALSE(j["accepted"].get<bool>());
  EXPECT_FALSE(j["reason"].get<std::string>().empty());
  r = run(args + " --area 1,2");
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--area needs 3 comma-separated numbers"), std::string::npos) << r.out;
}

TEST(Cli, MapTileAndCompileAlignLikeThePcd) {
  // The bundled block as a PCD, as 20 m tiles, and compiled (in two parts, merged): align gives the
  // same transform from each, to the last digit (the voxels are the same).
  const testing::TempDir dir;
  const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
  CliResult r = run("map tile " + demo + "block.pcd --size 20 --out " + dir.file("tiles") + " --json");
  ASSERT_EQ(r.status, 0) << r.out;
  EXPECT_EQ(nlohmann::json::parse(r.out)["points"], 164210);
  for (const char* part : {"1/2", "2/2"}) {
    r = run("map compile " + dir.file("tiles") + " --part " + part + " --out " + dir.file(std::string("p") + part[0] + ".ndt") +
            " --json");
    ASSERT_EQ(r.status, 0) << r.out;
  }
  r = run("map merge " + dir.file("p1.ndt") + " " + dir.file("p2.ndt") + " --out " + dir.file("block.ndt"));
  ASSERT_EQ(r.status, 0) << r.out;
  const std::string source = " --source " + demo + "scan.pcd --init -45,40,0,0,0,0.3 --json";
  std::string transform;
  for (const std::string& target : {demo + "block.pcd", dir.file("tiles"), dir.file("block.ndt")}) {
    r = run("align --target " + target + source);
    ASSERT_EQ(r.status, 0) << target << ": " << r.out;
    const auto t = nlohmann::json::parse(r.out)["transform"].dump();
    if (transform.empty()) transform = t;
    EXPECT_EQ(t, transform) << target;
  }
  r = run("map compile " + dir.file("tiles") + " --part 3/2 --out " + dir.file("x.ndt"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("--part 3/2: want K/N with 1 <= K <= N"), std::string::npos) << r.out;
  r = run("map compile " + dir.file("tiles") + " --resolution 3 --out " + dir.file("x.ndt"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("not a multiple of the resolution"), std::string::npos) << r.out;
}

// The 2-D NDT from the command line: the indoor world's occupancy map and a planar scan simulated in
// it, matched from 0.3 m and 8 degrees off; and the same scan against a slice of the world's 3-D map.
TEST(Cli, Align2dMatchesAPlanarScanInItsOccupancyMap) {
  const testing::TempDir dir;
  const std::string world = std::string(NDTLOC_SOURCE_DIR) + "/maps/indoor/world.yaml";
  CliResult r = run("sim occupancy --world " + world + " --out " + dir.file("flat.yaml"));
  ASSERT_EQ(r.status, 0) << r.out;
  r = run("sim scan2d --world " + world + " --pose 4,5,0.3 --fov 270 --beams 1081 --out " + dir.file("scan.pcd"));
  ASSERT_EQ(r.status, 0) << r.out;
  r = run("align2d --target " + dir.file("flat.yaml") + " --source " + dir.file("scan.pcd") +
          " --init 4.3,4.8,0.44 --reference 4,5,0.3 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["reason"], "converged");
  EXPECT_LT(j["error_m"].get<double>(), 0.05) << r.out;  // the map's 5 cm pixels
  EXPECT_LT(j["error_deg"].get<double>(), 0.3) << r.out;
  EXPECT_EQ(j["covariance"].size(), 9u);
  EXPECT_EQ(j["grids"], 4);
  EXPECT_EQ(j["levels"], 4);
  // A slice of the world's 3-D map at the scanner's height.
  r = run("sim map --world " + world + " --spacing 0.05 --out " + dir.file("flat.pcd"));
  ASSERT_EQ(r.status, 0) << r.out;
  r = run("align2d --target " + dir.file("flat.pcd") + " --z-min 0.2 --z-max 0.4 --source " +
          dir.file("scan.pcd") + " --init 4.3,4.8,0.44 --reference 4,5,0.3 --json");
  ASSERT_EQ(r.status, 0) << r.out;
  j = nlohmann::json::parse(r.out);
  EXPECT_LT(j["error_m"].get<double>(), 0.05) << r.out;
  r = run("align2d --target " + dir.file("flat.pcd") + " --z-min 30 --z-max 40 --source " + dir.file("scan.pcd"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("no point with"), std::string::npos) << r.out;
}

TEST(Cli, ErrorsExitNonZeroWithTheMessage) {
  testing::TempDir dir;
  std::ofstream(dir.file("bad.pcd")) << "FIELDS x\nSIZE 4\nTYPE F\nWIDTH 2\nDATA ascii\n1\nzz\n";
  const CliResult r = run("pcd info " + dir.file("bad.pcd"));
  EXPECT_NE(r.status, 0);
  EXPECT_NE(r.out.find("bad.pcd: line 7: value 1: 'zz' is not a valid float32"), std::string::npos) << r.out;
  const CliResult missing = run("pcd info " + dir.file("missing.pcd"));
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.out.find("missing.pcd: cannot open"), std::string::npos) << missing.out;
  const CliResult usage = run("pcd convert a.pcd");
  EXPECT_NE(usage.status, 0);
}

}  // namespace
}  // namespace ndtloc

namespace ndtloc {
namespace {

TEST(Cli, DecodeVelodyneAndOusterCaptures) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  testing::TempDir dir;
  const CliResult v = run("decode --json --pcap " + (data / "velodyne/nebula/vlp16/packets.pcap").string() + " --out " +
                          dir.file("v"));
  ASSERT_EQ(v.status, 0) << v.out;
  for (const char* key : {"\"frames\":5", "\"packets\":603", "\"sensor\":\"vlp16\"", "\"return_mode\":\"dual\"",
                          "\"skipped_packets\":{}"})
    EXPECT_NE(v.out.find(key), std::string::npos) << key << "\n" << v.out;
  io::PcdHeader h;
  const PointCloud frame = io::read_pcd(dir.file("v/frame_000001.pcd"), {}, &h);
  std::vector<std::string> names;
  for (const auto& f : frame.fields()) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "ring", "time"}));
  EXPECT_GT(frame.size(), 14000u);

  const std::string base = (data / "ouster/OS-2-128-U1_v2.3.0_1024x10").string();
  const CliResult o = run("decode --json --pcap " + base + ".pcap --metadata " + base + ".json --out " + dir.file("o"));
  ASSERT_EQ(o.status, 0) << o.out;
  EXPECT_NE(o.out.find("\"frames\":1"), std::string::npos) << o.out;
  EXPECT_NE(o.out.find("\"profile\":\"RNG19_RFL8_SIG16_NIR16\""), std::string::npos) << o.out;
  const PointCloud organized = io::read_pcd(dir.file("o/frame_000000.pcd"));
  EXPECT_EQ(organized.width(), 1024u);
  EXPECT_EQ(organized.height(), 128u);
  EXPECT_GT(count_non_finite(organized), 0u);  // zero ranges stay in place as NaN
  EXPECT_TRUE(organized.has_field("reflectivity"));
}

TEST(Cli, ReplayRefusesRealNetworks) {
  testing::TempDir dir;
  const CliResult r = run("replay --pcap " + dir.file("none.pcap") + " --to 192.168.1.201");
  EXPECT_NE(r.status, 0);
  const CliResult bad = run("decode --pcap " + dir.file("missing.pcap"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("missing.pcap"), std::string::npos) << bad.out;
}

TEST(Cli, EvalJsonAndPlot) {
  testing::TempDir dir;
  {
    std::ofstream ref(dir.file("ref.tum")), est(dir.file("est.tum"));
    est << "# t x y z qx qy qz qw latency_ms iterations\n";
    for (int i = 0; i <= 300; ++i) {
      ref << i * 0.1 << " " << i * 0.1 << " 0 0 0 0 0 1\n";
      est << i * 0.1 << " " << i * 0.1 << " 0.02 0 0 0 0 1 " << 5 + i % 3 << " " << 4 << "\n";
    }
  }
  const CliResult r = run("eval --json --estimate " + dir.file("est.tum") + " --reference " + dir.file("ref.tum") +
                          " --plot " + dir.file("report.svg") + " --map " + std::string(NDTLOC_SOURCE_DIR) +
                          "/maps/demo/scan.pcd");
  ASSERT_EQ(r.status, 0) << r.out;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_NEAR(j["ate_rmse"].get<double>(), 0.02, 1e-6);
  EXPECT_NEAR(j["ate_median"].get<double>(), 0.02, 1e-6);
  EXPECT_NEAR(j["ate_max"].get<double>(), 0.02, 1e-6);
  EXPECT_NEAR(j["yaw_rmse_deg"].get<double>(), 0.0, 1e-9);
  EXPECT_NEAR(j["rpe_10m"].get<double>(), 0.0, 1e-6);
  EXPECT_EQ(j["within_0p1m_0p5deg"].get<double>(), 1.0);
  EXPECT_EQ(j["matched"].get<int>(), 301);
  EXPECT_EQ(j["latency_ms"]["max"].get<double>(), 7.0);
  EXPECT_EQ(j["iterations"]["median"].get<double>(), 4.0);
  std::ifstream svg(dir.file("report.svg"));
  const std::string text((std::istreambuf_iterator<char>(svg)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("<svg"), std::string::npos);
  EXPECT_NE(text.find("polyline"), std::string::npos);
  EXPECT_NE(text.find("ATE RMSE 0.020 m"), std::string::npos);

  {
    std::ofstream late(dir.file("late.tum"));
    late << "100 0 0 0 0 0 0 1\n";
  }
  const CliResult none = run("eval --estimate " + dir.file("late.tum") + " --reference " + dir.file("ref.tum"));
  EXPECT_NE(none.status, 0);
  EXPECT_NE(none.out.find("no estimated pose falls within the reference"), std::string::npos) << none.out;
}

TEST(Cli, SimMapOfTheDemoWorldIsDeterministic) {
  testing::TempDir dir;
  const std::string world = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/world.yaml";
  const CliResult a = run("sim map --world " + world + " --spacing 1.0 --out " + dir.file("a.pcd"));
  const CliResult b = run("sim map --world " + world + " --spacing 1.0 --out " + dir.file("b.pcd"));
  ASSERT_EQ(a.status, 0) << a.out;
  ASSERT_EQ(b.status, 0) << b.out;
  std::ifstream fa(dir.file("a.pcd"), std::ios::binary), fb(dir.file("b.pcd"), std::ios::binary);
  const std::string sa((std::istreambuf_iterator<char>(fa)), {}), sb((std::istreambuf_iterator<char>(fb)), {});
  EXPECT_EQ(sa, sb);
  const PointCloud map = io::read_pcd(dir.file("a.pcd"));
  EXPECT_GT(map.size(), 90000u);  // 300 m x 300 m of ground at 1 m, less the buildings, plus the surfaces
  const auto bounds = finite_bounds(map);
  EXPECT_NEAR(bounds.min[0], -150, 1.0);
  EXPECT_NEAR(bounds.max[1], 150, 1.0);
  EXPECT_GT(bounds.max[2], 40);  // the 42 m tower
  {
    std::ofstream(dir.file("bad.yaml")) << "boxes:\n  - {center: [0, 0], size: [1, 1]}\n";
  }
  const CliResult bad = run("sim map --world " + dir.file("bad.yaml") + " --out " + dir.file("c.pcd"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("boxes[0]: 'size' must be a list of 3 numbers"), std::string::npos) << bad.out;
}

TEST(Cli, SimDriveWritesPacketsTheDecoderReadsAndTheGroundTruth) {
  testing::TempDir dir;
  const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
  const std::string args = "sim drive --world " + demo + "world.yaml --route " + demo + "route.yaml --sensor vlp16 " +
                           "--duration 1.5 --seed 4 --out ";
  const CliResult a = run(args + dir.file("a")), b = run(args + dir.file("b"));
  ASSERT_EQ(a.status, 0) << a.out;
  ASSERT_EQ(b.status, 0) << b.out;
  auto slurp = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    return std::string((std::istreambuf_iterator<char>(f)), {});
  };
  const std::string pcap = slurp(dir.file("a/packets.pcap"));
  EXPECT_EQ(pcap, slurp(dir.file("b/packets.pcap")));  // same seed, same bytes
  EXPECT_GT(pcap.size(), 1000u * 1206u);                // 1.5 s of 754 packets a second
  const CliResult d = run("decode --pcap " + dir.file("a/packets.pcap") + " --sensor auto --json");
  ASSERT_EQ(d.status, 0) << d.out;
  const auto j = nlohmann::json::parse(d.out);
  EXPECT_EQ(j["sensor"], "vlp16");
  EXPECT_EQ(j["skipped_packets"].size(), 0u);
  EXPECT_GE(j["frames"].get<int>(), 15);
  EXPECT_LE(j["frames"].get<int>(), 17);
  const std::string truth = slurp(dir.file("a/ground_truth.tum"));
  EXPECT_EQ(std::count(truth.begin(), truth.end(), '\n'), 1 + 151);  // header + 1.5 s at 100 Hz
  EXPECT_NE(slurp(dir.file("a/extrinsics.yaml")).find("child_frame: velodyne"), std::string::npos);
  {  // The robot description holds the same mount.
    const auto joints = io::fixed_joints(io::read_urdf(dir.file("a/robot.urdf")));
    ASSERT_EQ(joints.size(), 1u);
    EXPECT_EQ(joints[0].parent, "base_link");
    EXPECT_EQ(joints[0].child, "velodyne");
    const Eigen::Isometry3d mount = runtime::read_extrinsics(dir.file("a/extrinsics.yaml"));
    EXPECT_LT((joints[0].parent_from_child.matrix() - mount.matrix()).cwiseAbs().maxCoeff(), 1e-9);
  }
  const std::string imu = slurp(dir.file("a/imu.csv")), odom = slurp(dir.file("a/odom.csv"));
  EXPECT_EQ(imu.rfind("t,angular_velocity_x,", 0), 0u);
  EXPECT_NEAR(static_cast<double>(std::count(imu.begin(), imu.end(), '\n')), 1 + 1.5 * 200, 6);
  EXPECT_NEAR(static_cast<double>(std::count(odom.begin(), odom.end(), '\n')), 1 + 1.5 * 50, 3);
  // The odometry's error model is the command line's: a wheel twice too large reads twice the speed.
  const CliResult exact = run(args + dir.file("e") + " --wheel-scale 0 --speed-noise 0");
  const CliResult twice = run(args + dir.file("f") + " --wheel-scale 1 --speed-noise 0");
  ASSERT_EQ(exact.status, 0) << exact.out;
  ASSERT_EQ(twice.status, 0) << twice.out;
  std::ifstream e(dir.file("e/odom.csv")), f(dir.file("f/odom.csv"));
  std::string le, lf;
  std::getline(e, le), std::getline(f, lf);
  int rows = 0;
  while (std::getline(e, le) && std::getline(f, lf)) {
    const double se = std::stod(le.substr(le.find(',') + 1)), sf = std::stod(lf.substr(lf.find(',') + 1));
    EXPECT_NEAR(sf, 2 * se, 2e-5) << le << " / " << lf;
    ++rows;
  }
  EXPECT_GT(rows, 60);
  const CliResult none = run("sim drive --world " + demo + "world.yaml --out " + dir.file("c"));
  EXPECT_NE(none.status, 0);
  EXPECT_NE(none.out.find("give --route or --trajectory"), std::string::npos) << none.out;
  {
    std::ofstream(dir.file("bad_route.yaml")) << "waypoints:\n  - [0, a]\n  - [1, 1]\n";
  }
  const CliResult bad = run("sim drive --world " + demo + "world.yaml --route " + dir.file("bad_route.yaml") +
                            " --out " + dir.file("d"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("bad_route.yaml: waypoints[0] is not a number"), std::string::npos) << bad.out;
}

// `sim sequence` writes keyframes as a SLAM run shares them: as many scans as poses and times, read
// back by the io as written; the Avia's rosette stays within its 70.4 deg cone; a sensor it does not
// simulate is named.
TEST(Cli, SimSequenceWritesKeyframesInTheSharedLayout) {
  testing::TempDir dir;
  const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
  const std::string args = "sim sequence --quiet --world " + demo + "world.yaml --route " + demo + "route.yaml --duration 4 ";
  const CliResult r = run(args + "--sensor avia --every 1 --out " + dir.file("avia"));
  ASSERT_EQ(r.status, 0) << r.out;
  const Trajectory poses = io::read_kitti_poses(dir.file("avia/poses_kitti.txt"), io::read_times(dir.file("avia/times.txt")));
  ASSERT_GE(poses.poses.size(), 10u);  // 4 s from standing, a keyframe a metre
  EXPECT_NEAR(poses.poses.front().t, 1'700'000'000.0, 1e-6);
  std::size_t scans = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.file("avia/scans"))) scans += entry.path().extension() == ".pcd";
  EXPECT_EQ(scans, poses.poses.size());
  const PointCloud cloud = io::read_pcd(dir.file("avia/scans/000003.pcd"));
  const auto x = cloud.column<float>("x"), y = cloud.column<float>("y"), z = cloud.column<float>("z");
  ASSERT_GT(x.size(), 5000u);
  double widest = 0;
  for (std::size_t i = 0; i < x.size(); ++i) {  // from the sensor, 1.9 m over base_link, looking along x
    const Eigen::Vector3d d(x[i], y[i], z[i] - 1.9);
    widest = std::max(widest, std::acos(d.x() / d.norm()) * 180 / M_PI);
  }
  EXPECT_LE(widest, 35.2 + 0.01);
  EXPECT_GT(widest, 30.0);
  const CliResult bad = run(args + "--sensor os1-64 --out " + dir.file("os"));
  EXPECT_NE(bad.status, 0);
  EXPECT_NE(bad.out.find("--sensor os1-64: simulated are vlp16, vlp32c, hdl32e"), std::string::npos) << bad.out;
}

// An Ouster drive writes its metadata next to the packets; the decoder reads both as whole frames.
TEST(Cli, SimDriveOusterWritesMetadataTheDecoderReads) {
  testing::TempDir dir;
  const std::string demo = std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/";
  for (const std::string profile : {"rng19", "legacy"}) {
    const std::string out = dir.file(profile);
    const CliResult a = run("sim drive --world " + demo + "world.yaml --route " + demo + "route.yaml --sensor os1-64 " +
                            "--ouster-mode 512x20 --ouster-profile " + profile + " --duration 0.5 --out " + out);
    ASSERT_EQ(a.status, 0) << a.out;
    const CliResult d = run("decode --pcap " + out + "/packets.pcap --metadata " + out + "/metadata.json --json");
    ASSERT_EQ(d.status, 0) << d.out;
    const auto j = nlohmann::json::parse(d.out);
    EXPECT_EQ(j["sensor"], "ouster");
    EXPECT_EQ(j["skipped_packets"].size(), 0u) << d.out;
    EXPECT_EQ(j["frames"].get<int>(), 10);  // 0.5 s at 20 Hz
    const CliResult m = run("sim drive --world " + demo + "world.yaml --route " + demo + "route.yaml --sensor os1-64 " +
                            "--ouster-mode 2048x20 --duration 0.5 --out " + out);
    EXPECT_NE(m.status, 0);
    EXPECT_NE(m.out.find("2048 columns run at 10 Hz only"), std::string::npos) << m.out;
  }
}

}  // namespace
}  // namespace ndtloc
