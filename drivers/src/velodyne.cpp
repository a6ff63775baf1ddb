// The Velodyne packet decoder: a 1206-byte data packet into points (the model facts it uses are in
// velodyne_models.cpp, calibration files in velodyne_calibration.cpp).
#include "ndtloc/drivers/velodyne.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>

#include "velodyne_models.hpp"

namespace ndtloc::drivers {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr std::size_t kPacketSize = 1206, kBlocks = 12, kBlockSize = 100;

std::uint16_t le16(const std::byte* p) {
  return static_cast<std::uint16_t>(std::to_integer<unsigned>(p[0]) | (std::to_integer<unsigned>(p[1]) << 8));
}

// cos and sin of every hundredth of a degree (a constant table, built once). Between entries a
// first-order step is exact to ~1e-9: the offset is at most 0.005 degrees.
struct SinCos {
  double c, s;
};
const std::vector<SinCos>& sincos_table() {
  static const std::vector<SinCos> table = [] {
    std::vector<SinCos> t(36000);
    for (std::size_t i = 0; i < t.size(); ++i) t[i] = {std::cos(i * 0.01 * kDeg), std::sin(i * 0.01 * kDeg)};
    return t;
  }();
  return table;
}
SinCos sincos_degrees(const std::vector<SinCos>& table, double degrees) {
  const double hundredths = degrees * 100.0;
  auto i = static_cast<std::int64_t>(hundredths + 0.5);
  const double delta = (hundredths - static_cast<double>(i)) * 0.01 * kDeg;
  i %= 36000;
  if (i < 0) i += 36000;
  const SinCos& e = table[static_cast<std::size_t>(i)];
  return {e.c - delta * e.s, e.s + delta * e.c};
}

// Degrees turned from azimuth a to azimuth b (both in [0, 360)).
double azimuth_step(double a, double b) { return b >= a ? b - a : b - a + 360.0; }

int bank_of_flag(std::uint16_t flag) {
  switch (flag) {
    case 0xEEFF: return 0;
    case 0xDDFF: return 1;
    case 0xCCFF: return 2;
    case 0xBBFF: return 3;
  }
  return -1;
}

}  // namespace

std::optional<ReturnSelection> parse_return_selection(std::string_view s) {
  if (s == "strongest") return ReturnSelection::Strongest;
  if (s == "last") return ReturnSelection::Last;
  if (s == "dual") return ReturnSelection::Dual;
  return std::nullopt;
}

std::string_view to_string(PacketError e) {
  switch (e) {
    case PacketError::kNone: return "none";
    case PacketError::kWrongSize: return "wrong_size";
    case PacketError::kBadBlockFlag: return "bad_block_flag";
    case PacketError::kAzimuthOutOfRange: return "azimuth_out_of_range";
    case PacketError::kUnknownModel: return "unknown_model";
  }
  return "?";
}

std::optional<VelodynePacketInfo> VelodyneDecoder::info(std::span<const std::byte> payload) {
  if (payload.size() != kPacketSize) return std::nullopt;
  VelodynePacketInfo i;
  std::memcpy(&i.top_of_hour_us, payload.data() + 1200, 4);
  i.return_mode = std::to_integer<std::uint8_t>(payload[1204]);
  i.product_id = std::to_integer<std::uint8_t>(payload[1205]);
  return i;
}

double velodyne_hour_base(double wall_time, std::uint32_t top_of_hour_us) {
  const double hour = std::floor(wall_time / 3600.0) * 3600.0;
  const double in_hour = static_cast<double>(top_of_hour_us) * 1e-6;
  const double since = wall_time - hour;
  // A packet stamped late in the hour while the wall clock already turned belongs to the last hour.
  if (in_hour - since > 1800.0) return hour - 3600.0;
  if (since - in_hour > 1800.0) return hour + 3600.0;
  return hour;
}

