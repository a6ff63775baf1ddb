// Scans on /lidar_points: decoded with intensity and ring, published in velodyne_pointcloud's
// PointXYZIRT layout, and read back from it.
#include <gtest/gtest.h>

#include <cmath>
#include <set>

#include "ndtloc/runtime/sensor_scan.hpp"
#include "ndtloc/sim/velodyne_encoder.hpp"

namespace ndtloc {
namespace {

// Two and a half rotations of a VLP-32C at 600 rpm, returns at 1 to 60 m with intensity = laser * 7.
std::vector<runtime::SensorScan> decode_vlp32c(const runtime::ScanDecoderOptions& options) {
  sim::VelodyneEncoder encoder(drivers::VelodyneModel::VLP32C);
  runtime::ScanDecoder decoder(options);
  std::vector<runtime::SensorScan> scans;
  for (int k = 0; k < 2.5 * 1808; ++k) {
    sim::VelodyneFiring f;
    const double t_us = 1'000'000 + k * 55.296;
    f.top_of_hour_us = static_cast<std::uint32_t>(std::lround(t_us));
    f.azimuth_deg = std::fmod(3600.0 * 1e-6 * (t_us - 1'000'000), 360.0);
    for (std::size_t j = 0; j < 32; ++j) f.range[j] = 1.0 + (k * 7 + j * 13) % 60, f.intensity[j] = static_cast<std::uint8_t>(7 * j);
    if (auto p = encoder.add(f)) decoder.add(*p, 1'700'000'000'000'000'000 + static_cast<std::int64_t>(t_us * 1e3), scans);
  }
  return scans;
}

TEST(SensorScan, CarriesIntensityAndRingFromTheDecoderToTheCloudAndBack) {
  runtime::ScanDecoderOptions options;
  options.sensor = "vlp32c";
  const std::vector<runtime::SensorScan> scans = decode_vlp32c(options);
  ASSERT_FALSE(scans.empty());
  const runtime::SensorScan& scan = scans.back();
  ASSERT_GT(scan.points.size(), 10000u);
  ASSERT_EQ(scan.intensity.size(), scan.points.size());
  ASSERT_EQ(scan.ring.size(), scan.points.size());
  const auto calibration = *drivers::default_velodyne_calibration(drivers::VelodyneModel::VLP32C);
  std::set<std::uint16_t> rings;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    ASSERT_LT(scan.ring[i], 32);
    rings.insert(scan.ring[i]);
    // The intensity names the laser; the ring is that laser's rank by elevation.
    const auto laser = static_cast<std::size_t>(std::lround(scan.intensity[i] / 7));
    ASSERT_LT(laser, 32u);
    EXPECT_EQ(scan.ring[i], calibration.lasers[laser].ring) << i;
  }
  EXPECT_EQ(rings.size(), 32u);

  const PointCloud cloud = runtime::cloud_of_scan(scan);
  std::vector<std::string> names;
  for (const auto& f : cloud.fields()) names.push_back(f.name);
  EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "ring", "time"}));
  EXPECT_EQ(cloud.fields()[4].type, ScalarType::UInt16);
  std::string error;
  const auto back = runtime::scan_of_cloud(cloud, scan.end, error);
  ASSERT_TRUE(back) << error;
  EXPECT_EQ(back->intensity, scan.intensity);
  EXPECT_EQ(back->ring, scan.ring);
  EXPECT_EQ(back->points.size(), scan.points.size());
}

// The decoder's crop and move into the base frame, done while it fills the scan, give exactly what
// cropping and moving the sensor-frame scan afterwards gives.
TEST(SensorScan, TheDecoderCropsAndMovesAsToBaseFrameDoes) {
  runtime::ScanDecoderOptions sensor;
  sensor.sensor = "vlp32c";
  runtime::ScanDecoderOptions base = sensor;
  const Eigen::Isometry3d base_from_sensor =
      Eigen::Translation3d(0.8, -0.1, 1.9) * Eigen::AngleAxisd(0.03, Eigen::Vector3d(0.2, 1, 0.1).normalized());
  base.to_base = runtime::BaseFrameCrop(base_from_sensor, 2.0, 50.0);
  base.point_fields = false;
  const auto a = decode_vlp32c(sensor), b = decode_vlp32c(base);
  ASSERT_EQ(a.size(), b.size());
  ASSERT_FALSE(a.empty());
  for (std::size_t k = 0; k < a.size(); ++k) {
    std::vector<Eigen::Vector3f> points;
    std::vector<float> dt;
    runtime::to_base_frame(a[k], base_from_sensor, 2.0, 50.0, points, dt);
    EXPECT_FALSE(a[k].base_frame);
    EXPECT_TRUE(b[k].base_frame);
    ASSERT_LT(points.size(), a[k].points.size());  // the crop took some
    EXPECT_EQ(b[k].points, points);
    EXPECT_EQ(b[k].dt, dt);
    EXPECT_TRUE(b[k].intensity.empty() && b[k].ring.empty());
  }
}

}  // namespace
}  // namespace ndtloc
