// Writes the harnesses' seed corpora into DIR/<harness>/ from the project's own generators (the
// simulator's packet encoders, the message encoders, the writers of PCD, pcap and MCAP), with each
// harness's selector byte in front where it has one. scripts/fuzz.sh adds files from maps/ and,
// when there, ../shared/data.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "ndtloc/drivers/ouster.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/pcap_writer.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/sim/ouster_encoder.hpp"
#include "ndtloc/sim/velodyne_encoder.hpp"
#include "ndtloc/transport/geometry.hpp"
#include "ndtloc/transport/messages.hpp"
#include "ndtloc/transport/participant.hpp"
#include "ndtloc/transport/point_cloud2.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace ndtloc;

fs::path root;
int written = 0;

void seed(const std::string& harness, const std::string& name, std::span<const std::byte> bytes, int selector = -1) {
  fs::create_directories(root / harness);
  std::ofstream out(root / harness / name, std::ios::binary);
  if (selector >= 0) out.put(static_cast<char>(selector));
  out.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  ++written;
}
void seed(const std::string& harness, const std::string& name, const std::string& text, int selector = -1) {
  seed(harness, name, std::span<const std::byte>(reinterpret_cast<const std::byte*>(text.data()), text.size()), selector);
}

std::vector<sim::VelodynePacket> velodyne_packets(drivers::VelodyneModel model, int count) {
  sim::VelodyneEncoder encoder(model);
  std::vector<sim::VelodynePacket> packets;
  for (int f = 0; packets.size() < static_cast<std::size_t>(count); ++f) {
    sim::VelodyneFiring firing;
    firing.azimuth_deg = 0.2 * f;
    firing.top_of_hour_us = static_cast<std::uint32_t>(55 * f);
    for (std::size_t i = 0; i < firing.range.size(); ++i) firing.range[i] = 5.0 + 0.25 * static_cast<double>(i), firing.intensity[i] = 40;
    if (auto p = encoder.add(firing)) packets.push_back(*p);
  }
  return packets;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: fuzz_seeds DIR\n");
    return 2;
  }
  root = argv[1];
  // PCD in its three encodings.
  PointCloud scan = testing::make_town_block_scan();
  std::vector<std::size_t> first(200);
  for (std::size_t i = 0; i < first.size(); ++i) first[i] = i;
  scan = scan.select(first);
  for (auto data : {io::PcdData::Ascii, io::PcdData::Binary, io::PcdData::BinaryCompressed})
    seed("fuzz_pcd", std::string(io::to_string(data)) + ".pcd", io::encode_pcd(scan, data));

  // Velodyne packets: each model the encoder makes, under each selector of return and azimuth model.
  const std::pair<drivers::VelodyneModel, int> models[] = {
      {drivers::VelodyneModel::VLP16, 0}, {drivers::VelodyneModel::VLP32C, 2}, {drivers::VelodyneModel::HDL32E, 3}};
  for (const auto& [model, index] : models) {
    const auto packets = velodyne_packets(model, 3);
    for (int variant = 0; variant < 6; ++variant)
      seed("fuzz_velodyne", std::string(drivers::to_string(model)) + "_" + std::to_string(variant), packets[0],
           index + 7 * variant);
    // A capture of them, to the sensor's port.
    const fs::path pcap = root / "fuzz_pcap" / (std::string(drivers::to_string(model)) + ".pcap");
    fs::create_directories(pcap.parent_path());
    {
      io::PcapWriter w(pcap.string());
      for (std::size_t i = 0; i < packets.size(); ++i)
        w.write(1'700'000'000'000'000'000 + static_cast<std::int64_t>(i) * 1'000'000, 0xC0A801C9, 2368, 0xC0A80164, 2368, packets[i]);
    }
    ++written;
  }

  // Ouster: packets of the profiles the encoder makes (selector = the harness's decoder index), and
  // the metadata JSON (selector 0xf0).
  for (const auto& [profile, index] : {std::pair{drivers::OusterProfile::Legacy, 0}, std::pair{drivers::OusterProfile::Rng19Rfl8Sig16Nir16, 2}}) {
    const drivers::OusterMetadata meta = sim::simulated_ouster_metadata("os1-64", 1024, 10, profile);
    sim::OusterEncoder encoder(meta);
    std::vector<std::uint32_t> range(meta.pixels_per_column, 7000);
    std::vector<std::uint8_t> reflectivity(meta.pixels_per_column, 20);
    std::vector<std::uint16_t> signal(meta.pixels_per_column, 100), near_ir(meta.pixels_per_column, 50);
    for (std::uint16_t m = 0; m < 32; ++m) {
      const sim::OusterColumn c{1'000'000ull * m, m, 1, range, reflectivity, signal, near_ir};
      if (auto p = encoder.add(c)) seed("fuzz_ouster", std::string(drivers::to_string(profile)) + "_" + std::to_string(m), *p, index);
    }
    seed("fuzz_ouster", std::string(drivers::to_string(profile)) + ".json", drivers::ouster_metadata_json(meta), 0xf0);
  }

  // Recorded message blobs: every type in both encodings (selector = type - 1 + 9 * (CDR)).
  std::vector<std::byte> bytes;
  const auto blobs = [&](io::msg::Type type, const auto& message) {
    for (auto enc : {io::MessageEncoding::Ros1, io::MessageEncoding::Cdr}) {
      io::msg::encode(message, enc, bytes);
      seed("fuzz_ros_messages", std::string(io::msg::ros2_name(type)).substr(0, 3) + std::to_string(static_cast<int>(type)) +
                                    (enc == io::MessageEncoding::Cdr ? "_cdr" : "_ros1"),
           bytes, static_cast<int>(type) - 1 + (enc == io::MessageEncoding::Cdr ? 10 : 0));
    }
  };
  {
    io::msg::Imu imu;
    imu.header.frame_id = "imu";
    blobs(io::msg::Type::Imu, imu);
    io::msg::NavSatFix fix;
    fix.latitude = 48.1, fix.longitude = 11.5;
    blobs(io::msg::Type::NavSatFix, fix);
    io::msg::Odometry odom;
    odom.header.frame_id = "odom", odom.child_frame_id = "base_link";
    blobs(io::msg::Type::Odometry, odom);
    blobs(io::msg::Type::PoseWithCovarianceStamped, io::msg::PoseWithCovarianceStamped{});
    blobs(io::msg::Type::TwistWithCovarianceStamped, io::msg::TwistWithCovarianceStamped{});
    io::msg::TFMessage tf;
    tf.transforms.emplace_back().header.frame_id = "map";
    tf.transforms.back().child_frame_id = "base_link";
    blobs(io::msg::Type::TFMessage, tf);
    const auto packets = velodyne_packets(drivers::VelodyneModel::VLP16, 2);
    io::msg::VelodyneScan vs;
    for (const auto& p : packets) vs.packets.push_back({1, p});
    blobs(io::msg::Type::VelodyneScan, vs);
    io::msg::OusterPacket op;
    op.buf = packets[0];
    blobs(io::msg::Type::OusterPacket, op);
    io::msg::LaserScan ls;
    ls.header.frame_id = "laser";
    ls.scan.angle_min = -1.5f, ls.scan.angle_max = 1.5f, ls.scan.angle_increment = 1.0f;
    ls.scan.range_min = 0.1f, ls.scan.range_max = 30.f;
    ls.scan.ranges = {1.f, 2.f, INFINITY, 0.05f};
    ls.scan.intensities = {10.f, 20.f, 0.f, 5.f};
    blobs(io::msg::Type::LaserScan, ls);
  }

  // DDS messages (selector = the type's place in NDTLOC_TOPIC_MESSAGES), a PointCloud2 with points.
  {
    int index = 0, cloud_index = 0;
#define NDTLOC_SEED(T, ros)                                                              \
  {                                                                                        \
    T m{};                                                                                 \
    transport::to_cdr(m, bytes);                                                           \
    seed("fuzz_cdr", "type" + std::to_string(index), bytes, index);                        \
    if (std::string_view(ros) == "sensor_msgs/msg/PointCloud2") cloud_index = index;       \
    ++index;                                                                               \
  }
    NDTLOC_TOPIC_MESSAGES(NDTLOC_SEED)
#undef NDTLOC_SEED
    transport::to_cdr(transport::to_point_cloud2(scan, transport::header_now("velodyne")), bytes);
    seed("fuzz_cdr", "cloud", bytes, cloud_index);
  }

  // An MCAP recording of a few of those.
  {
    const fs::path path = root / "fuzz_bag" / "small.mcap";
    fs::create_directories(path.parent_path());
    io::McapWriter w(path.string());
    const auto ch = w.add_channel({"/imu", "sensor_msgs/msg/Imu", io::msg::ros2msg_definition(io::msg::Type::Imu)});
    io::msg::Imu imu;
    for (int i = 0; i < 3; ++i) {
      imu.header.stamp_ns = i;
      io::msg::encode(imu, io::MessageEncoding::Cdr, bytes);
      w.write(ch, i, i, bytes);
    }
    w.close();
    ++written;
  }
  // The text files users write (fuzz_config's selector in front): the demo's configuration and
  // parameter files, and a small one of each other kind.
  const fs::path demo = fs::path(NDTLOC_SOURCE_DIR) / "maps" / "demo";
  const std::pair<const char*, int> demo_files[] = {{"config.yaml", 0}, {"nodes.param.yaml", 1}, {"fusion.param.yaml", 2}};
  for (const auto& [file, selector] : demo_files) {
    std::ifstream in(demo / file);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (!text.empty()) seed("fuzz_config", file, text, selector);
  }
  seed("fuzz_config", "robot.urdf",
       "<robot name=\"car\"><link name=\"base_link\"/><link name=\"velodyne\"/>"
       "<joint name=\"mount\" type=\"fixed\"><parent link=\"base_link\"/><child link=\"velodyne\"/>"
       "<origin xyz=\"1.2 0 1.8\" rpy=\"0 0.02 0\"/></joint></robot>\n",
       3);
  seed("fuzz_config", "calibration.yaml",
       "lasers:\n- {laser_id: 0, rot_correction: -0.07, vert_correction: -0.12, dist_correction: 1.1,"
       " vert_offset_correction: 0.2, horiz_offset_correction: 0.026}\n"
       "- {laser_id: 1, rot_correction: 0.05, vert_correction: 0.01, dist_correction: 1.2}\nnum_lasers: 2\n",
       4);
  seed("fuzz_config", "calibration.xml",
       "<boost_serialization><DB><points_><item><px><id_>0</id_><rotCorrection_>-5.1</rotCorrection_>"
       "<vertCorrection_>-7.2</vertCorrection_><distCorrection_>111</distCorrection_></px></item></points_></DB>"
       "</boost_serialization>\n",
       5);
  seed("fuzz_config", "trajectory.tum", "# t x y z qx qy qz qw\n1.0 0 0 0 0 0 0 1\n1.1 0.8 0.01 0 0 0 0.0499792 0.99875\n", 6);
  seed("fuzz_config", "odom.csv", "t,speed,yaw_rate\n0.00,8.0,0.0\n0.02,8.01,0.003\n", 7);
  seed("fuzz_config", "imu.csv", "t,wx,wy,wz,ax,ay,az\n0.000,0.001,-0.002,0.1,0.2,0.0,9.81\n0.005,0,0,0.1,0.2,0,9.8\n", 8);
  seed("fuzz_config", "gnss.csv",
       "t,latitude,longitude,altitude,status,variance_east,variance_north,variance_up,multipath\n"
       "1.0,48.1372,11.5756,520.0,2,0.04,0.04,0.09,0\n",
       8);

  // An occupancy map: its YAML, a NUL, its PGM.
  seed("fuzz_config", "occupancy",
       std::string("image: map.pgm\nresolution: 0.05\norigin: [-1.0, 2.0, 0.1]\nnegate: 0\noccupied_thresh: 0.65\n"
                   "free_thresh: 0.196\nmode: trinary\n") +
           std::string(1, '\0') + "P5\n# map\n4 3\n255\n" + std::string("\x00\xfe\xcd\x00\xfe\xfe\x00\xcd\xfe\x00\x00\xfe", 12),
       9);
  seed("fuzz_config", "occupancy_text", std::string("image: map.pgm\nresolution: 1\norigin: [0, 0, 0]\nmode: scale\nnegate: 1\n") +
                                            std::string(1, '\0') + "P2\n2 2\n1000\n0 1000\n500 1000\n",
       9);
  std::printf("fuzz_seeds: %d seeds in %s\n", written, root.c_str());
  return 0;
}
