// The simulator's packet encoder is the decoder's inverse: firings encoded and decoded again give the
// same returns, within the quantisation of the packet fields.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ndtloc/drivers/velodyne.hpp"
#include "ndtloc/sim/velodyne_encoder.hpp"

namespace ndtloc {
namespace {

using drivers::VelodyneModel;

struct Model {
  VelodyneModel model;
  double sequence_us;  // one firing of all lasers
  double laser_us;     // between lasers (pairs for VLP-32C)
};

TEST(VelodyneEncoder, DecodingGivesBackTheFirings) {
  for (const Model m : {Model{VelodyneModel::VLP16, 55.296, 2.304}, Model{VelodyneModel::VLP32C, 55.296, 2.304},
                        Model{VelodyneModel::HDL32E, 46.080, 1.152}}) {
    const auto calibration = *drivers::default_velodyne_calibration(m.model);
    const std::size_t lasers = calibration.lasers.size();
    sim::VelodyneEncoder encoder(m.model);
    drivers::VelodyneDecoder decoder(m.model, calibration, drivers::ReturnSelection::Strongest);
    const double res = drivers::velodyne_distance_resolution(m.model);
    const double deg_per_us = 3600.0 * 1e-6;  // 600 rpm
    std::mt19937 rng(5);
    std::vector<sim::VelodyneFiring> firings;
    for (int k = 0; k < 40 * static_cast<int>(encoder.firings_per_packet()); ++k) {
      sim::VelodyneFiring f;
      const double t_us = 1'000'000 + k * m.sequence_us;
      f.top_of_hour_us = static_cast<std::uint32_t>(std::lround(t_us));
      f.azimuth_deg = std::fmod(350.0 + deg_per_us * (t_us - 1'000'000), 360.0);  // crosses 0
      for (std::size_t j = 0; j < lasers; ++j) {
        f.range[j] = rng() % 5 == 0 ? 0.0 : 0.5 + (rng() % 100000) * 1e-3;
        f.intensity[j] = static_cast<std::uint8_t>(rng());
      }
      firings.push_back(f);
    }
    std::vector<drivers::LidarPoint> points;
    std::size_t packets = 0;
    for (const auto& f : firings)
      if (auto p = encoder.add(f)) {
        ++packets;
        ASSERT_EQ(decoder.decode(*p, 3600.0, points), drivers::PacketError::kNone) << to_string(m.model);
        EXPECT_EQ(drivers::VelodyneDecoder::info(*p)->product_id != 0, true);
      }
    ASSERT_EQ(packets, 40u);
    // Match each decoded point to its firing and laser, by order: returns come in firing order.
    std::size_t i = 0, checked = 0;
    for (std::size_t k = 0; k < firings.size(); ++k)
      for (std::size_t j = 0; j < lasers; ++j) {
        const auto& f = firings[k];
        if (f.range[j] == 0) continue;
        ASSERT_LT(i, points.size());
        const auto& p = points[i++];
        EXPECT_EQ(p.channel, j);
        EXPECT_NEAR(p.distance, f.range[j], 0.5 * res + 1e-5) << to_string(m.model);  // + the float of the output
        EXPECT_EQ(p.intensity, f.intensity[j]);
        const double laser_us = m.model == VelodyneModel::VLP32C ? m.laser_us * (j / 2) : m.laser_us * j;
        EXPECT_NEAR((p.stamp - 3600.0) * 1e6, f.top_of_hour_us + laser_us, 1.0);
        const double want_az = std::fmod(f.azimuth_deg + deg_per_us * laser_us, 360.0);
        EXPECT_NEAR(std::remainder(p.azimuth - want_az, 360.0), 0.0, 0.012) << to_string(m.model) << " k " << k;
        ++checked;
      }
    EXPECT_EQ(i, points.size());
    EXPECT_GT(checked, 0.7 * firings.size() * lasers);
  }
  EXPECT_THROW(sim::VelodyneEncoder(VelodyneModel::VLS128), std::invalid_argument);
}

}  // namespace
}  // namespace ndtloc
