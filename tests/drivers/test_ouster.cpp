// Ouster decoding: the SDK's frame digests on real captures (bit for bit), the xyz formula on the
// hand-checkable case of the docs, metadata errors and malformed packets.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <random>
#include <sstream>

#include <nlohmann/json.hpp>

#include "md5.hpp"
#include "ndtloc/drivers/ouster.hpp"
#include "ndtloc/io/pcap.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using drivers::OusterFrame;

TEST(Md5, KnownDigests) {
  EXPECT_EQ(testing::md5_hex({}), "d41d8cd98f00b204e9800998ecf8427e");
  const std::string fox = "The quick brown fox jumps over the lazy dog";
  EXPECT_EQ(testing::md5_hex(std::as_bytes(std::span(fox))), "9e107d9d372bb6826bd81d3542a419d6");
  std::vector<std::uint16_t> ids(1024);
  for (std::size_t i = 0; i < ids.size(); ++i) ids[i] = static_cast<std::uint16_t>(i);
  EXPECT_EQ(testing::md5_hex_of(ids).substr(0, 8), "ab4e1112");  // SOURCES.md
}

std::vector<OusterFrame> decode(const std::filesystem::path& pcap, const drivers::OusterMetadata& meta,
                                std::size_t* skipped = nullptr) {
  drivers::OusterDecoder dec(meta);
  io::PcapReader r(pcap.string());
  r.set_port_filter({7502});
  std::vector<OusterFrame> frames;
  io::UdpDatagram d;
  while (r.next(d))
    if (dec.add(d.payload, frames) != drivers::OusterPacketError::kNone && skipped) ++*skipped;
  if (auto f = dec.flush()) frames.push_back(std::move(*f));
  return frames;
}

class OusterDigest : public ::testing::TestWithParam<const char*> {};

TEST_P(OusterDigest, FramesReproduceTheSdkHashes) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const std::string base = (data / "ouster" / GetParam()).string();
  const auto meta = drivers::read_ouster_metadata(base + ".json");
  std::size_t skipped = 0;
  const auto frames = decode(base + ".pcap", meta, &skipped);
  EXPECT_EQ(skipped, 0u);
  std::ifstream in(base + "_digest.json");
  const auto digest = nlohmann::json::parse(in);
  ASSERT_EQ(frames.size(), digest["scans"].size());
  for (std::size_t k = 0; k < frames.size(); ++k) {
    const auto& want = digest["scans"][k];
    const OusterFrame& f = frames[k];
    EXPECT_EQ(std::to_string(f.frame_id), want["FRAME_ID"].get<std::string>());
    EXPECT_EQ(testing::md5_hex_of(f.timestamp), want["TIMESTAMP"].get<std::string>());
    EXPECT_EQ(testing::md5_hex_of(f.status), want["STATUS"].get<std::string>());
    EXPECT_EQ(testing::md5_hex_of(f.measurement_id), want["MEASUREMENT_ID"].get<std::string>());
    EXPECT_EQ(testing::md5_hex_of(f.range), want["RANGE"].get<std::string>());
    EXPECT_EQ(testing::md5_hex_of(f.reflectivity), want["REFLECTIVITY"].get<std::string>());
  }
}

INSTANTIATE_TEST_SUITE_P(Captures, OusterDigest,
                         ::testing::Values("OS-2-32-U0_v2.0.0_1024x10", "OS-2-128-U1_v2.3.0_1024x10",
                                           "OS-0-128-U1_v2.3.0_1024x10"),
                         [](const auto& info) {
                           std::string n = info.param;
                           for (char& c : n)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return n;
                         });

