#include "ndtloc/drivers/ouster.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace ndtloc::drivers {
namespace {

template <class T> T le(const std::byte* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

struct Layout {
  std::size_t packet_header, column_header, pixel, column_footer, packet_footer;
};

Layout layout_of(OusterProfile p) {
  switch (p) {
    case OusterProfile::Legacy: return {0, 16, 12, 4, 0};
    case OusterProfile::Rng19Rfl8Sig16Nir16: return {32, 12, 12, 0, 32};
    case OusterProfile::Rng19Rfl8Sig16Nir16Dual: return {32, 12, 16, 0, 32};
    case OusterProfile::Rng15Rfl8Nir8: return {32, 12, 4, 0, 32};
  }
  return {};
}

// One column's pixels into the frame's row-major images; the profile is a template argument so that
// the loop has no per-pixel branch.
template <OusterProfile kProfile>
void unpack_column(const std::byte* px, std::size_t h, std::size_t v, OusterFrame& f) {
  constexpr std::size_t step = kProfile == OusterProfile::Rng15Rfl8Nir8 ? 4 : kProfile == OusterProfile::Rng19Rfl8Sig16Nir16Dual ? 16 : 12;
  // While a frame is assembled its images are column-major (a column's pixels are contiguous); they
  // are turned row-major once, when the frame is complete.
  const std::size_t base = v * h;
  std::uint32_t* range = f.range.data() + base;
  std::uint8_t* refl = f.reflectivity.data() + base;
  std::uint16_t* signal = f.signal.data() + base;
  std::uint16_t* nir = f.near_ir.data() + base;
  for (std::size_t u = 0; u < h; ++u, px += step) {
    if constexpr (kProfile == OusterProfile::Legacy || kProfile == OusterProfile::Rng19Rfl8Sig16Nir16) {
      range[u] = le<std::uint32_t>(px) & (kProfile == OusterProfile::Legacy ? 0xFFFFFu : 0x7FFFFu);
      refl[u] = std::to_integer<std::uint8_t>(px[4]);
      signal[u] = le<std::uint16_t>(px + 6);
      nir[u] = le<std::uint16_t>(px + 8);
    } else if constexpr (kProfile == OusterProfile::Rng19Rfl8Sig16Nir16Dual) {
      range[u] = le<std::uint32_t>(px) & 0x7FFFF;
      refl[u] = std::to_integer<std::uint8_t>(px[3]);
      f.range2[base + u] = le<std::uint32_t>(px + 4) & 0x7FFFF;
      f.reflectivity2[base + u] = std::to_integer<std::uint8_t>(px[7]);
      signal[u] = le<std::uint16_t>(px + 8);
      f.signal2[base + u] = le<std::uint16_t>(px + 10);
      nir[u] = le<std::uint16_t>(px + 12);
    } else {
      range[u] = static_cast<std::uint32_t>(le<std::uint16_t>(px) & 0x7FFF) << 3;
      refl[u] = std::to_integer<std::uint8_t>(px[2]);
      nir[u] = static_cast<std::uint16_t>(std::to_integer<std::uint16_t>(px[3]) << 4);
    }
  }
}

// Column-major (W columns of H) to row-major (H rows of W), in cache-sized tiles.
template <class T> void to_row_major(std::vector<T>& a, std::size_t h, std::size_t w, std::vector<T>& scratch) {
  if (a.empty()) return;
  scratch.resize(a.size());
  constexpr std::size_t kTile = 16;
  const T* src = a.data();
  T* dst = scratch.data();
  for (std::size_t v0 = 0; v0 < w; v0 += kTile) {
    const std::size_t v1 = std::min(w, v0 + kTile);
    for (std::size_t u0 = 0; u0 < h; u0 += kTile) {
      const std::size_t u1 = std::min(h, u0 + kTile);
      for (std::size_t u = u0; u < u1; ++u)
        for (std::size_t v = v0; v < v1; ++v) dst[u * w + v] = src[v * h + u];
    }
  }
  a.swap(scratch);
}

}  // namespace

void OusterDecoder::finish(OusterFrame& f) {
  const std::size_t h = f.height;
  for (std::size_t v = 0; v < f.width; ++v) {
    if (arrived_[v]) continue;
    auto clear = [&](auto& image) {
      if (!image.empty()) std::fill_n(image.begin() + static_cast<std::ptrdiff_t>(v * h), h, 0);
    };
    clear(f.range), clear(f.range2), clear(f.reflectivity), clear(f.reflectivity2);
    clear(f.signal), clear(f.signal2), clear(f.near_ir);
  }
  auto& s32 = scratch32_;
  auto& s16 = scratch16_;
  auto& s8 = scratch8_;
  to_row_major(f.range, f.height, f.width, s32);
  to_row_major(f.range2, f.height, f.width, s32);
  to_row_major(f.reflectivity, f.height, f.width, s8);
  to_row_major(f.reflectivity2, f.height, f.width, s8);
  to_row_major(f.signal, f.height, f.width, s16);
  to_row_major(f.signal2, f.height, f.width, s16);
  to_row_major(f.near_ir, f.height, f.width, s16);
}

void OusterDecoder::recycle(OusterFrame&& frame) {
  if (spare_.size() < 4) spare_.push_back(std::move(frame));
}


std::optional<OusterProfile> parse_ouster_profile(std::string_view name) {
  if (name == "LEGACY" || name.empty()) return OusterProfile::Legacy;
  if (name == "RNG19_RFL8_SIG16_NIR16") return OusterProfile::Rng19Rfl8Sig16Nir16;
  if (name == "RNG19_RFL8_SIG16_NIR16_DUAL") return OusterProfile::Rng19Rfl8Sig16Nir16Dual;
  if (name == "RNG15_RFL8_NIR8") return OusterProfile::Rng15Rfl8Nir8;
  return std::nullopt;
}

std::string_view to_string(OusterProfile profile) {
  switch (profile) {
    case OusterProfile::Legacy: return "LEGACY";
    case OusterProfile::Rng19Rfl8Sig16Nir16: return "RNG19_RFL8_SIG16_NIR16";
    case OusterProfile::Rng19Rfl8Sig16Nir16Dual: return "RNG19_RFL8_SIG16_NIR16_DUAL";
    case OusterProfile::Rng15Rfl8Nir8: return "RNG15_RFL8_NIR8";
  }
  return "?";
}

std::string_view to_string(OusterPacketError e) {
  switch (e) {
    case OusterPacketError::kNone: return "none";
    case OusterPacketError::kWrongSize: return "wrong_size";
    case OusterPacketError::kBadPacketType: return "bad_packet_type";
    case OusterPacketError::kBadMeasurementId: return "bad_measurement_id";
    case OusterPacketError::kCrcMismatch: return "crc_mismatch";
    case OusterPacketError::kUnsupportedProfile: return "unsupported_profile";
  }
  return "?";
}

std::size_t OusterMetadata::packet_size() const {
  const Layout l = layout_of(profile);
  return l.packet_header + columns_per_packet * (l.column_header + pixels_per_column * l.pixel + l.column_footer) +
         l.packet_footer;
}

std::uint64_t crc64_ouster(std::span<const std::byte> data) {
  static const std::array<std::uint64_t, 256> table = [] {
    std::array<std::uint64_t, 256> t{};
    for (std::uint64_t i = 0; i < 256; ++i) {
      std::uint64_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? (c >> 1) ^ 0xC96C5795D7870F42ull : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint64_t crc = ~std::uint64_t{0};
  for (std::byte b : data) crc = table[(crc ^ std::to_integer<std::uint64_t>(b)) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

OusterDecoder::OusterDecoder(OusterMetadata metadata) : meta_(std::move(metadata)) {
  const std::size_t h = meta_.pixels_per_column, w = meta_.columns_per_frame;
  if (h == 0 || w == 0 || meta_.columns_per_packet == 0 || meta_.beam_altitude_angles.size() != h ||
      meta_.beam_azimuth_angles.size() != h)
    throw std::invalid_argument("ouster: metadata has an inconsistent pixel or column count");
  // The SDK's look-up table: direction and offset per pixel (mm, lidar frame).
  const double b03 = meta_.beam_to_lidar[3], b23 = meta_.beam_to_lidar[11];
  const double n = std::sqrt(b03 * b03 + b23 * b23);
  direction_.resize(h * w);
  offset_.resize(h * w);
  for (std::size_t v = 0; v < w; ++v) {
    const double encoder = 2.0 * M_PI * (1.0 - static_cast<double>(v) / static_cast<double>(w));
    for (std::size_t u = 0; u < h; ++u) {
      const double azimuth = -2.0 * M_PI * meta_.beam_azimuth_angles[u] / 360.0;
      const double altitude = 2.0 * M_PI * meta_.beam_altitude_angles[u] / 360.0;
      direction_[u * w + v] = {std::cos(encoder + azimuth) * std::cos(altitude),
                               std::sin(encoder + azimuth) * std::cos(altitude), std::sin(altitude)};
      // x = (r - n) d + B03 (cos enc, sin enc, 0) + (0, 0, B23): fold the -n d term into the offset.
      const auto& d = direction_[u * w + v];
      offset_[u * w + v] = {b03 * std::cos(encoder) - n * d[0], b03 * std::sin(encoder) - n * d[1], b23 - n * d[2]};
    }
  }
}

std::array<double, 3> OusterDecoder::xyz(std::size_t u, std::size_t v, std::uint32_t range_mm) const {
  if (range_mm == 0) return {0, 0, 0};
  const std::size_t i = u * meta_.columns_per_frame + v;
  const double r = range_mm;
  const double l[3] = {r * direction_[i][0] + offset_[i][0], r * direction_[i][1] + offset_[i][1],
                       r * direction_[i][2] + offset_[i][2]};
  const auto& t = meta_.lidar_to_sensor;
  std::array<double, 3> s;
  for (int k = 0; k < 3; ++k) s[k] = (t[4 * k] * l[0] + t[4 * k + 1] * l[1] + t[4 * k + 2] * l[2] + t[4 * k + 3]) * 0.001;
  return s;
}

OusterDecoder::Beam OusterDecoder::beam(std::size_t u, std::size_t v) const {
  const std::size_t i = u * meta_.columns_per_frame + v;
  const double b03 = meta_.beam_to_lidar[3], b23 = meta_.beam_to_lidar[11];
  const double n = std::sqrt(b03 * b03 + b23 * b23);
  const auto& t = meta_.lidar_to_sensor;
  const auto& d = direction_[i];
  // The beam origin in the lidar frame is offset_ + n d (the decoder folded -n d into offset_).
  const double o[3] = {offset_[i][0] + n * d[0], offset_[i][1] + n * d[1], offset_[i][2] + n * d[2]};
  Beam b{};
  for (int k = 0; k < 3; ++k) {
    b.origin[k] = (t[4 * k] * o[0] + t[4 * k + 1] * o[1] + t[4 * k + 2] * o[2] + t[4 * k + 3]) * 0.001;
    b.direction[k] = t[4 * k] * d[0] + t[4 * k + 1] * d[1] + t[4 * k + 2] * d[2];
  }
  b.range_offset_mm = n;
  return b;
}

void OusterDecoder::start_frame(std::uint16_t id) {
  const std::size_t h = meta_.pixels_per_column, w = meta_.columns_per_frame;
  OusterFrame f;
  if (!spare_.empty()) {  // reuse a returned frame's memory: no allocation once warm
    f = std::move(spare_.back());
    spare_.pop_back();
    f.columns_received = 0;
  }
  f.frame_id = id;
  f.width = w, f.height = h;
  f.timestamp.assign(w, 0);
  f.measurement_id.assign(w, 0);
  f.status.assign(w, 0);
  // The images are not cleared here: every column that arrives overwrites its pixels, and finish()
  // zeroes the columns that did not.
  f.range.resize(h * w);
  f.reflectivity.resize(h * w);
  f.signal.resize(h * w);
  f.near_ir.resize(h * w);
  if (meta_.profile == OusterProfile::Rng19Rfl8Sig16Nir16Dual) {
    f.range2.resize(h * w);
    f.reflectivity2.resize(h * w);
    f.signal2.resize(h * w);
  }
  arrived_.assign(w, false);
  current_ = std::move(f);
}

OusterPacketError OusterDecoder::add(std::span<const std::byte> packet, std::vector<OusterFrame>& done) {
  if (!meta_.unsupported_profile.empty()) return OusterPacketError::kUnsupportedProfile;
  if (packet.size() != meta_.packet_size()) return OusterPacketError::kWrongSize;
  if (meta_.crc && meta_.profile != OusterProfile::Legacy) {
    std::uint64_t stored;
    std::memcpy(&stored, packet.data() + packet.size() - 8, 8);
    if (crc64_ouster(packet.first(packet.size() - 8)) != stored) return OusterPacketError::kCrcMismatch;
  }
  const Layout l = layout_of(meta_.profile);
  const bool legacy = meta_.profile == OusterProfile::Legacy;
  const std::size_t h = meta_.pixels_per_column, w = meta_.columns_per_frame;
  const std::size_t column_bytes = l.column_header + h * l.pixel + l.column_footer;
  if (!legacy && le<std::uint16_t>(packet.data()) != 1) return OusterPacketError::kBadPacketType;
  // Check every column's measurement id before touching the frame.
  for (std::size_t c = 0; c < meta_.columns_per_packet; ++c) {
    const std::byte* col = packet.data() + l.packet_header + c * column_bytes;
    if (le<std::uint16_t>(col + 8) >= w) return OusterPacketError::kBadMeasurementId;
  }
  const std::uint16_t frame_id = legacy ? le<std::uint16_t>(packet.data() + l.packet_header + 10)
                                        : le<std::uint16_t>(packet.data() + 2);
  if (current_ && current_->frame_id != frame_id) {
    finish(*current_);
    done.push_back(std::move(*current_));
    current_.reset();
  }
  if (!current_) start_frame(frame_id);
  OusterFrame& f = *current_;
  for (std::size_t c = 0; c < meta_.columns_per_packet; ++c) {
    const std::byte* col = packet.data() + l.packet_header + c * column_bytes;
    const std::uint16_t v = le<std::uint16_t>(col + 8);
    arrived_[v] = true;
    f.timestamp[v] = le<std::uint64_t>(col);
    f.measurement_id[v] = v;
    f.status[v] = legacy ? le<std::uint32_t>(col + l.column_header + h * l.pixel) : le<std::uint16_t>(col + 10);
    ++f.columns_received;
    const std::byte* px = col + l.column_header;
    switch (meta_.profile) {
      case OusterProfile::Legacy: unpack_column<OusterProfile::Legacy>(px, h, v, f); break;
      case OusterProfile::Rng19Rfl8Sig16Nir16: unpack_column<OusterProfile::Rng19Rfl8Sig16Nir16>(px, h, v, f); break;
      case OusterProfile::Rng19Rfl8Sig16Nir16Dual:
        unpack_column<OusterProfile::Rng19Rfl8Sig16Nir16Dual>(px, h, v, f);
        break;
      case OusterProfile::Rng15Rfl8Nir8: unpack_column<OusterProfile::Rng15Rfl8Nir8>(px, h, v, f); break;
    }
  }
  return OusterPacketError::kNone;
}

std::optional<OusterImu> decode_ouster_imu(std::span<const std::byte> packet) {
  if (packet.size() != 48) return std::nullopt;
  OusterImu imu;
  imu.sys_ts = le<std::uint64_t>(packet.data());
  imu.accel_ts = le<std::uint64_t>(packet.data() + 8);
  imu.gyro_ts = le<std::uint64_t>(packet.data() + 16);
  for (int k = 0; k < 3; ++k) {
    imu.acceleration[k] = le<float>(packet.data() + 24 + 4 * k);
    imu.angular_velocity[k] = le<float>(packet.data() + 36 + 4 * k);
  }
  return imu;
}

std::optional<OusterFrame> OusterDecoder::flush() {
  std::optional<OusterFrame> f = std::move(current_);
  if (f) finish(*f);
  current_.reset();
  return f;
}

std::size_t OusterMetadata::destaggered_column(std::size_t u, std::size_t v) const {
  const auto w = static_cast<std::int64_t>(columns_per_frame);
  if (u >= pixel_shift_by_row.size() || w == 0) return v;
  const std::int64_t c = (static_cast<std::int64_t>(v) + pixel_shift_by_row[u]) % w;
  return static_cast<std::size_t>(c < 0 ? c + w : c);
}

}  // namespace ndtloc::drivers
