#include "ndtloc/sim/ouster_encoder.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ndtloc::sim {

using namespace ndtloc::drivers;
namespace {

template <class T> void put(std::byte* p, T v) { std::memcpy(p, &v, sizeof v); }

constexpr std::size_t kPacketHeader = 32, kPacketFooter = 32;

}  // namespace

OusterEncoder::OusterEncoder(OusterMetadata metadata) : meta_(std::move(metadata)) {
  if (meta_.profile != OusterProfile::Legacy && meta_.profile != OusterProfile::Rng19Rfl8Sig16Nir16)
    throw std::invalid_argument("ouster encoder: profile " + std::string(to_string(meta_.profile)) + " is not encoded");
  if (meta_.pixels_per_column == 0 || meta_.columns_per_packet == 0)
    throw std::invalid_argument("ouster encoder: metadata has no pixels or columns");
  packet_.assign(meta_.packet_size(), std::byte{0});
}

std::optional<std::span<const std::byte>> OusterEncoder::add(const OusterColumn& c) {
  const std::size_t h = meta_.pixels_per_column;
  if (c.range_mm.size() != h || c.reflectivity.size() != h || c.signal.size() != h || c.near_ir.size() != h)
    throw std::invalid_argument("ouster encoder: a column has the wrong number of pixels");
  const bool legacy = meta_.profile == OusterProfile::Legacy;
  std::byte* packet = packet_.data();
  if (!legacy) {
    if (count_ == 0) {
      put<std::uint16_t>(packet, 1);  // lidar packet
      put<std::uint16_t>(packet + 2, c.frame_id);
      put<std::uint32_t>(packet + 4, 0x00534D);  // init_id (24 bits; the byte after is the serial's)
      put<std::uint32_t>(packet + 7, 122'201'000u);  // serial number, low 32 of 40 bits
    } else if (std::memcmp(packet + 2, &c.frame_id, 2) != 0) {
      throw std::logic_error("ouster encoder: a new frame started inside a packet");
    }
  }
  const std::size_t header = legacy ? 0 : kPacketHeader, column_header = legacy ? 16 : 12;
  const std::size_t column_bytes = column_header + h * 12 + (legacy ? 4 : 0);
  std::byte* col = packet + header + count_ * column_bytes;
  if (legacy && count_ > 0 && std::memcmp(packet + 10, &c.frame_id, 2) != 0)
    throw std::logic_error("ouster encoder: a new frame started inside a packet");
  put<std::uint64_t>(col, c.timestamp_ns);
  put<std::uint16_t>(col + 8, c.measurement_id);
  if (legacy) {
    put<std::uint16_t>(col + 10, c.frame_id);
    // Encoder counts: 90,112 a turn.
    put<std::uint32_t>(col + 12, static_cast<std::uint32_t>(std::uint64_t{c.measurement_id} * 90112 / meta_.columns_per_frame));
    put<std::uint32_t>(col + column_header + h * 12, 0xFFFFFFFFu);  // column valid
  } else {
    put<std::uint16_t>(col + 10, 1);  // status: valid
  }
  const std::uint32_t max_range = legacy ? 0xFFFFFu : 0x7FFFFu;
  std::byte* px = col + column_header;
  for (std::size_t u = 0; u < h; ++u, px += 12) {
    put<std::uint32_t>(px, c.range_mm[u] > max_range ? 0 : c.range_mm[u]);
    put<std::uint16_t>(px + 4, c.reflectivity[u]);  // LEGACY: u16 field; RNG19: u8 and a reserved byte
    put<std::uint16_t>(px + 6, c.signal[u]);
    put<std::uint16_t>(px + 8, c.near_ir[u]);
  }
  if (++count_ < meta_.columns_per_packet) return std::nullopt;
  count_ = 0;
  if (!legacy && meta_.crc) {
    const std::uint64_t crc = crc64_ouster(std::span<const std::byte>(packet_).first(packet_.size() - 8));
    put<std::uint64_t>(packet + packet_.size() - 8, crc);
  }
  return std::span<const std::byte>(packet_);
}

OusterMetadata simulated_ouster_metadata(std::string_view model, std::size_t columns, int rate_hz, OusterProfile profile) {
  std::size_t beams = 0;
  if (model == "os1-64") beams = 64;
  if (model == "os1-128") beams = 128;
  if (beams == 0) throw std::invalid_argument("ouster model '" + std::string(model) + "': simulated are os1-64, os1-128");
  if (columns != 512 && columns != 1024 && columns != 2048)
    throw std::invalid_argument("ouster columns per frame: 512, 1024 or 2048, not " + std::to_string(columns));
  if (rate_hz != 10 && rate_hz != 20) throw std::invalid_argument("ouster frame rate: 10 or 20 Hz, not " + std::to_string(rate_hz));
  if (rate_hz == 20 && columns == 2048) throw std::invalid_argument("ouster: 2048 columns run at 10 Hz only");
  OusterMetadata m;
  m.prod_line = beams == 64 ? "OS-1-64" : "OS-1-128";
  m.firmware = "v2.3.0";
  m.profile = profile;
  m.pixels_per_column = beams;
  m.columns_per_packet = 16;
  m.columns_per_frame = columns;
  m.column_window = {0, columns - 1};
  m.frame_rate_hz = rate_hz;
  // 45 degrees of vertical field, evenly spread; the four columns of emitters sit at these azimuth
  // offsets (the gen-2 OS1 pattern), so the image is staggered by their share of a turn.
  static constexpr double kAzimuth[4] = {4.22, 1.41, -1.41, -4.22};
  for (std::size_t u = 0; u < beams; ++u) {
    m.beam_altitude_angles.push_back(22.5 - 45.0 * static_cast<double>(u) / static_cast<double>(beams - 1));
    m.beam_azimuth_angles.push_back(kAzimuth[u % 4]);
    m.pixel_shift_by_row.push_back(
        static_cast<int>(std::lround(static_cast<double>(columns) * (kAzimuth[u % 4] - kAzimuth[3]) / 360.0)));
  }
  m.beam_to_lidar = {1, 0, 0, 15.806, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1};
  m.lidar_to_sensor = {-1, 0, 0, 0, 0, -1, 0, 0, 0, 0, 1, 36.18, 0, 0, 0, 1};
  return m;
}

}  // namespace ndtloc::sim