// Destaggered, a column is one direction of view, so a row's neighbour in the same column sees nearly
// the same surface; staggered (or shifted the wrong way) it looks a few columns aside.
TEST(OusterDestagger, ColumnsBecomeOneDirectionOfView) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const std::string base = (data / "ouster/OS-2-128-U1_v2.3.0_1024x10").string();
  const auto meta = drivers::read_ouster_metadata(base + ".json");
  const auto frames = decode(base + ".pcap", meta);
  ASSERT_EQ(frames.size(), 1u);
  const OusterFrame& f = frames[0];
  const std::size_t h = f.height, w = f.width;
  ASSERT_EQ(meta.pixel_shift_by_row.size(), h);
  EXPECT_EQ(meta.destaggered_column(0, w - 1), (w - 1 + meta.pixel_shift_by_row[0]) % w);
  // Mean |range difference| between vertical neighbours, with each row placed at column(u, v).
  auto roughness = [&](auto column) {
    std::vector<std::uint32_t> image(h * w, 0);
    for (std::size_t u = 0; u < h; ++u)
      for (std::size_t v = 0; v < w; ++v) image[u * w + column(u, v)] = f.range[u * w + v];
    double sum = 0;
    std::size_t n = 0;
    for (std::size_t u = 0; u + 1 < h; ++u)
      for (std::size_t v = 0; v < w; ++v) {
        const double a = image[u * w + v], b = image[(u + 1) * w + v];
        if (a > 0 && b > 0) sum += std::abs(a - b), ++n;
      }
    return sum / static_cast<double>(n);
  };
  const double destaggered = roughness([&](std::size_t u, std::size_t v) { return meta.destaggered_column(u, v); });
  const double staggered = roughness([](std::size_t, std::size_t v) { return v; });
  const double inverted = roughness([&](std::size_t u, std::size_t v) {
    return (v + 2 * w - static_cast<std::size_t>(meta.pixel_shift_by_row[u] % static_cast<int>(w) + w) % w) % w;
  });
  EXPECT_LT(destaggered, 0.8 * staggered) << destaggered << " mm vs " << staggered << " mm staggered";
  EXPECT_LT(destaggered, 0.8 * inverted) << destaggered << " mm vs " << inverted << " mm shifted the other way";
}

drivers::OusterMetadata two_by_two() {
  const std::string json = R"({"data_format": {"pixels_per_column": 2, "columns_per_packet": 1, "columns_per_frame": 2,
      "udp_profile_lidar": "RNG19_RFL8_SIG16_NIR16"},
    "beam_altitude_angles": [0, 0], "beam_azimuth_angles": [0, 0],
    "beam_to_lidar_transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1],
    "lidar_to_sensor_transform": [1,0,0,0, 0,1,0,0, 0,0,1,0, 0,0,0,1]})";
  return drivers::parse_ouster_metadata(json, "2x2.json");
}

TEST(OusterXyz, HandCheckableCase) {
  const drivers::OusterDecoder dec(two_by_two());
  // Identity transforms, zero angles, W = H = 2: ranges [[1000, 2000], [3000, 4000]] mm.
  const std::uint32_t r[2][2] = {{1000, 2000}, {3000, 4000}};
  const double want[2][2] = {{1, -2}, {3, -4}};
  for (std::size_t u = 0; u < 2; ++u)
    for (std::size_t v = 0; v < 2; ++v) {
      const auto p = dec.xyz(u, v, r[u][v]);
      EXPECT_NEAR(p[0], want[u][v], 1e-12);
      EXPECT_NEAR(p[1], 0.0, 1e-12);
      EXPECT_NEAR(p[2], 0.0, 1e-12);
    }
  EXPECT_EQ(dec.xyz(0, 0, 0), (std::array<double, 3>{0, 0, 0}));
}

TEST(OusterPackets, MalformedPacketsAreCountedNotDecoded) {
  const auto meta = two_by_two();
  drivers::OusterDecoder dec(meta);
  std::vector<std::byte> p(meta.packet_size());
  const std::uint16_t type = 1;
  std::memcpy(p.data(), &type, 2);
  std::vector<OusterFrame> done;
  EXPECT_EQ(dec.add(p, done), drivers::OusterPacketError::kNone);
  EXPECT_EQ(dec.add(std::span(p).first(p.size() - 1), done), drivers::OusterPacketError::kWrongSize);
  auto bad_id = p;
  const std::uint16_t id = 7;  // beyond columns_per_frame
  std::memcpy(bad_id.data() + 32 + 8, &id, 2);
  EXPECT_EQ(dec.add(bad_id, done), drivers::OusterPacketError::kBadMeasurementId);
  auto imu = p;
  const std::uint16_t imu_type = 2;
  std::memcpy(imu.data(), &imu_type, 2);
  EXPECT_EQ(dec.add(imu, done), drivers::OusterPacketError::kBadPacketType);
  std::mt19937 rng(3);
  for (int k = 0; k < 2000; ++k) {
    auto m = p;
    for (int n = 0; n < 6; ++n) m[rng() % m.size()] = static_cast<std::byte>(rng());
    (void)dec.add(m, done);
  }
  EXPECT_TRUE(dec.flush().has_value());
}

