// Velodyne decoding against nebula's expected clouds and MRPT's scan counts (real captures), and
// hand-built packets for every model's tables.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <functional>
#include <fstream>
#include <random>
#include <unordered_map>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/drivers/scan_assembler.hpp"
#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/drivers/velodyne_position.hpp"
#include "ndtloc/io/pcap.hpp"
#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc {
namespace {

using drivers::LidarPoint;
using drivers::Scan;
using drivers::VelodyneModel;

struct Decoded {
  std::vector<Scan> scans;  // closed by a cut, then the flushed rest
  std::size_t packets = 0, skipped = 0;
};

Decoded decode_capture(const std::string& pcap_path, VelodyneModel model, const drivers::VelodyneCalibration& cal,
                       drivers::ReturnSelection returns, double cut,
                       drivers::AzimuthModel azimuth = drivers::AzimuthModel::PerFiring) {
  io::PcapReader pcap(pcap_path);
  pcap.set_port_filter({2368});
  drivers::VelodyneDecoder decoder(model, cal, returns, azimuth);
  drivers::ScanAssembler assembler(cut);
  Decoded out;
  std::vector<LidarPoint> points;
  io::UdpDatagram d;
  while (pcap.next(d)) {
    ++out.packets;
    const auto info = drivers::VelodyneDecoder::info(d.payload);
    if (!info) {
      ++out.skipped;
      continue;
    }
    points.clear();
    const double hour = drivers::velodyne_hour_base(d.stamp_ns * 1e-9, info->top_of_hour_us);
    if (decoder.decode(d.payload, hour, points) != drivers::PacketError::kNone) {
      ++out.skipped;
      continue;
    }
    assembler.add(points, out.scans);
  }
  if (auto last = assembler.flush()) out.scans.push_back(std::move(*last));
  return out;
}

// Fraction of `expected` points with a decoded point within `tol` metres.
double matched_fraction(const std::vector<Eigen::Vector3f>& expected, const std::vector<Eigen::Vector3f>& decoded,
                        double tol) {
  auto key = [&](const Eigen::Vector3f& p, int dx, int dy, int dz) {
    const auto ix = static_cast<std::int64_t>(std::floor(p.x() / tol)) + dx;
    const auto iy = static_cast<std::int64_t>(std::floor(p.y() / tol)) + dy;
    const auto iz = static_cast<std::int64_t>(std::floor(p.z() / tol)) + dz;
    return (ix * 73856093) ^ (iy * 19349669) ^ (iz * 83492791);
  };
  std::unordered_multimap<std::int64_t, Eigen::Vector3f> grid;
  for (const auto& p : decoded) grid.emplace(key(p, 0, 0, 0), p);
  std::size_t hit = 0;
  for (const auto& e : expected) {
    bool found = false;
    for (int dx = -1; dx <= 1 && !found; ++dx)
      for (int dy = -1; dy <= 1 && !found; ++dy)
        for (int dz = -1; dz <= 1 && !found; ++dz) {
          auto [b, en] = grid.equal_range(key(e, dx, dy, dz));
          for (auto it = b; it != en; ++it)
            if ((it->second - e).norm() <= tol) {
              found = true;
              break;
            }
        }
    hit += found;
  }
  return expected.empty() ? 0.0 : static_cast<double>(hit) / static_cast<double>(expected.size());
}

struct NebulaCase {
  const char* dir;
  VelodyneModel model;
  const char* calibration;
  drivers::ReturnSelection returns;
  double min_range, max_range, phase;
  double min_angle, max_angle;  // cloud angle window, degrees
  double seam_band = 0;         // degrees either side of the seam left out of the count comparison
};

// nebula's clouds, cut its way: a packet whose block azimuths pass the scan phase (within it, or against
// the previous packet's first block) completes the cloud it belongs to; then the same range and angle
// filters. In this mode the points' azimuths are the ones nebula filters on.
std::vector<std::vector<Eigen::Vector3f>> nebula_clouds(const std::filesystem::path& pcap_path,
                                                        const drivers::VelodyneCalibration& cal, const NebulaCase& c) {
  io::PcapReader pcap(pcap_path.string());
  pcap.set_port_filter({2368});
  drivers::VelodyneDecoder decoder(c.model, cal, c.returns, drivers::AzimuthModel::Nebula);
  std::vector<std::vector<Eigen::Vector3f>> clouds(1);
  std::vector<LidarPoint> points;
  io::UdpDatagram d;
  const auto phase = static_cast<std::uint32_t>(std::lround(c.phase * 100));
  auto phased = [&](std::size_t offset) {
    const std::uint32_t az = std::to_integer<std::uint32_t>(d.payload[offset]) |
                             (std::to_integer<std::uint32_t>(d.payload[offset + 1]) << 8);
    return (36000 + az - phase) % 36000;
  };
  std::size_t in_cloud = 0;
  std::uint32_t previous_first = 0;
  while (pcap.next(d)) {
    const auto info = drivers::VelodyneDecoder::info(d.payload);
    if (!info) continue;
    points.clear();
    const double hour = drivers::velodyne_hour_base(d.stamp_ns * 1e-9, info->top_of_hour_us);
    if (decoder.decode(d.payload, hour, points) != drivers::PacketError::kNone) continue;
    for (const auto& p : points) {
      if (!(p.distance > c.min_range && p.distance < c.max_range)) continue;
      const bool inside = c.min_angle <= c.max_angle ? (p.azimuth >= c.min_angle && p.azimuth <= c.max_angle)
                                                     : (p.azimuth >= c.min_angle || p.azimuth <= c.max_angle);
      if (inside) clouds.back().emplace_back(p.x, p.y, p.z);
    }
    const std::uint32_t first = phased(2), last = phased(11 * 100 + 2);
    if (++in_cloud > 1 && (last < first || first < previous_first)) {
      clouds.emplace_back();
      in_cloud = 0;
    }
    previous_first = first;
  }
  return clouds;
}

// Points whose horizontal angle lies more than `band` degrees from `seam`.
std::size_t count_away_from(const std::vector<Eigen::Vector3f>& cloud, double seam, double band) {
  return static_cast<std::size_t>(std::count_if(cloud.begin(), cloud.end(), [&](const Eigen::Vector3f& p) {
    const double a = std::atan2(-p.y(), p.x()) * 180.0 / M_PI;  // the sensor's clockwise azimuth
    return std::abs(std::remainder(a - seam, 360.0)) > band;
  }));
}

void check_nebula(const NebulaCase& c) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto dir = data / "velodyne/nebula" / c.dir;
  const auto cal = drivers::read_velodyne_calibration((data / "velodyne/nebula/calibration" / c.calibration).string(), c.model);
  const auto expected = finite_points(io::read_pcd((dir / "expected.pcd").string()));
  // nebula's cloud is one of the rotations; find it, then hold it to the tolerances.
  double best = 0;
  std::vector<Eigen::Vector3f> best_cloud;
  for (auto& cloud : nebula_clouds(dir / "packets.pcap", cal, c)) {
    const double f = matched_fraction(expected, cloud, 0.01);
    if (f > best) best = f, best_cloud = std::move(cloud);
  }
  EXPECT_GE(best, 0.995) << "best rotation matched " << best;
  const auto decoded = static_cast<double>(count_away_from(best_cloud, c.phase, c.seam_band));
  const auto reference = static_cast<double>(count_away_from(expected, c.phase, c.seam_band));
  EXPECT_NEAR(decoded, reference, 0.005 * reference);
}

