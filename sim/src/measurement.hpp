// What a simulated LiDAR return is, shared by the sensor models: a keyed random stream (the same
// ray gets the same noise whichever thread casts it), dropouts, range noise, mixed pixels at depth
// edges and an intensity per kind of surface. Private to sim/.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>

#include "ndtloc/sim/raycast.hpp"

namespace ndtloc::sim::detail {

// SplitMix64 of a key.
inline std::uint64_t mix(std::uint64_t z) {
  z += 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
// Uniform in (0, 1) from a key.
inline double unit(std::uint64_t key) {
  return (static_cast<double>(mix(key) >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

struct ReturnModel {
  double max_range = 100;    // metres
  double range_noise = 0;    // metres, standard deviation
  double dropout = 0;        // probability that a return is lost
  double beam_divergence = 0;  // radians, full angle (0: a thin ray, no mixed pixels)
};

// A beam whose footprint straddles a depth edge (a wall's corner in front of the street behind) is
// reported by the sensor somewhere between the two surfaces: a mixed pixel, a point on neither. (One
// surface seen at a grazing angle spreads the footprint too, but its returns average on it.)
inline constexpr double kDepthEdge = 0.2;  // metres between the footprint's two surfaces

struct Return {
  double range;              // metres from the ray's origin
  std::uint8_t intensity;    // 1..255, by surface
};

// The return of one ray (unit direction) at `time` since the trajectory began, or none (nothing within
// range, or dropped).
inline std::optional<Return> measure(const RayCaster& world, const Eigen::Vector3d& origin,
                                     const Eigen::Vector3d& direction, const ReturnModel& m, std::uint64_t key,
                                     double time) {
  if (m.dropout > 0 && unit(key) < m.dropout) return std::nullopt;
  const auto hit = world.cast(origin, direction, m.max_range, key, time);
  if (!hit) return std::nullopt;
  double range = hit->range;
  if (m.beam_divergence > 0) {
    // The footprint's far rim, on a side drawn for this ray: it sees the other surface at an edge.
    const Eigen::Vector3d across = std::abs(direction.z()) < 0.9 ? Eigen::Vector3d::UnitZ() : Eigen::Vector3d::UnitX();
    const Eigen::Vector3d u = direction.cross(across).normalized(), v = direction.cross(u);
    const double a = 2 * M_PI * unit(key + 7);
    const Eigen::Vector3d rim = (direction + 0.5 * m.beam_divergence * (std::cos(a) * u + std::sin(a) * v)).normalized();
    const auto other = world.cast(origin, rim, m.max_range, key, time);  // foliage: the same depth
    const bool another = other && (other->surface != hit->surface || other->index != hit->index);
    if (another && std::abs(other->range - range) > kDepthEdge) range += unit(key + 8) * (other->range - range);
  }
  if (m.range_noise > 0) {  // Box-Muller from two keyed uniforms
    const double u1 = unit(key + 1), u2 = unit(key + 2);
    range += m.range_noise * std::sqrt(-2 * std::log(u1)) * std::cos(2 * M_PI * u2);
  }
  static constexpr int kBase[] = {25, 70, 140, 35};  // ground, boxes, poles, foliage
  const int v = kBase[hit->surface] + static_cast<int>(unit(key + 3) * 20) - 10;
  return Return{range, static_cast<std::uint8_t>(std::clamp(v, 1, 255))};
}

}  // namespace ndtloc::sim::detail