VelodyneDecoder::VelodyneDecoder(VelodyneModel model, VelodyneCalibration calibration, ReturnSelection returns,
                                 AzimuthModel azimuth)
    : model_(model), calibration_(std::move(calibration)), returns_(returns), azimuth_model_(azimuth) {
  if (calibration_.lasers.size() != velodyne_model_info(model).lasers)
    throw std::invalid_argument("velodyne: " + std::string(to_string(model)) + " needs " +
                                std::to_string(velodyne_model_info(model).lasers) + " lasers in its calibration, got " +
                                std::to_string(calibration_.lasers.size()));
  const bool vlp16 = model == VelodyneModel::VLP16 || model == VelodyneModel::VLP16HiRes;
  for (std::size_t g = 0; g < kFiringGroups; ++g)
    for (std::size_t bank = 0; bank < kBanks; ++bank)
      for (std::size_t j = 0; j < kChannels; ++j)
        firing_us_[(g * kBanks + bank) * kChannels + j] =
            velodyne_firing_offset_us(model, g, j, vlp16 ? j % 16 : bank * kChannels + j);
  for (std::size_t slot = 0; slot < LaserSlots::kSlots; ++slot) {
    const std::size_t bank = slot / kChannels, j = slot % kChannels;
    const std::size_t laser = vlp16 ? j % 16 : std::min(slot, calibration_.lasers.size() - 1);
    const VelodyneLaser& l = calibration_.lasers[laser];
    slots_.cos_vertical[slot] = static_cast<float>(l.cos_vertical);
    slots_.sin_vertical[slot] = static_cast<float>(l.sin_vertical);
    slots_.cos_rotation[slot] = static_cast<float>(l.cos_rotation);
    slots_.sin_rotation[slot] = static_cast<float>(l.sin_rotation);
    slots_.vertical_offset[slot] = static_cast<float>(l.vertical_offset);
    slots_.horizontal_offset[slot] = static_cast<float>(l.horizontal_offset);
    slots_.distance_offset[slot] = l.distance_offset;
    slots_.firing_delay[slot] = static_cast<float>(firing_us(0, bank, j) - firing_us(0, 0, 0));
    slots_.laser[slot] = static_cast<std::uint16_t>(laser);
    slots_.ring[slot] = l.ring;
    if (l.two_point) {
      slots_.two_point_slope_x[slot] = static_cast<float>((l.distance_offset - l.distance_offset_x) / (25.04 - 2.4));
      slots_.two_point_slope_y[slot] = static_cast<float>((l.distance_offset - l.distance_offset_y) / (25.04 - 1.93));
      slots_.two_point_offset_x[slot] = static_cast<float>(l.distance_offset_x - l.distance_offset);
      slots_.two_point_offset_y[slot] = static_cast<float>(l.distance_offset_y - l.distance_offset);
    }
    if (l.focal_slope != 0) {
      const double f = 1.0 - l.focal_distance / 13100.0;
      slots_.focal_offset[slot] = static_cast<float>(256.0 * f * f);
      slots_.focal_slope[slot] = static_cast<float>(l.focal_slope);
      slots_.min_intensity[slot] = static_cast<float>(l.min_intensity);
      slots_.max_intensity[slot] = static_cast<float>(l.max_intensity);
    }
    corrections_ = corrections_ || l.two_point || l.focal_slope != 0;
  }
}

// The firings' angles of a block whose azimuth is `hundredths`: each firing is the block's azimuth
// plus e = rate * delay (under a degree), so cos e and sin e go by their series and the sums; alpha =
// azimuth - rotation correction by the angle-difference identities. Vectorised over the 32 channels.
void VelodyneDecoder::firing_angles(std::uint16_t hundredths, std::size_t bank, double rate,
                                    BlockAngles& out) const {
  const SinCos block = sincos_table()[hundredths];  // whole hundredths: exact entries
  const auto bc = static_cast<float>(block.c), bs = static_cast<float>(block.s);
  const auto rate_rad = static_cast<float>(rate * kDeg);
  const float azimuth = static_cast<float>(hundredths) * 0.01f;
  const std::size_t s0 = bank * kChannels;
  for (std::size_t j = 0; j < kChannels; ++j) {
    const std::size_t i = s0 + j;
    const float e = rate_rad * slots_.firing_delay[i], e2 = e * e;
    const float ce = 1.0f - 0.5f * e2, se = e * (1.0f - e2 * (1.0f / 6.0f));
    const float cf = bc * ce - bs * se, sf = bs * ce + bc * se;
    out.cos_alpha[j] = cf * slots_.cos_rotation[i] + sf * slots_.sin_rotation[i];
    out.sin_alpha[j] = sf * slots_.cos_rotation[i] - cf * slots_.sin_rotation[i];
    out.azimuth[j] = azimuth + e * static_cast<float>(180.0 / M_PI);  // may pass 360: wrapped on output
  }
}

