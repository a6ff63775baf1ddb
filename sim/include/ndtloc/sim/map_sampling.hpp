// A survey-quality map of a World: points on every static surface (ground, box sides and tops,
// poles, tree crowns), about `spacing` apart, deterministic by seed. Moving boxes are left out.
#pragma once

#include <cstdint>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/sim/world.hpp"

namespace ndtloc::sim {

// Fields x, y, z (float32). Throws std::invalid_argument for a spacing that is not positive.
PointCloud sample_map(const World& world, double spacing, std::uint32_t seed);

}  // namespace ndtloc::sim
