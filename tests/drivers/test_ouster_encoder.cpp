// The simulator's Ouster encoder is the decoder's inverse: columns encoded and decoded give back the
// same images, for LEGACY and RNG19 (with and without the firmware 3.x CRC), and the metadata JSON
// written for a simulated sensor reads back equal.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "ndtloc/drivers/ouster.hpp"
#include "ndtloc/sim/ouster_encoder.hpp"

namespace ndtloc {
namespace {

using drivers::OusterProfile;

void round_trip(drivers::OusterMetadata meta) {
  SCOPED_TRACE(std::string(to_string(meta.profile)) + (meta.crc ? " with CRC" : ""));
  const std::size_t h = meta.pixels_per_column, w = meta.columns_per_frame;
  sim::OusterEncoder enc(meta);
  drivers::OusterDecoder dec(meta);
  std::mt19937 rng(7);
  std::uniform_int_distribution<std::uint32_t> range_mm(0, 300'000);  // beyond 2^19 mm: no return
  std::vector<std::uint32_t> range(h * w);
  std::vector<std::uint8_t> refl(h * w);
  std::vector<std::uint16_t> signal(h * w), nir(h * w);
  for (std::size_t i = 0; i < range.size(); ++i) {
    range[i] = i % 17 == 0 ? 600'000 : range_mm(rng);
    refl[i] = static_cast<std::uint8_t>(rng());
    signal[i] = static_cast<std::uint16_t>(rng());
    nir[i] = static_cast<std::uint16_t>(rng());
  }
  std::vector<drivers::OusterFrame> frames;
  std::size_t packets = 0;
  for (std::uint16_t frame = 0; frame < 2; ++frame)
    for (std::size_t v = 0; v < w; ++v) {
      const std::size_t p = v * h;  // the test's images are column-major
      sim::OusterColumn c{1'700'000'000'000'000'000ull + frame * 100'000'000ull + v * 97'656ull,
                              static_cast<std::uint16_t>(v), static_cast<std::uint16_t>(frame + 40),
                              std::span(range).subspan(p, h), std::span(refl).subspan(p, h),
                              std::span(signal).subspan(p, h), std::span(nir).subspan(p, h)};
      if (const auto packet = enc.add(c)) {
        ++packets;
        ASSERT_EQ(packet->size(), meta.packet_size());
        ASSERT_EQ(dec.add(*packet, frames), drivers::OusterPacketError::kNone);
      }
    }
  if (auto last = dec.flush()) frames.push_back(std::move(*last));
  EXPECT_EQ(packets, 2 * w / meta.columns_per_packet);
  ASSERT_EQ(frames.size(), 2u);
  const std::uint32_t max_range = meta.profile == OusterProfile::Legacy ? 0xFFFFF : 0x7FFFF;
  for (std::size_t n = 0; n < 2; ++n) {
    const auto& f = frames[n];
    EXPECT_EQ(f.frame_id, n + 40);
    EXPECT_EQ(f.columns_received, w);
    for (std::size_t v = 0; v < w; ++v) {
      ASSERT_EQ(f.timestamp[v], 1'700'000'000'000'000'000ull + n * 100'000'000ull + v * 97'656ull);
      ASSERT_EQ(f.measurement_id[v], v);
      ASSERT_NE(f.status[v], 0u);
      for (std::size_t u = 0; u < h; ++u) {
        const std::size_t p = v * h + u, q = u * w + v;
        ASSERT_EQ(f.range[q], range[p] > max_range ? 0 : range[p]) << u << "," << v;
        ASSERT_EQ(f.reflectivity[q], refl[p]);
        ASSERT_EQ(f.signal[q], signal[p]);
        ASSERT_EQ(f.near_ir[q], nir[p]);
      }
    }
  }
}

TEST(OusterEncoder, DecodingGivesBackTheColumns) {
  auto meta = sim::simulated_ouster_metadata("os1-64", 512, 20);
  round_trip(meta);
  meta.crc = true;
  round_trip(meta);
  round_trip(sim::simulated_ouster_metadata("os1-128", 1024, 10, OusterProfile::Legacy));
}

TEST(OusterEncoder, RefusesWhatItCannotEncode) {
  auto meta = sim::simulated_ouster_metadata("os1-64", 1024, 10);
  meta.profile = OusterProfile::Rng15Rfl8Nir8;
  EXPECT_THROW(sim::OusterEncoder{meta}, std::invalid_argument);
  EXPECT_THROW(sim::simulated_ouster_metadata("os0-32", 1024, 10), std::invalid_argument);
  EXPECT_THROW(sim::simulated_ouster_metadata("os1-64", 1000, 10), std::invalid_argument);
  EXPECT_THROW(sim::simulated_ouster_metadata("os1-64", 2048, 20), std::invalid_argument);
  // A frame change inside a packet is a caller's error, not a packet.
  sim::OusterEncoder enc(sim::simulated_ouster_metadata("os1-64", 1024, 10));
  std::vector<std::uint32_t> r(64);
  std::vector<std::uint8_t> refl(64);
  std::vector<std::uint16_t> s(64);
  EXPECT_FALSE(enc.add({0, 0, 1, r, refl, s, s}));
  EXPECT_THROW(enc.add({0, 1, 2, r, refl, s, s}), std::logic_error);
}

TEST(OusterMetadata, SimulatedSensorsJsonReadsBackEqual) {
  for (const auto profile : {OusterProfile::Rng19Rfl8Sig16Nir16, OusterProfile::Legacy}) {
    const auto m = sim::simulated_ouster_metadata("os1-128", 2048, 10, profile);
    const auto back = drivers::parse_ouster_metadata(drivers::ouster_metadata_json(m), "sim.json");
    EXPECT_EQ(back.prod_line, "OS-1-128");
    EXPECT_EQ(back.profile, profile);
    EXPECT_EQ(back.firmware, m.firmware);
    EXPECT_FALSE(back.crc);
    EXPECT_EQ(back.pixels_per_column, 128u);
    EXPECT_EQ(back.columns_per_frame, 2048u);
    EXPECT_EQ(back.columns_per_packet, 16u);
    EXPECT_EQ(back.frame_rate_hz, 10);
    EXPECT_EQ(back.column_window, m.column_window);
    EXPECT_EQ(back.pixel_shift_by_row, m.pixel_shift_by_row);
    EXPECT_EQ(back.beam_altitude_angles, m.beam_altitude_angles);
    EXPECT_EQ(back.beam_azimuth_angles, m.beam_azimuth_angles);
    EXPECT_EQ(back.beam_to_lidar, m.beam_to_lidar);
    EXPECT_EQ(back.lidar_to_sensor, m.lidar_to_sensor);
    EXPECT_EQ(back.packet_size(), profile == OusterProfile::Legacy ? 16u * (16 + 128 * 12 + 4) : 64u + 16 * (12 + 128 * 12));
  }
  // The gen-2 OS1's stagger at 1024 columns: 24, 16, 8, 0 (as a real OS-1-128 reports).
  const auto m = sim::simulated_ouster_metadata("os1-128", 1024, 10);
  EXPECT_EQ(std::vector<int>(m.pixel_shift_by_row.begin(), m.pixel_shift_by_row.begin() + 4), (std::vector<int>{24, 16, 8, 0}));
}

// The beam of a pixel is the ray the xyz formula walks along.
TEST(OusterDecoder, BeamIsTheRayOfTheXyzFormula) {
  const drivers::OusterDecoder dec(sim::simulated_ouster_metadata("os1-64", 1024, 10));
  for (std::size_t u : {0u, 17u, 63u})
    for (std::size_t v : {0u, 300u, 1023u}) {
      const auto b = dec.beam(u, v);
      EXPECT_NEAR(std::hypot(b.direction[0], b.direction[1], b.direction[2]), 1.0, 1e-12);
      for (std::uint32_t r : {1000u, 25'000u}) {
        const auto p = dec.xyz(u, v, r);
        const double s = (r - b.range_offset_mm) * 1e-3;
        for (int k = 0; k < 3; ++k) EXPECT_NEAR(p[k], b.origin[k] + s * b.direction[k], 1e-9);
      }
    }
}

}  // namespace
}  // namespace ndtloc