// One block: the geometry of all 32 channels in float columns (vectorised), then the returns
// appended in channel order. kHdl64: the calibration has two-point distance or focal intensity
// corrections (lasers without them carry zero terms); other calibrations skip that arithmetic.
template <bool kHdl64>
void VelodyneDecoder::decode_block(const std::byte* block, std::size_t bank, const std::byte* partner,
                                   std::uint8_t echo, const BlockAngles& angles, const double* firing,
                                   double packet_time, std::vector<LidarPoint>& out) const {
  // Unpacked first: strided byte loads would stop the geometry loop from vectorising.
  std::array<std::uint16_t, kChannels> raw;
  alignas(32) std::array<float, kChannels> raw_intensity;
  for (std::size_t j = 0; j < kChannels; ++j) {
    raw[j] = le16(block + 4 + 3 * j);
    raw_intensity[j] = static_cast<float>(std::to_integer<unsigned>(block[6 + 3 * j]));
  }
  const std::size_t s0 = bank * kChannels;
  const double res = calibration_.distance_resolution;
  alignas(32) std::array<float, kChannels> x, y, z, d, intensity;
  for (std::size_t j = 0; j < kChannels; ++j) {
    const std::size_t i = s0 + j;
    const float ca = angles.cos_alpha[j], sa = angles.sin_alpha[j];
    const float cv = slots_.cos_vertical[i], sv = slots_.sin_vertical[i];
    const float vo = slots_.vertical_offset[i], ho = slots_.horizontal_offset[i];
    // In double: the distance is the one output kept to the float's last bit.
    const auto dist = static_cast<float>(static_cast<double>(raw[j]) * res + slots_.distance_offset[i]);
    // HDL-64E two-point correction: the distance offset varies linearly with |x| and |y| between the
    // two calibration distances (the manual's model, as the ROS driver applies it).
    float dx = dist, dy = dist;
    if constexpr (kHdl64) {
      const float xy0 = dist * cv - vo * sv;
      const float xx = std::abs(xy0 * sa - ho * ca), yy = std::abs(xy0 * ca + ho * sa);
      dx += slots_.two_point_slope_x[i] * (xx - 2.4f) + slots_.two_point_offset_x[i];
      dy += slots_.two_point_slope_y[i] * (yy - 1.93f) + slots_.two_point_offset_y[i];
    }
    // The manual's frame (y forward), then REP-103: x = y_manual, y = -x_manual.
    const float xm = (dx * cv - vo * sv) * sa - ho * ca;
    const float ym = (dy * cv - vo * sv) * ca + ho * sa;
    x[j] = ym, y[j] = -xm;
    z[j] = dy * sv + vo * cv;
    d[j] = dist;
    intensity[j] = raw_intensity[j];
    if constexpr (kHdl64) {
      // The focal model, clamped to the laser's range (identity for lasers without it).
      const float r = 1.0f - static_cast<float>(raw[j]) * (1.0f / 65535.0f);
      const float focal = std::abs(slots_.focal_offset[i] - 256.0f * r * r);
      intensity[j] = std::clamp(intensity[j] + slots_.focal_slope[i] * focal, slots_.min_intensity[i],
                                slots_.max_intensity[i]);
    }
  }
  for (std::size_t j = 0; j < kChannels; ++j) {
    if (raw[j] == 0) continue;  // no return
    // In dual mode a single echo is reported twice; keep one.
    if (partner && le16(partner + 4 + 3 * j) == raw[j] && partner[6 + 3 * j] == block[6 + 3 * j]) continue;
    const std::size_t i = s0 + j;
    out.push_back(LidarPoint{.x = x[j],
                             .y = y[j],
                             .z = z[j],
                             .intensity = intensity[j],
                             .azimuth = angles.azimuth[j] >= 360.0f ? angles.azimuth[j] - 360.0f : angles.azimuth[j],
                             .distance = d[j],
                             .ring = slots_.ring[i],
                             .channel = slots_.laser[i],
                             .return_type = echo,
                             .stamp = packet_time + firing[j] * 1e-6});
  }
}

VelodyneDecoder::NebulaAngles VelodyneDecoder::nebula_azimuth(double base, double diff, double block_azimuth,
                                                             std::size_t j, std::size_t laser, double rotation) const {
  double hundredths = block_azimuth * 100.0;
  switch (model_) {
    case VelodyneModel::VLP16:
    case VelodyneModel::VLP16HiRes:
      hundredths = base + diff * (static_cast<double>(j % 16) * 2.304 + static_cast<double>(j / 16) * 55.296) / 110.592;
      break;
    case VelodyneModel::VLP32C:
      // nebula steps every channel by one 2.304 µs slot, although the manual fires them in pairs.
      hundredths = base + diff * (2.304 / 55.296) * static_cast<double>(j);
      break;
    case VelodyneModel::VLS128: {
      const std::size_t order = laser / 8;
      hundredths = base + diff * (2.665 / 53.3) * static_cast<double>(order + order / 8);
      break;
    }
    case VelodyneModel::HDL32E:
    case VelodyneModel::HDL64E_S2:
    case VelodyneModel::HDL64E_S3:
      break;
  }
  double corrected = hundredths - rotation / kDeg * 100.0;
  if (corrected < 0) corrected += 36000.0;
  corrected = std::fmod(std::round(corrected), 36000.0) * 0.01;
  // The azimuth nebula reports (and filters the cloud angle on): VLP-32C the block's, VLS-128 the
  // corrected one, VLP-16 the interpolated one (its lasers have no rotation correction).
  double reported = std::fmod(std::round(hundredths), 36000.0) * 0.01;
  if (model_ == VelodyneModel::VLP32C) reported = block_azimuth;
  if (model_ == VelodyneModel::VLS128) reported = corrected;
  return {reported, corrected};
}