// Decoded with nebula's azimuth conventions (AzimuthModel::Nebula), which differ from the firing-time
// interpolation by up to a block's rotation.
TEST(VelodyneNebula, Vlp16DualReturn) {
  check_nebula({"vlp16", VelodyneModel::VLP16, "VLP16.yaml", drivers::ReturnSelection::Dual, 0.3, 300, 0, 0, 360});
}
TEST(VelodyneNebula, Vlp32cStrongest) {
  check_nebula({"vlp32", VelodyneModel::VLP32C, "VLP32.yaml", drivers::ReturnSelection::Strongest, 0.4, 50, 180, 270, 90});
}
// nebula's VLS-128 cloud is thinner within ~6 degrees of the seam (its lasers' rotation corrections):
// it ends where the recording driver ended its scan message, a packet before the wrap (not in the
// pcap), and has no points at all in the last degree before 0 (nebula of the time wrapped negative
// corrected angles badly). The count is compared away from the seam; the match covers everything.
TEST(VelodyneNebula, Vls128) {
  check_nebula({"vls128", VelodyneModel::VLS128, "VLS128.yaml", drivers::ReturnSelection::Dual, 0.3, 300, 0, 0, 360, 8});
}

TEST(VelodyneMrpt, ScanCounts) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  const auto hdl = decode_capture((data / "velodyne/mrpt/sample_velodyne_hdl32.pcap").string(), VelodyneModel::HDL32E,
                                  *drivers::default_velodyne_calibration(VelodyneModel::HDL32E),
                                  drivers::ReturnSelection::Dual, 0);
  const auto vlp = decode_capture((data / "velodyne/mrpt/sample_velodyne_vlp16_gps.pcap").string(), VelodyneModel::VLP16,
                                  *drivers::default_velodyne_calibration(VelodyneModel::VLP16),
                                  drivers::ReturnSelection::Dual, 0);
  // Rotations closed by a wrap (MRPT's count): all but the flushed remainder.
  EXPECT_EQ(hdl.scans.size() - 1, 3u);
  EXPECT_EQ(vlp.scans.size() - 1, 4u);
  EXPECT_EQ(hdl.packets, 500u);
  EXPECT_EQ(vlp.packets, 293u);  // data port only; the 57 position packets go to 8308
  EXPECT_TRUE(hdl.scans.front().partial);
  EXPECT_FALSE(hdl.scans[1].partial);
}

// ---- hand-built packets ---------------------------------------------------------------------------

using BlockField = std::function<std::uint16_t(std::size_t)>;  // a block's flag or azimuth by its index

