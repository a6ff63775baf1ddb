// The inverse of VelodyneDecoder for the simulator: firings in, 1206-byte data packets out, with the
// factory bytes of the model (single return, strongest). VLP-16 (and Hi-Res), VLP-32C and HDL-32E.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>

#include "ndtloc/drivers/velodyne.hpp"

namespace ndtloc::sim {

// One firing of all the model's lasers (16 or 32) in packet order. The azimuth is where the firing
// sequence starts (what the block azimuth field carries); ranges are metres as the sensor measures
// them (before any calibration offset), 0 for no return.
struct VelodyneFiring {
  double azimuth_deg = 0;
  std::uint32_t top_of_hour_us = 0;  // firing time, microseconds past the hour
  std::array<double, 32> range{};
  std::array<std::uint8_t, 32> intensity{};
};

using VelodynePacket = std::array<std::byte, 1206>;

class VelodyneEncoder {
 public:
  // Throws std::invalid_argument for a model it cannot encode (HDL-64E, VLS-128).
  explicit VelodyneEncoder(drivers::VelodyneModel model);

  // Firings per packet: 24 for VLP-16 (two per block), 12 for the 32-laser models.
  std::size_t firings_per_packet() const;
  // Adds a firing; once a packet's worth is in, returns the packet (stamped with its first firing's
  // time) and starts the next. Ranges are rounded to the model's distance unit; ranges beyond what
  // 16 bits of it hold read as no return.
  std::optional<VelodynePacket> add(const VelodyneFiring& firing);

 private:
  drivers::VelodyneModel model_;
  double resolution_;
  std::size_t lasers_;
  VelodynePacket packet_{};
  std::size_t count_ = 0;
};

}  // namespace ndtloc::sim