namespace {

// How the 12 blocks of a packet map onto lasers, firings and echoes, per model and return mode.
struct BlockPlan {
  bool used = false;
  std::size_t bank = 0;      // 32-laser bank (from the block flag)
  std::size_t group = 0;     // firing group: blocks of one group fired at the same time
  std::uint8_t echo = kReturnSingle;
  int partner = -1;          // dual: the block holding the other echo, checked for repeats
  int next = -1;             // first block of the next firing group, for the rotation rate
};

bool is_hdl64(VelodyneModel m) { return m == VelodyneModel::HDL64E_S2 || m == VelodyneModel::HDL64E_S3; }

std::array<BlockPlan, kBlocks> plan_blocks(VelodyneModel m, bool dual, const std::array<int, kBlocks>& bank) {
  std::array<BlockPlan, kBlocks> p{};
  for (std::size_t b = 0; b < kBlocks; ++b) {
    BlockPlan& q = p[b];
    q.used = true;
    q.bank = static_cast<std::size_t>(std::max(bank[b], 0));
    const int ib = static_cast<int>(b);
    if (m == VelodyneModel::VLS128) {
      // Four banks fire together; dual mode fills blocks 0-3 (last) and 4-7 (strongest).
      q.used = !dual || b < 8;
      q.group = dual ? 0 : b / 4;
      q.echo = !dual ? kReturnSingle : b < 4 ? kReturnLast : kReturnStrongest;
      q.partner = dual && b >= 4 ? ib - 4 : -1;
      q.next = dual ? -1 : ib - ib % 4 + 4;
    } else if (is_hdl64(m)) {
      // Upper and lower blocks fire together; dual mode: blocks i strongest, i+2 last.
      q.group = dual ? b / 4 : b / 2;
      q.echo = !dual ? kReturnSingle : (b / 2) % 2 == 0 ? kReturnStrongest : kReturnLast;
      q.partner = dual && (b / 2) % 2 == 1 ? ib - 2 : -1;
      q.next = dual ? ib - ib % 4 + 4 : ib - ib % 2 + 2;
    } else {
      // One block a firing; dual mode pairs them: even blocks last, odd blocks strongest.
      q.group = dual ? b / 2 : b;
      q.echo = !dual ? kReturnSingle : b % 2 == 0 ? kReturnLast : kReturnStrongest;
      q.partner = dual && b % 2 == 1 ? ib - 1 : -1;
      q.next = dual ? ib - ib % 2 + 2 : ib + 1;
    }
    if (q.next >= static_cast<int>(kBlocks)) q.next = -1;
  }
  return p;
}

}  // namespace