std::vector<std::byte> packet(const BlockField& flag_of, const BlockField& azimuth_of,
                              std::uint8_t mode, std::uint8_t product, std::uint16_t raw = 5000) {
  std::vector<std::byte> p(1206);
  for (std::size_t b = 0; b < 12; ++b) {
    const std::uint16_t flag = flag_of(b), az = azimuth_of(b);
    std::memcpy(&p[100 * b], &flag, 2);
    std::memcpy(&p[100 * b + 2], &az, 2);
    for (std::size_t j = 0; j < 32; ++j) {
      const std::uint16_t d = raw;
      std::memcpy(&p[100 * b + 4 + 3 * j], &d, 2);
      p[100 * b + 6 + 3 * j] = std::byte{static_cast<unsigned char>(j)};
    }
  }
  const std::uint32_t t = 1000000;
  std::memcpy(&p[1200], &t, 4);
  p[1204] = std::byte{mode};
  p[1205] = std::byte{product};
  return p;
}

TEST(VelodynePackets, Vlp16GeometryAndTiming) {
  const auto p = packet([](std::size_t) -> std::uint16_t { return 0xEEFF; },
                        [](std::size_t b) -> std::uint16_t { return static_cast<std::uint16_t>(9000 + 40 * b); }, 0x37, 0x22);
  drivers::VelodyneDecoder dec(VelodyneModel::VLP16, *drivers::default_velodyne_calibration(VelodyneModel::VLP16),
                               drivers::ReturnSelection::Dual);
  std::vector<LidarPoint> out;
  ASSERT_EQ(dec.decode(p, 3600.0, out), drivers::PacketError::kNone);
  ASSERT_EQ(out.size(), 12u * 32u);
  // Block 0, channel 0: laser 0 at -15 degrees, azimuth 90 degrees (pointing right: -y), 10 m.
  const LidarPoint& a = out[0];
  EXPECT_NEAR(a.distance, 10.0, 1e-6);
  EXPECT_NEAR(a.x, 0.0, 1e-4);
  EXPECT_NEAR(a.y, -10.0 * std::cos(15 * M_PI / 180), 1e-4);
  EXPECT_NEAR(a.z, -10.0 * std::sin(15 * M_PI / 180), 1e-4);
  EXPECT_EQ(a.ring, 0);
  EXPECT_NEAR(a.stamp, 3600.0 + 1.0, 1e-9);
  // Channel 17 = laser 1 of the second firing sequence: 55.296 + 2.304 us later, azimuth interpolated.
  const LidarPoint& b = out[17];
  EXPECT_EQ(b.channel, 1);
  EXPECT_EQ(b.ring, 8);  // +1 degree is the 9th lowest
  EXPECT_NEAR((b.stamp - a.stamp) * 1e6, 55.296 + 2.304, 1e-6);
  const double rate = 0.40 / 110.592;  // degrees per us from the block azimuths
  EXPECT_NEAR(b.azimuth, 90.0 + rate * (55.296 + 2.304), 1e-3);
  EXPECT_EQ(out[32].stamp - a.stamp > 110e-6, true);
}

TEST(VelodynePackets, DualReturnPairsAndDuplicates) {
  auto p = packet([](std::size_t) -> std::uint16_t { return 0xEEFF; },
                  [](std::size_t b) -> std::uint16_t { return static_cast<std::uint16_t>(100 + 40 * (b / 2)); }, 0x39, 0x22);
  // Block 1 (strongest of pair 0): channel 0 differs from the last return, the rest repeat it.
  const std::uint16_t other = 7000;
  std::memcpy(&p[100 + 4], &other, 2);
  drivers::VelodyneDecoder both(VelodyneModel::VLP16, *drivers::default_velodyne_calibration(VelodyneModel::VLP16),
                                drivers::ReturnSelection::Dual);
  std::vector<LidarPoint> out;
  ASSERT_EQ(both.decode(p, 0, out), drivers::PacketError::kNone);
  EXPECT_EQ(out.size(), 6u * 32u + 1u);  // one strongest echo differs
  EXPECT_EQ(out[32].return_type, drivers::kReturnStrongest);
  EXPECT_NEAR(out[32].distance, 14.0, 1e-6);
  drivers::VelodyneDecoder last(VelodyneModel::VLP16, *drivers::default_velodyne_calibration(VelodyneModel::VLP16),
                                drivers::ReturnSelection::Last);
  out.clear();
  last.decode(p, 0, out);
  EXPECT_EQ(out.size(), 6u * 32u);
  for (const auto& q : out) EXPECT_EQ(q.return_type, drivers::kReturnLast);
}

TEST(VelodynePackets, ModelsTimingTables) {
  auto flags = [](std::size_t) -> std::uint16_t { return 0xEEFF; };
  auto az = [](std::size_t b) -> std::uint16_t { return static_cast<std::uint16_t>(1000 + 20 * b); };
  struct Case {
    VelodyneModel m;
    std::uint8_t product;
    double block_us, channel_us;  // firing offset of block 1 channel 0, and of channel 3 in block 0
    double resolution;
  };
  for (const Case& c : {Case{VelodyneModel::HDL32E, 0x21, 46.080, 3 * 1.152, 0.002},
                        Case{VelodyneModel::VLP32C, 0x28, 55.296, 1 * 2.304, 0.004}}) {
    const auto p = packet(flags, az, 0x37, c.product);
    drivers::VelodyneDecoder dec(c.m, *drivers::default_velodyne_calibration(c.m), drivers::ReturnSelection::Dual);
    std::vector<LidarPoint> out;
    ASSERT_EQ(dec.decode(p, 0, out), drivers::PacketError::kNone);
    ASSERT_EQ(out.size(), 384u);
    EXPECT_NEAR((out[32].stamp - out[0].stamp) * 1e6, c.block_us, 1e-6) << to_string(c.m);
    EXPECT_NEAR((out[3].stamp - out[0].stamp) * 1e6, c.channel_us, 1e-6) << to_string(c.m);
    EXPECT_NEAR(out[0].distance, 5000 * c.resolution, 1e-6);
  }
}

