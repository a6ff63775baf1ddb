// The inverse of OusterDecoder for the simulator: columns in, lidar packets out, in the LEGACY or
// RNG19_RFL8_SIG16_NIR16 profile of the metadata (a CRC-64 footer when the metadata says firmware
// 3.x), and the metadata JSON that a decoder (ours, the SDK's) reads back. Plus the sensor models
// the simulator offers (OS1-64, OS1-128).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "ndtloc/drivers/ouster.hpp"

namespace ndtloc::sim {

// One column of H pixels, all measured at `timestamp_ns`. Ranges in millimetres as the packet
// carries them (0 = no return); too large for the profile's range field reads as no return.
struct OusterColumn {
  std::uint64_t timestamp_ns = 0;
  std::uint16_t measurement_id = 0;
  std::uint16_t frame_id = 0;
  std::span<const std::uint32_t> range_mm;
  std::span<const std::uint8_t> reflectivity;
  std::span<const std::uint16_t> signal, near_ir;
};

class OusterEncoder {
 public:
  // Throws std::invalid_argument for a profile it cannot encode (the dual and low-data-rate ones).
  explicit OusterEncoder(drivers::OusterMetadata metadata);

  // Adds a column; once columns_per_packet are in, returns the packet (valid until the next call).
  // A packet's columns share one frame id; a column of a new frame with a packet half full
  // throws std::logic_error (frames are whole packets of columns, as the sensor sends them).
  std::optional<std::span<const std::byte>> add(const OusterColumn& column);

 private:
  drivers::OusterMetadata meta_;
  std::vector<std::byte> packet_;
  std::size_t count_ = 0;
};

// A model's metadata as the simulator's sensor reports it: "os1-64" or "os1-128" (45 degrees of
// vertical field, four beam azimuth offsets as in the gen-2 OS1), `columns` of 512, 1024 or 2048,
// `rate_hz` 10 or 20. Throws std::invalid_argument for anything else.
drivers::OusterMetadata simulated_ouster_metadata(std::string_view model, std::size_t columns, int rate_hz,
                                         drivers::OusterProfile profile = drivers::OusterProfile::Rng19Rfl8Sig16Nir16);


}  // namespace ndtloc::sim
