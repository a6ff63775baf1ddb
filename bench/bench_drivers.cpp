// Velodyne packet decoding on one core: packets/s, points/s and the factor over the sensor's own
// packet rate (single return, 10 Hz).
#include <benchmark/benchmark.h>

#include <cstring>
#include <array>
#include <random>

#include "ndtloc/drivers/velodyne.hpp"

namespace ndtloc::bench {
namespace {

using drivers::VelodyneModel;

std::vector<std::byte> synthetic_packet(VelodyneModel m) {
  std::vector<std::byte> p(1206);
  std::mt19937 rng(1);
  for (std::size_t b = 0; b < 12; ++b) {
    // Banks fired together share a firing group's azimuth: VLS-128 four, HDL-64E two (upper, lower).
    const bool vls = m == VelodyneModel::VLS128, hdl64 = m == VelodyneModel::HDL64E_S3;
    const std::uint16_t flag = vls     ? std::array<std::uint16_t, 4>{0xEEFF, 0xDDFF, 0xCCFF, 0xBBFF}[b % 4]
                               : hdl64 ? std::array<std::uint16_t, 2>{0xEEFF, 0xDDFF}[b % 2]
                                       : 0xEEFF;
    const std::uint16_t az = static_cast<std::uint16_t>(10000 + 20 * (vls ? b / 4 : hdl64 ? b / 2 : b));
    std::memcpy(&p[100 * b], &flag, 2);
    std::memcpy(&p[100 * b + 2], &az, 2);
    for (std::size_t j = 0; j < 32; ++j) {
      const std::uint16_t d = static_cast<std::uint16_t>(500 + rng() % 30000);
      std::memcpy(&p[100 * b + 4 + 3 * j], &d, 2);
      p[100 * b + 6 + 3 * j] = static_cast<std::byte>(rng());
    }
  }
  p[1204] = std::byte{0x37};
  return p;
}

drivers::VelodyneCalibration calibration(VelodyneModel m) {
  if (auto c = drivers::default_velodyne_calibration(m)) return *c;
  // VLS-128: a fan of 128 lasers. HDL-64E: a fan of 64 with the two-point distance and intensity
  // corrections every S3 calibration file carries (they take the general, double-precision path).
  const bool hdl64 = m == VelodyneModel::HDL64E_S3;
  const int lasers = hdl64 ? 64 : 128;
  drivers::VelodyneCalibration c;
  c.distance_resolution = hdl64 ? 0.002 : 0.004;
  for (int i = 0; i < lasers; ++i) {
    drivers::VelodyneLaser l;
    l.vertical = (-25.0 + 40.0 * i / (lasers - 1)) * M_PI / 180.0;
    if (hdl64) {
      l.distance_offset = 1.2, l.distance_offset_x = 1.25, l.distance_offset_y = 1.22, l.two_point = true;
      l.vertical_offset = 0.2, l.horizontal_offset = 0.026;
      l.focal_distance = 1000, l.focal_slope = 1.1;
    }
    c.lasers.push_back(l);
  }
  c.finalize();
  return c;
}

void decode(benchmark::State& state, VelodyneModel m, double sensor_packets_per_second) {
  const auto packet = synthetic_packet(m);
  drivers::VelodyneDecoder decoder(m, calibration(m), drivers::ReturnSelection::Dual);
  std::vector<drivers::LidarPoint> points;
  points.reserve(512);
  for (auto _ : state) {
    points.clear();
    benchmark::DoNotOptimize(decoder.decode(packet, 0.0, points));
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["points_per_second"] =
      benchmark::Counter(static_cast<double>(state.iterations() * points.size()), benchmark::Counter::kIsRate);
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(state.iterations()) / sensor_packets_per_second,
                                                    benchmark::Counter::kIsRate);
}

// Packet rates of the sensors in single-return mode (manuals): VLP-16 754/s, VLP-32C 1,507/s,
// HDL-32E 1,808/s, HDL-64E S3 about 3,472/s (1.33 M points/s), VLS-128 about 6,250/s.
BENCHMARK_CAPTURE(decode, vlp16, VelodyneModel::VLP16, 754.0);
BENCHMARK_CAPTURE(decode, vlp32c, VelodyneModel::VLP32C, 1507.0);
BENCHMARK_CAPTURE(decode, hdl32e, VelodyneModel::HDL32E, 1808.0);
BENCHMARK_CAPTURE(decode, hdl64e_s3, VelodyneModel::HDL64E_S3, 3472.0);
BENCHMARK_CAPTURE(decode, vls128, VelodyneModel::VLS128, 6250.0);

}  // namespace
}  // namespace ndtloc::bench