TEST(OusterMetadata, ErrorsNameTheKey) {
  auto expect_error = [](const std::string& json, const std::string& part) {
    try {
      drivers::parse_ouster_metadata(json, "m.json");
      FAIL() << json;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("m.json"), std::string::npos);
    }
  };
  expect_error("{nope", "not valid JSON");
  expect_error(R"({"data_format": {"columns_per_packet": 16, "columns_per_frame": 1024}})", "pixels_per_column");
  expect_error(R"({"data_format": {"pixels_per_column": 2, "columns_per_packet": 1, "columns_per_frame": 2},
      "beam_altitude_angles": [0], "beam_azimuth_angles": [0, 0]})", "beam angle lists");
  // Found by fuzz_ouster: a count of 6.7e58 was cast to an integer (undefined behaviour); wrong
  // types and lengths escaped as the JSON library's own exceptions.
  const std::string layout = R"("beam_altitude_angles": [0, 0], "beam_azimuth_angles": [0, 0])";
  expect_error(R"({"data_format": {"pixels_per_column": 6.66667e58, "columns_per_packet": 1, "columns_per_frame": 2}, )" + layout + "}",
               "'data_format/pixels_per_column' is not an integer in range");
  expect_error(R"({"data_format": {"pixels_per_column": 2, "columns_per_packet": -1, "columns_per_frame": 2}, )" + layout + "}",
               "is not an integer in range");
  expect_error(R"({"udp_port_lidar": 70000, "data_format": {"pixels_per_column": 2, "columns_per_packet": 1, "columns_per_frame": 2}, )" +
                   layout + "}",
               "'udp_port_lidar' is not an integer in range");
  expect_error(R"({"data_format": {"pixels_per_column": 2, "columns_per_packet": 1, "columns_per_frame": 2, "pixel_shift_by_row": "x"}, )" +
                   layout + "}",
               "'pixel_shift_by_row' is not a list");
  expect_error(R"({"data_format": {"pixels_per_column": 2, "columns_per_packet": 1, "columns_per_frame": 2}, )" + layout +
                   R"(, "lidar_to_sensor_transform": [1, 0, 0]})",
               "'lidar_to_sensor_transform' has 3 entries, not 16");
}

TEST(OusterMetadata, NestedFormAndDefaults) {
  const std::string json = R"({"sensor_info": {"prod_line": "OS-1-64"},
    "lidar_data_format": {"pixels_per_column": 2, "columns_per_packet": 16, "columns_per_frame": 512,
                          "udp_profile_lidar": "RNG15_RFL8_NIR8"},
    "beam_intrinsics": {"beam_altitude_angles": [1, -1], "beam_azimuth_angles": [2, 2]}})";
  const auto m = drivers::parse_ouster_metadata(json, "nested.json");
  EXPECT_EQ(m.profile, drivers::OusterProfile::Rng15Rfl8Nir8);
  EXPECT_EQ(m.columns_per_frame, 512u);
  EXPECT_DOUBLE_EQ(m.beam_to_lidar[3], 15.806);  // the OS-1 default beam origin
  EXPECT_DOUBLE_EQ(m.lidar_to_sensor[11], 36.18);
  EXPECT_EQ(m.packet_size(), 32u + 16u * (12u + 2u * 4u) + 32u);
}

std::vector<std::vector<std::byte>> lidar_packets(const std::filesystem::path& pcap, std::uint16_t port) {
  io::PcapReader r(pcap.string());
  r.set_port_filter({port});
  std::vector<std::vector<std::byte>> out;
  io::UdpDatagram d;
  while (r.next(d)) out.emplace_back(d.payload.begin(), d.payload.end());
  return out;
}

