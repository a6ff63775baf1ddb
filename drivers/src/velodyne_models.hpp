// The Velodyne models' fixed facts that the decoder and the calibration share: lasers, distance
// resolution and firing times, from the manuals.
#pragma once

#include <cstddef>

#include "ndtloc/drivers/velodyne.hpp"

namespace ndtloc::drivers {

struct VelodyneModelInfo {
  std::size_t lasers;
  double resolution;  // metres per count
};

VelodyneModelInfo velodyne_model_info(VelodyneModel m);

// Firing time (µs after the packet timestamp) of channel j of a block, `group` being the block's
// firing-group index (the block, the block pair in dual mode, or the bank of four for VLS-128).
double velodyne_firing_offset_us(VelodyneModel m, std::size_t group, std::size_t j, std::size_t laser);

}  // namespace ndtloc::drivers