#include "ndtloc/drivers/ouster.hpp"

namespace ndtloc::bench {
namespace {

drivers::OusterMetadata os128(drivers::OusterProfile profile) {
  drivers::OusterMetadata m;
  m.profile = profile;
  m.pixels_per_column = 128;
  m.columns_per_packet = 16;
  m.columns_per_frame = 1024;
  for (int u = 0; u < 128; ++u) {
    m.beam_altitude_angles.push_back(22.5 - 45.0 * u / 127.0);
    m.beam_azimuth_angles.push_back((u % 4) * 1.5 - 2.25);
  }
  m.beam_to_lidar = {1, 0, 0, 15.806, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  if (profile == drivers::OusterProfile::Legacy) m.pixel_shift_by_row.assign(128, 0);
  m.lidar_to_sensor = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1};
  return m;
}

// OS-128 at 1024x20: 64 packets a frame, 1,280 packets a second; frames complete (and are turned
// row-major) as the sensor's would.
void ouster_decode(benchmark::State& state, drivers::OusterProfile profile) {
  const auto meta = os128(profile);
  drivers::OusterDecoder dec(meta);
  std::vector<std::byte> packet(meta.packet_size());
  std::mt19937 rng(2);
  for (auto& b : packet) b = static_cast<std::byte>(rng());
  const std::uint16_t type = 1;
  std::memcpy(packet.data(), &type, 2);
  std::vector<drivers::OusterFrame> done;
  std::uint16_t column = 0, frame_id = 0;
  // LEGACY packets have no packet header or footer; the frame id is in every column instead.
  const bool legacy = profile == drivers::OusterProfile::Legacy;
  const std::size_t header = legacy ? 0 : 32, column_bytes = (meta.packet_size() - 2 * header) / meta.columns_per_packet;
  for (auto _ : state) {
    if (column == 0) ++frame_id;  // a new frame every 64 packets
    if (!legacy) std::memcpy(packet.data() + 2, &frame_id, 2);
    // Columns walk through the frame as the sensor's would.
    for (std::size_t c = 0; c < meta.columns_per_packet; ++c, column = static_cast<std::uint16_t>((column + 1) % 1024)) {
      std::memcpy(packet.data() + header + c * column_bytes + 8, &column, 2);
      if (legacy) std::memcpy(packet.data() + c * column_bytes + 10, &frame_id, 2);
    }
    benchmark::DoNotOptimize(dec.add(packet, done));
    for (auto& f : done) dec.recycle(std::move(f));
    done.clear();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()));
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(state.iterations()) / 1280.0, benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(ouster_decode, os128_rng19, drivers::OusterProfile::Rng19Rfl8Sig16Nir16);
BENCHMARK_CAPTURE(ouster_decode, os128_rng15, drivers::OusterProfile::Rng15Rfl8Nir8);
BENCHMARK_CAPTURE(ouster_decode, os128_rng19_dual, drivers::OusterProfile::Rng19Rfl8Sig16Nir16Dual);
BENCHMARK_CAPTURE(ouster_decode, os128_legacy, drivers::OusterProfile::Legacy);

// The xyz of a whole 128x1024 frame, through the look-up table.
void ouster_xyz_frame(benchmark::State& state) {
  const drivers::OusterDecoder dec(os128(drivers::OusterProfile::Rng19Rfl8Sig16Nir16));
  double sum = 0;
  for (auto _ : state) {
    for (std::size_t u = 0; u < 128; ++u)
      for (std::size_t v = 0; v < 1024; ++v) sum += dec.xyz(u, v, 10000 + static_cast<std::uint32_t>(u * v % 5000))[0];
    benchmark::DoNotOptimize(sum);
  }
  state.counters["x_realtime"] = benchmark::Counter(static_cast<double>(state.iterations()) / 20.0, benchmark::Counter::kIsRate);
}
BENCHMARK(ouster_xyz_frame);

}  // namespace
}  // namespace ndtloc::bench