TEST(VelodynePackets, Vls128TimingTableAndDualLayout) {
  // Four banks fire together: blocks 4g..4g+3 share firing group g's azimuth.
  auto flags = [](std::size_t b) -> std::uint16_t { return std::array<std::uint16_t, 4>{0xEEFF, 0xDDFF, 0xCCFF, 0xBBFF}[b % 4]; };
  auto az = [](std::size_t b) -> std::uint16_t { return static_cast<std::uint16_t>(1000 + 20 * (b / 4)); };
  drivers::VelodyneCalibration cal;
  cal.distance_resolution = 0.004;
  cal.lasers.resize(128);
  cal.finalize();
  drivers::VelodyneDecoder dec(VelodyneModel::VLS128, cal, drivers::ReturnSelection::Dual);
  std::vector<LidarPoint> out;
  ASSERT_EQ(dec.decode(packet(flags, az, 0x37, 0xA1), 0, out), drivers::PacketError::kNone);
  ASSERT_EQ(out.size(), 384u);
  // Laser l of firing group g fires 53.3 g + 2.665 (l / 8 + l / 64) - 8.7 us after the packet stamp
  // (the manual's table: eight lasers at a time, a pause after the 8th of 16 firings).
  for (std::size_t i : {0u, 7u, 8u, 31u, 32u, 63u, 64u, 96u, 127u, 128u, 200u, 383u}) {
    const std::size_t g = i / 128, l = i % 128;
    EXPECT_EQ(out[i].channel, l);
    const double us = 53.3 * g + 2.665 * static_cast<double>(l / 8 + l / 64) - 8.7;
    EXPECT_NEAR((out[i].stamp - 1.0) * 1e6, us, 1e-6) << "point " << i;
    // Azimuth along the rotation: 0.2 degrees per 53.3 us firing group.
    EXPECT_NEAR(out[i].azimuth, 10.0 + 0.2 / 53.3 * (us + 8.7), 1e-4) << "point " << i;
  }
  EXPECT_NEAR(out[0].distance, 20.0, 1e-6);  // 4 mm counts

  // Dual: blocks 0-3 the last returns of the four banks, 4-7 the strongest, 8-11 unused (any flag).
  auto dual_flags = [](std::size_t b) -> std::uint16_t {
    return b >= 8 ? 0 : std::array<std::uint16_t, 4>{0xEEFF, 0xDDFF, 0xCCFF, 0xBBFF}[b % 4];
  };
  auto p = packet(dual_flags, [](std::size_t) -> std::uint16_t { return 1000; }, 0x39, 0xA1);
  const std::uint16_t strongest = 6000;  // bank 2 channel 5's strongest echo differs from its last
  std::memcpy(&p[100 * 6 + 4 + 3 * 5], &strongest, 2);
  out.clear();
  ASSERT_EQ(dec.decode(p, 0, out), drivers::PacketError::kNone);
  ASSERT_EQ(out.size(), 129u);  // 128 last returns + the one strongest that differs
  EXPECT_EQ(out.back().channel, 64 + 5);
  EXPECT_EQ(out.back().return_type, drivers::kReturnStrongest);
  EXPECT_NEAR(out.back().distance, 24.0, 1e-6);
  EXPECT_EQ(out.back().stamp, out[64 + 5].stamp);  // the same firing
  EXPECT_EQ(dec.return_mode(), "dual");
}

drivers::VelodyneCalibration fan64() {
  drivers::VelodyneCalibration c;
  c.distance_resolution = 0.002;
  for (int i = 0; i < 64; ++i) {
    drivers::VelodyneLaser l;
    l.vertical = (-24.0 + 26.0 * i / 63.0) * M_PI / 180.0;
    c.lasers.push_back(l);
  }
  c.finalize();
  return c;
}