PacketError VelodyneDecoder::decode(std::span<const std::byte> payload, double hour_base, std::vector<LidarPoint>& out) {
  if (payload.size() != kPacketSize) return PacketError::kWrongSize;
  const VelodynePacketInfo pi = *info(payload);
  const bool vls = model_ == VelodyneModel::VLS128, hdl64 = is_hdl64(model_);

  // Validate every block before emitting anything: a bad packet must not leave half its points.
  std::array<int, kBlocks> bank{};
  std::array<double, kBlocks> azimuth{};
  for (std::size_t b = 0; b < kBlocks; ++b) {
    const std::byte* block = payload.data() + b * kBlockSize;
    bank[b] = bank_of_flag(le16(block));
    const std::uint16_t az = le16(block + 2);
    azimuth[b] = az * 0.01;
    const bool allowed = vls ? bank[b] >= 0 : hdl64 ? (bank[b] == 0 || bank[b] == 1) : bank[b] == 0;
    if (vls && pi.return_mode == 0x39 && b >= 8) continue;  // unused in VLS-128 dual mode
    if (!allowed) return PacketError::kBadBlockFlag;
    if (az >= 36000) return PacketError::kAzimuthOutOfRange;
  }
  // HDL-64E has no return-mode byte: a dual packet repeats each firing's azimuth two blocks on.
  const bool dual = hdl64 ? azimuth[0] == azimuth[2] : pi.return_mode == 0x39;
  const auto plan = plan_blocks(model_, dual, bank);
  return_mode_ = dual ? "dual" : hdl64 ? "single" : pi.return_mode == 0x38 ? "last" : "strongest";

  // Rotation rate over the packet (degrees per µs); one-group packets keep the previous packet's.
  std::size_t last_group_block = 0;
  for (std::size_t b = 0; b < kBlocks; ++b)
    if (plan[b].used && plan[b].group > plan[last_group_block].group) last_group_block = b;
  if (plan[last_group_block].group > 0) {
    const double span = azimuth_step(azimuth[0], azimuth[last_group_block]);
    const double dt = firing_us(plan[last_group_block].group, 0, 0) - firing_us(0, 0, 0);
    if (dt > 0 && span < 10.0) rate_ = span / dt;  // > 10 degrees a packet is a gap, not a rotation
  }
  const double packet_time = hour_base + static_cast<double>(pi.top_of_hour_us) * 1e-6;
  const auto& table = sincos_table();
  // nebula's per-block base azimuth and difference (hundredths of a degree), replaying its loop.
  std::array<double, kBlocks> nebula_base{}, nebula_diff{};
  const bool nebula = azimuth_model_ == AzimuthModel::Nebula && !hdl64;
  if (nebula) {
    const std::size_t step = 1 + (dual ? 1 : 0), end = vls ? kBlocks - 4 * (dual ? 1 : 0) : kBlocks;
    double next = 0, last_diff = 0;
    for (std::size_t b = 0; b < end; ++b) {
      const double base = b == 0 ? azimuth[0] * 100.0 : next;
      double diff;
      if (b + step < kBlocks) {
        next = std::round(azimuth[b + step] * 100.0);
        diff = std::fmod(36000.0 + next - base, 36000.0);
        last_diff = diff;
      } else {
        diff = b == end - 1 ? 0.0 : last_diff;
      }
      nebula_base[b] = std::round(base), nebula_diff[b] = diff;
    }
  }
  // Grow geometrically: callers append a whole scan packet by packet, and an exact reserve here
  // would reallocate (and copy the scan so far) on every packet.
  if (out.capacity() < out.size() + kBlocks * kChannels) out.reserve(std::max(2 * out.capacity(), out.size() + kBlocks * kChannels));

  for (std::size_t b = 0; b < kBlocks; ++b) {
    const BlockPlan& q = plan[b];
    if (!q.used) continue;
    if (returns_ == ReturnSelection::Strongest && q.echo == kReturnLast) continue;
    if (returns_ == ReturnSelection::Last && q.echo == kReturnStrongest) continue;
    const std::byte* block = payload.data() + b * kBlockSize;
    // The block azimuth is the firing group's, at its first firing (bank 0 where banks fire together).
    const double t0 = firing_us(q.group, 0, 0);
    // The block's own rate, to the next firing group's azimuth (the last group keeps the packet rate).
    double rate = rate_;
    if (q.next >= 0) {
      const double span = azimuth_step(azimuth[b], azimuth[q.next]);
      const double dt = firing_us(q.group + 1, 0, 0) - t0;
      if (dt > 0 && span < 5.0) rate = span / dt;
    }
    BlockAngles angles;
    if (nebula) {
      for (std::size_t j = 0; j < kChannels; ++j) {
        const std::size_t laser = slots_.laser[q.bank * kChannels + j];
        const NebulaAngles n =
            nebula_azimuth(nebula_base[b], nebula_diff[b], azimuth[b], j, laser, calibration_.lasers[laser].rotation);
        const SinCos a = sincos_degrees(table, n.corrected);
        angles.cos_alpha[j] = static_cast<float>(a.c), angles.sin_alpha[j] = static_cast<float>(a.s);
        angles.azimuth[j] = static_cast<float>(n.azimuth);
      }
    } else {
      firing_angles(le16(block + 2), q.bank, rate, angles);
    }
    const std::byte* partner = q.partner >= 0 && returns_ == ReturnSelection::Dual
                                   ? payload.data() + static_cast<std::size_t>(q.partner) * kBlockSize
                                   : nullptr;
    const double* firing = &firing_us_[(q.group * kBanks + q.bank) * kChannels];
    if (corrections_)
      decode_block<true>(block, q.bank, partner, q.echo, angles, firing, packet_time, out);
    else
      decode_block<false>(block, q.bank, partner, q.echo, angles, firing, packet_time, out);
  }
  return PacketError::kNone;
}

}  // namespace ndtloc::drivers