TEST(OusterEdge, CrcCarryingPacketsVerifyAndACorruptOneFails) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto meta = drivers::read_ouster_metadata((data / "ouster/edge/crc_test.json").string());
  EXPECT_TRUE(meta.crc) << meta.firmware;
  const auto packets = lidar_packets(data / "ouster/edge/crc_test.pcap", meta.udp_port_lidar);
  ASSERT_FALSE(packets.empty());
  drivers::OusterDecoder dec(meta);
  std::vector<OusterFrame> done;
  for (const auto& p : packets) EXPECT_EQ(dec.add(p, done), drivers::OusterPacketError::kNone);
  auto bad = packets.front();
  bad[100] ^= std::byte{1};
  EXPECT_EQ(dec.add(bad, done), drivers::OusterPacketError::kCrcMismatch);
}

TEST(OusterEdge, EmptyWindowedAndImuOnlyCaptures) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto edge = data / "ouster/edge";
  // An empty capture: no frames, no error.
  EXPECT_TRUE(decode(edge / "empty_pcap.pcap", drivers::read_ouster_metadata((edge / "empty_pcap.json").string())).empty());
  // A column window of [1, 256]: only those columns arrive, on the port the metadata names.
  const auto wmeta = drivers::read_ouster_metadata((edge / "windowed_frame1_0.json").string());
  EXPECT_EQ(wmeta.column_window, (std::array<std::size_t, 2>{1, 256}));
  drivers::OusterDecoder wdec(wmeta);
  std::vector<OusterFrame> frames;
  for (const auto& p : lidar_packets(edge / "windowed_frame1.pcap", wmeta.udp_port_lidar))
    EXPECT_EQ(wdec.add(p, frames), drivers::OusterPacketError::kNone);
  if (auto f = wdec.flush()) frames.push_back(std::move(*f));
  ASSERT_FALSE(frames.empty());
  for (const auto& f : frames) {
    std::size_t valid_outside = 0, valid_inside = 0;
    for (std::size_t v = 0; v < f.width; ++v) {
      const bool valid = f.status[v] & 1;
      (v < 1 || v > 256 ? valid_outside : valid_inside) += valid;
    }
    EXPECT_EQ(valid_outside, 0u);  // columns outside the window come flagged invalid
    EXPECT_GT(valid_inside, 0u);
  }
  // IMU only, with a lidar profile we do not decode: the metadata still reads, lidar packets would be
  // refused with a reason, and there are none.
  const auto imeta = drivers::read_ouster_metadata((edge / "imu_zm_no_lidar_0.json").string());
  EXPECT_EQ(imeta.unsupported_profile, "RNG19_RFL8_SIG16_NIR16_ZONE16");
  drivers::OusterDecoder idec(imeta);
  std::vector<std::byte> fake(imeta.packet_size());
  EXPECT_EQ(idec.add(fake, frames), drivers::OusterPacketError::kUnsupportedProfile);
}

TEST(OusterImu, LegacyImuPackets) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto packets = lidar_packets(data / "ouster/OS-2-128-U1_v2.3.0_1024x10.pcap", 7503);
  ASSERT_EQ(packets.size(), 10u);  // SOURCES.md: 10 IMU packets
  for (const auto& p : packets) {
    const auto imu = drivers::decode_ouster_imu(p);
    ASSERT_TRUE(imu);
    // A sensor at rest: about 1 g in total, small rotation rates.
    const double g = std::sqrt(imu->acceleration[0] * imu->acceleration[0] + imu->acceleration[1] * imu->acceleration[1] +
                               imu->acceleration[2] * imu->acceleration[2]);
    EXPECT_NEAR(g, 1.0, 0.1);
    for (float w : imu->angular_velocity) EXPECT_LT(std::abs(w), 20.f);
    EXPECT_GT(imu->sys_ts, 0u);
  }
  EXPECT_FALSE(drivers::decode_ouster_imu(std::span(packets[0]).first(47)));
}

TEST(OusterCrc, Crc64OfTheCheckString) {
  const std::string s = "123456789";
  EXPECT_EQ(drivers::crc64_ouster(std::as_bytes(std::span(s))), 0x995DC9BBDF1939FAull);  // CRC-64/XZ check value
}

}  // namespace
}  // namespace ndtloc