// The decoder's float geometry against the manual's formulas evaluated in double, for random returns
// and calibrations with every correction (VLP-32C offsets; HDL-64E S3 two-point distances and focal
// intensities), around the azimuth wrap too. Azimuth and distance come from the point itself (their
// own tests pin them); this checks the xyz and intensity built from them.
TEST(VelodynePackets, GeometryMatchesTheManualInDouble) {
  std::mt19937 rng(7);
  auto uniform = [&](double a, double b) { return std::uniform_real_distribution<double>(a, b)(rng); };
  for (const VelodyneModel m : {VelodyneModel::VLP32C, VelodyneModel::HDL64E_S3}) {
    const bool hdl64 = m == VelodyneModel::HDL64E_S3;
    drivers::VelodyneCalibration cal = hdl64 ? fan64() : *drivers::default_velodyne_calibration(m);
    for (auto& l : cal.lasers) {
      l.rotation = uniform(-0.1, 0.1);
      l.vertical_offset = uniform(-0.2, 0.2);
      l.horizontal_offset = uniform(-0.05, 0.05);
      l.distance_offset = uniform(-0.1, 1.5);
      if (hdl64) {
        l.two_point = true;
        l.distance_offset_x = l.distance_offset + uniform(-0.3, 0.3);  // large, for a sensitive test
        l.distance_offset_y = l.distance_offset + uniform(-0.3, 0.3);
        l.focal_distance = uniform(0, 5000), l.focal_slope = uniform(0, 2);
        l.min_intensity = 5, l.max_intensity = 230;
      }
    }
    cal.finalize();
    drivers::VelodyneDecoder dec(m, cal, drivers::ReturnSelection::Dual);
    for (std::uint16_t start : {0, 4500, 13510, 17990, 29000, 35950}) {
      auto p = packet([&](std::size_t b) -> std::uint16_t { return hdl64 && b % 2 ? 0xDDFF : 0xEEFF; },
                      [&](std::size_t b) -> std::uint16_t {
                        return static_cast<std::uint16_t>((start + 20 * (hdl64 ? b / 2 : b)) % 36000);
                      },
                      0x37, 0x28);
      for (std::size_t b = 0; b < 12; ++b)
        for (std::size_t j = 0; j < 32; ++j) {
          const auto d = static_cast<std::uint16_t>(rng() % 4 == 0 ? 0 : 1000 + rng() % 50000);
          std::memcpy(&p[100 * b + 4 + 3 * j], &d, 2);
          p[100 * b + 6 + 3 * j] = static_cast<std::byte>(rng());
        }
      std::vector<LidarPoint> out;
      ASSERT_EQ(dec.decode(p, 0, out), drivers::PacketError::kNone);
      // Points come in block and channel order, without the zero ranges.
      std::size_t k = 0;
      for (std::size_t b = 0; b < 12; ++b)
        for (std::size_t j = 0; j < 32; ++j) {
          std::uint16_t raw;
          std::memcpy(&raw, &p[100 * b + 4 + 3 * j], 2);
          if (raw == 0) continue;
          ASSERT_LT(k, out.size());
          const LidarPoint& q = out[k++];
          ASSERT_EQ(q.channel, (hdl64 ? 32 * (b % 2) : 0) + j);
          const drivers::VelodyneLaser& l = cal.lasers[q.channel];
          const double d = raw * cal.distance_resolution + l.distance_offset;
          EXPECT_EQ(q.distance, static_cast<float>(d));
          const double alpha = q.azimuth * M_PI / 180.0 - l.rotation;
          const double cv = std::cos(l.vertical), sv = std::sin(l.vertical), ca = std::cos(alpha), sa = std::sin(alpha);
          double dx = d, dy = d;
          if (l.two_point) {
            const double xy = d * cv - l.vertical_offset * sv;
            const double xx = std::abs(xy * sa - l.horizontal_offset * ca), yy = std::abs(xy * ca + l.horizontal_offset * sa);
            dx = d + (l.distance_offset - l.distance_offset_x) * (xx - 2.4) / 22.64 + l.distance_offset_x - l.distance_offset;
            dy = d + (l.distance_offset - l.distance_offset_y) * (yy - 1.93) / 23.11 + l.distance_offset_y - l.distance_offset;
          }
          const double x_manual = (dx * cv - l.vertical_offset * sv) * sa - l.horizontal_offset * ca;
          const double y_manual = (dy * cv - l.vertical_offset * sv) * ca + l.horizontal_offset * sa;
          EXPECT_NEAR(q.x, y_manual, 2e-4) << to_string(m) << " channel " << q.channel;
          EXPECT_NEAR(q.y, -x_manual, 2e-4) << to_string(m) << " channel " << q.channel;
          EXPECT_NEAR(q.z, dy * sv + l.vertical_offset * cv, 2e-4) << to_string(m) << " channel " << q.channel;
          double intensity = std::to_integer<unsigned>(p[100 * b + 6 + 3 * j]);
          if (hdl64) {
            const double f = 256.0 * std::pow(1.0 - l.focal_distance / 13100.0, 2), r = 1.0 - raw / 65535.0;
            intensity = std::clamp(intensity + l.focal_slope * std::abs(f - 256.0 * r * r), 5.0, 230.0);
          }
          EXPECT_NEAR(q.intensity, intensity, 1e-3) << to_string(m) << " channel " << q.channel;
        }
      EXPECT_EQ(k, out.size());
    }
  }
}

