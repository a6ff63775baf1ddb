#include "ndtloc/sim/velodyne_encoder.hpp"

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>

namespace ndtloc::sim {

using namespace ndtloc::drivers;
namespace {

std::uint8_t product_id(VelodyneModel m) {
  switch (m) {
    case VelodyneModel::VLP16: return 0x22;
    case VelodyneModel::VLP16HiRes: return 0x24;
    case VelodyneModel::VLP32C: return 0x28;
    case VelodyneModel::HDL32E: return 0x21;
    default: return 0;
  }
}

void put16(std::byte* p, std::uint16_t v) {
  p[0] = static_cast<std::byte>(v & 0xFF);
  p[1] = static_cast<std::byte>(v >> 8);
}

}  // namespace

VelodyneEncoder::VelodyneEncoder(VelodyneModel model)
    : model_(model), resolution_(velodyne_distance_resolution(model)), lasers_(0) {
  if (product_id(model) == 0)
    throw std::invalid_argument("velodyne encoder: cannot encode " + std::string(to_string(model)));
  lasers_ = (model == VelodyneModel::VLP16 || model == VelodyneModel::VLP16HiRes) ? 16 : 32;
}

std::size_t VelodyneEncoder::firings_per_packet() const { return lasers_ == 16 ? 24 : 12; }

std::optional<VelodynePacket> VelodyneEncoder::add(const VelodyneFiring& f) {
  // VLP-16: firing k goes to block k / 2, channels 16 (k % 2) .. +15; the block azimuth is the first's.
  const std::size_t block = lasers_ == 16 ? count_ / 2 : count_;
  const std::size_t first_channel = lasers_ == 16 ? 16 * (count_ % 2) : 0;
  std::byte* b = packet_.data() + 100 * block;
  if (first_channel == 0) {
    put16(b, 0xEEFF);
    double az = std::fmod(f.azimuth_deg, 360.0);
    if (az < 0) az += 360.0;
    put16(b + 2, static_cast<std::uint16_t>(static_cast<long>(std::lround(az * 100.0)) % 36000));
  }
  for (std::size_t j = 0; j < lasers_; ++j) {
    const double counts = std::round(f.range[j] / resolution_);
    const std::uint16_t raw = f.range[j] > 0 && counts >= 1 && counts <= 65535 ? static_cast<std::uint16_t>(counts) : 0;
    std::byte* c = b + 4 + 3 * (first_channel + j);
    put16(c, raw);
    c[2] = static_cast<std::byte>(f.intensity[j]);
  }
  if (count_ == 0) std::memcpy(packet_.data() + 1200, &f.top_of_hour_us, 4);
  if (++count_ < firings_per_packet()) return std::nullopt;
  packet_[1204] = std::byte{0x37};  // strongest return
  packet_[1205] = static_cast<std::byte>(product_id(model_));
  VelodynePacket done = packet_;
  packet_ = {};
  count_ = 0;
  return done;
}

}  // namespace ndtloc::sim