// The timing the simulator fires by is the decoder's, and the manuals' figures.
TEST(VelodynePackets, FiringTimingOfEachModel) {
  using drivers::velodyne_firing_period_us;
  using drivers::velodyne_laser_delay_us;
  EXPECT_NEAR(velodyne_firing_period_us(VelodyneModel::VLP16), 55.296, 1e-9);
  EXPECT_NEAR(velodyne_laser_delay_us(VelodyneModel::VLP16, 15), 15 * 2.304, 1e-9);
  EXPECT_NEAR(velodyne_firing_period_us(VelodyneModel::VLP32C), 55.296, 1e-9);
  EXPECT_NEAR(velodyne_laser_delay_us(VelodyneModel::VLP32C, 5), 2 * 2.304, 1e-9);  // fired in pairs
  EXPECT_NEAR(velodyne_firing_period_us(VelodyneModel::HDL32E), 46.080, 1e-9);
  EXPECT_NEAR(velodyne_laser_delay_us(VelodyneModel::HDL32E, 3), 3 * 1.152, 1e-9);
  EXPECT_NEAR(velodyne_firing_period_us(VelodyneModel::HDL64E_S3), 57.6, 1e-9);
  EXPECT_NEAR(velodyne_laser_delay_us(VelodyneModel::HDL64E_S3, 32 + 5), 7.2 + 1.3, 1e-9);  // lower bank
  EXPECT_NEAR(velodyne_firing_period_us(VelodyneModel::VLS128), 53.3, 1e-9);
  EXPECT_NEAR(velodyne_laser_delay_us(VelodyneModel::VLS128, 64), 9 * 2.665, 1e-9);  // the pause after 8
}

TEST(VelodynePackets, MalformedPacketsAreRejectedWhole) {
  drivers::VelodyneDecoder dec(VelodyneModel::VLP16, *drivers::default_velodyne_calibration(VelodyneModel::VLP16),
                               drivers::ReturnSelection::Dual);
  std::vector<LidarPoint> out;
  auto good = packet([](std::size_t) -> std::uint16_t { return 0xEEFF; },
                     [](std::size_t b) -> std::uint16_t { return static_cast<std::uint16_t>(40 * b); }, 0x37, 0x22);
  EXPECT_EQ(dec.decode(std::span(good).first(1205), 0, out), drivers::PacketError::kWrongSize);
  auto bad_flag = good;
  bad_flag[700] = std::byte{0x12};
  EXPECT_EQ(dec.decode(bad_flag, 0, out), drivers::PacketError::kBadBlockFlag);
  auto bad_azimuth = good;
  const std::uint16_t az = 36000;
  std::memcpy(&bad_azimuth[1102], &az, 2);
  EXPECT_EQ(dec.decode(bad_azimuth, 0, out), drivers::PacketError::kAzimuthOutOfRange);
  EXPECT_TRUE(out.empty());  // nothing from a rejected packet
  // Random mutations never crash (run under the sanitizers in CI).
  std::mt19937 rng(5);
  for (int k = 0; k < 3000; ++k) {
    auto m = good;
    for (int n = 0; n < 8; ++n) m[rng() % m.size()] = static_cast<std::byte>(rng());
    out.clear();
    (void)dec.decode(m, 0, out);
    for (const auto& q : out) ASSERT_TRUE(std::isfinite(q.x) && std::isfinite(q.stamp));
  }
}

TEST(VelodyneCalibration, RejectsBrokenFiles) {
  testing::TempDir dir;
  std::ofstream(dir.file("bad.yaml")) << "lasers: [{laser_id: 0, vert_correction: abc}]\n";
  EXPECT_THROW(drivers::read_velodyne_calibration(dir.file("bad.yaml"), VelodyneModel::VLP16), std::runtime_error);
  std::ofstream(dir.file("none.yaml")) << "foo: 1\n";
  EXPECT_THROW(drivers::read_velodyne_calibration(dir.file("none.yaml"), VelodyneModel::VLP16), std::runtime_error);
  EXPECT_THROW(drivers::read_velodyne_calibration(dir.file("missing.yaml"), VelodyneModel::VLP16), std::runtime_error);
  // A 16-laser file cannot drive a 32-laser model.
  std::string sixteen = "lasers:\n";
  for (int i = 0; i < 16; ++i) sixteen += "  - {laser_id: " + std::to_string(i) + ", vert_correction: 0.0}\n";
  std::ofstream(dir.file("16.yaml")) << sixteen;
  const auto cal = drivers::read_velodyne_calibration(dir.file("16.yaml"), VelodyneModel::HDL32E);
  EXPECT_THROW(drivers::VelodyneDecoder(VelodyneModel::HDL32E, cal, drivers::ReturnSelection::Dual), std::invalid_argument);
}

}  // namespace
}  // namespace ndtloc

namespace ndtloc {
namespace {

TEST(VelodyneCalibration, VeloViewXmlMatchesTheBuiltInTables) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  for (auto [file, model] : {std::pair{"velodyne_default_calib_VLP-16.xml", VelodyneModel::VLP16},
                             std::pair{"velodyne_default_calib_HDL-32.xml", VelodyneModel::HDL32E}}) {
    const auto xml = drivers::read_velodyne_calibration((data / "velodyne/mrpt" / file).string(), model);
    const auto builtin = *drivers::default_velodyne_calibration(model);
    ASSERT_EQ(xml.lasers.size(), builtin.lasers.size()) << file;
    for (std::size_t i = 0; i < xml.lasers.size(); ++i) {
      EXPECT_NEAR(xml.lasers[i].vertical, builtin.lasers[i].vertical, 0.01 * M_PI / 180) << file << " laser " << i;
      EXPECT_EQ(xml.lasers[i].ring, builtin.lasers[i].ring) << file << " laser " << i;
    }
    EXPECT_EQ(xml.distance_resolution, builtin.distance_resolution);
  }
}

TEST(VelodynePosition, MrptCaptureHasGpsFixes) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  io::PcapReader r((data / "velodyne/mrpt/sample_velodyne_vlp16_gps.pcap").string());
  r.set_port_filter({8308});
  io::UdpDatagram d;
  std::size_t packets = 0, fixes = 0;
  while (r.next(d)) {
    const auto pos = drivers::decode_velodyne_position(d.payload);
    ASSERT_TRUE(pos);
    ++packets;
    EXPECT_EQ(pos->pps, drivers::PpsStatus::Locked);
    if (pos->fix && pos->fix->valid) {
      ++fixes;
      EXPECT_NEAR(pos->fix->latitude, 36.0 + 49.7478558 / 60.0, 1e-3);    // Almeria
      EXPECT_NEAR(pos->fix->longitude, -(2.0 + 24.4542928 / 60.0), 1e-3);
    }
  }
  EXPECT_EQ(packets, 57u);
  EXPECT_GE(fixes, 1u);
}

TEST(VelodynePosition, NmeaChecksumAndFields) {
  const auto rmc = drivers::parse_nmea("$GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*2E");
  ASSERT_TRUE(rmc);
  EXPECT_TRUE(rmc->valid);
  EXPECT_NEAR(rmc->utc_seconds_of_day, 8 * 3600 + 18 * 60 + 2, 1e-9);
  EXPECT_NEAR(rmc->course_degrees, 212.5, 1e-9);
  EXPECT_FALSE(drivers::parse_nmea("$GPRMC,081802.00,A,3649.7478558,N,00224.4542928,W,0.034,212.5,210116,0.0,E,A*2F"));
  EXPECT_FALSE(drivers::parse_nmea("$GPXYZ,1,2*00"));
  EXPECT_FALSE(drivers::parse_nmea("garbage"));
  const auto gga = drivers::parse_nmea("$GPGGA,123519,4807.038,N,01131.000,E,1,08,0.9,545.4,M,46.9,M,,*47");
  ASSERT_TRUE(gga);
  EXPECT_NEAR(gga->latitude, 48.1173, 1e-4);
  EXPECT_NEAR(gga->longitude, 11.516667, 1e-5);
  std::vector<std::byte> short_packet(100);
  EXPECT_FALSE(drivers::decode_velodyne_position(short_packet));
}

}  // namespace
}  // namespace ndtloc

namespace ndtloc {
namespace {

std::vector<std::byte> hdl64_packet(bool dual) {
  std::vector<std::byte> p(1206);
  for (std::size_t b = 0; b < 12; ++b) {
    const std::uint16_t flag = b % 2 == 0 ? 0xEEFF : 0xDDFF;  // upper, lower
    // Single: a firing every 2 blocks. Dual: blocks i and i+2 share a firing.
    const std::uint16_t az = static_cast<std::uint16_t>(1000 + 17 * (dual ? b / 4 : b / 2));
    std::memcpy(&p[100 * b], &flag, 2);
    std::memcpy(&p[100 * b + 2], &az, 2);
    for (std::size_t j = 0; j < 32; ++j) {
      const std::uint16_t d = static_cast<std::uint16_t>(dual && (b / 2) % 2 == 1 && j == 0 ? 9000 : 5000);
      std::memcpy(&p[100 * b + 4 + 3 * j], &d, 2);
      p[100 * b + 6 + 3 * j] = std::byte{10};
    }
  }
  return p;
}

TEST(VelodynePackets, Hdl64BanksTimingAndDualDetection) {
  drivers::VelodyneDecoder dec(VelodyneModel::HDL64E_S3, fan64(), drivers::ReturnSelection::Dual);
  std::vector<LidarPoint> out;
  ASSERT_EQ(dec.decode(hdl64_packet(false), 0, out), drivers::PacketError::kNone);
  ASSERT_EQ(out.size(), 384u);
  EXPECT_EQ(dec.return_mode(), "single");  // HDL-64E packets carry no return-mode byte
  EXPECT_EQ(out[0].channel, 0);    // upper block: lasers 0-31
  EXPECT_EQ(out[32].channel, 32);  // lower block: lasers 32-63
  EXPECT_EQ(out[32].stamp, out[0].stamp);                               // upper and lower fire together
  EXPECT_NEAR((out[64].stamp - out[0].stamp) * 1e6, 57.6, 1e-6);       // next firing
  EXPECT_NEAR((out[4].stamp - out[0].stamp) * 1e6, 7.2, 1e-6);         // next four lasers
  EXPECT_NEAR((out[1].stamp - out[0].stamp) * 1e6, 1.3, 1e-6);
  for (const auto& q : out) EXPECT_EQ(q.return_type, drivers::kReturnSingle);
  // Dual: detected from the repeated azimuth; the last echo repeats the strongest except channel 0.
  out.clear();
  ASSERT_EQ(dec.decode(hdl64_packet(true), 0, out), drivers::PacketError::kNone);
  EXPECT_EQ(dec.return_mode(), "dual");
  EXPECT_EQ(out.size(), 3u * 64u + 6u);  // channel 0 of both banks differs in each of 3 firings
  std::size_t last = 0;
  for (const auto& q : out) last += q.return_type == drivers::kReturnLast;
  EXPECT_EQ(last, 6u);
  drivers::VelodyneDecoder s2(VelodyneModel::HDL64E_S2, fan64(), drivers::ReturnSelection::Strongest);
  out.clear();
  s2.decode(hdl64_packet(false), 0, out);
  EXPECT_NEAR((out[64].stamp - out[0].stamp) * 1e6, 48.0, 1e-6);
  // A VLP-style flag in an HDL-64E packet is a bad block, and an HDL-64E needs 64 lasers.
  auto bad = hdl64_packet(false);
  const std::uint16_t cc = 0xCCFF;
  std::memcpy(&bad[100], &cc, 2);
  EXPECT_EQ(dec.decode(bad, 0, out), drivers::PacketError::kBadBlockFlag);
  EXPECT_THROW(drivers::VelodyneDecoder(VelodyneModel::HDL64E_S3, *drivers::default_velodyne_calibration(VelodyneModel::HDL32E),
                                        drivers::ReturnSelection::Dual),
               std::invalid_argument);
}

TEST(VelodynePackets, Hdl64TwoPointDistanceCorrection) {
  auto cal = fan64();
  for (auto& l : cal.lasers) {
    l.distance_offset = 1.0;
    l.distance_offset_x = 1.1;
    l.distance_offset_y = 0.9;
    l.two_point = true;
  }
  drivers::VelodyneDecoder dec(VelodyneModel::HDL64E_S3, cal, drivers::ReturnSelection::Dual);
  std::vector<LidarPoint> out;
  dec.decode(hdl64_packet(false), 0, out);
  const LidarPoint& p = out[0];  // laser 0, azimuth 10 degrees, raw 5000 -> 10 m + 1 m
  const double d = 11.0, w = cal.lasers[0].vertical, a = 10.0 * M_PI / 180.0;
  const double xx = std::abs(d * std::cos(w) * std::sin(a)), yy = std::abs(d * std::cos(w) * std::cos(a));
  const double dx = d + (1.0 - 1.1) * (xx - 2.4) / (25.04 - 2.4) + 1.1 - 1.0;
  const double dy = d + (1.0 - 0.9) * (yy - 1.93) / (25.04 - 1.93) + 0.9 - 1.0;
  EXPECT_NEAR(p.x, dy * std::cos(w) * std::cos(a), 1e-4);   // x (forward) uses the y-corrected distance
  EXPECT_NEAR(p.y, -dx * std::cos(w) * std::sin(a), 1e-4);
  EXPECT_NEAR(p.z, dy * std::sin(w), 1e-4);
}

TEST(VelodyneCalibration, Hdl64FilesRead) {
  NDTLOC_SHARED_DATA_OR_SKIP(data);
  for (const char* f : {"HDL64e_s2.yaml", "HDL64e_s3.yaml"}) {
    const auto c = drivers::read_velodyne_calibration((data / "velodyne/nebula/calibration" / f).string(),
                                                      VelodyneModel::HDL64E_S3);
    ASSERT_EQ(c.lasers.size(), 64u) << f;
    EXPECT_TRUE(c.lasers[0].two_point) << f;
    EXPECT_GT(c.lasers[0].distance_offset, 1.0) << f;  // HDL-64E offsets are over a metre
    EXPECT_NO_THROW(drivers::VelodyneDecoder(VelodyneModel::HDL64E_S3, c, drivers::ReturnSelection::Dual));
  }
}

// A capture that loops (or a sensor whose clock steps back) and one that pauses: the rotation in
// progress ends there (partial unless it reached the cut), never one rotation of points from two times.
TEST(ScanAssembler, TheClockGoingBackOrAGapEndsTheRotation) {
  const auto rotation = [](double start, int points) {
    std::vector<LidarPoint> r(static_cast<std::size_t>(points));
    for (int i = 0; i < points; ++i) {
      r[static_cast<std::size_t>(i)].azimuth = static_cast<float>(360.0 * i / points);
      r[static_cast<std::size_t>(i)].stamp = start + 0.1 * i / points;
    }
    return r;
  };
  drivers::ScanAssembler a;
  std::vector<drivers::Scan> done;
  for (int k = 0; k < 3; ++k) a.add(rotation(100 + 0.1 * k, 360), done);
  ASSERT_EQ(done.size(), 2u);  // the third is still open
  EXPECT_FALSE(done[1].partial);
  const auto half = rotation(100.3, 360);
  a.add(std::span(half).first(180), done);  // half a rotation, then the capture from its start
  a.add(rotation(100, 360), done);
  a.add(rotation(100.1, 360), done);
  ASSERT_EQ(done.size(), 5u);
  EXPECT_FALSE(done[2].partial);  // 100.2, closed by the half rotation's start
  EXPECT_TRUE(done[3].partial);   // the half rotation, cut short by the clock going back
  EXPECT_DOUBLE_EQ(done[3].start, 100.3);
  EXPECT_FALSE(done[4].partial);
  EXPECT_DOUBLE_EQ(done[4].start, 100.0);
  EXPECT_LT(done[4].end, 100.1);
  a.add(rotation(107, 360), done);  // 7 s without packets: the one at 100.1 ends there, whole
  ASSERT_EQ(done.size(), 6u);
  EXPECT_FALSE(done[5].partial);
  EXPECT_DOUBLE_EQ(done[5].start, 100.1);
}

}  // namespace
}  // namespace ndtloc
