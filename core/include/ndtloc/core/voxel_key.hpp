// 64-bit voxel keys: 21 bits per axis, so integer voxel coordinates in [-2^20, 2^20) on each axis.
// At a 0.05 m leaf that is +-52 km around the origin, city-scale without overflow (PCL's int32
// bounding-box index overflows far earlier).
#pragma once

#include <cstdint>

namespace ndtloc {

struct VoxelCoord {
  std::int32_t x = 0, y = 0, z = 0;
  friend bool operator==(const VoxelCoord&, const VoxelCoord&) = default;
};

inline constexpr int kVoxelAxisBits = 21;
inline constexpr std::int64_t kVoxelAxisLimit = std::int64_t{1} << (kVoxelAxisBits - 1);  // |coord| bound
inline constexpr std::uint64_t kNoVoxelKey = ~std::uint64_t{0};                         // never a valid key

inline bool voxel_in_range(std::int64_t x, std::int64_t y, std::int64_t z) {
  return x >= -kVoxelAxisLimit && x < kVoxelAxisLimit && y >= -kVoxelAxisLimit && y < kVoxelAxisLimit &&
         z >= -kVoxelAxisLimit && z < kVoxelAxisLimit;
}

// Keys sort like (x, y, z) lexicographically.
inline std::uint64_t voxel_key(std::int64_t x, std::int64_t y, std::int64_t z) {
  constexpr std::uint64_t mask = (std::uint64_t{1} << kVoxelAxisBits) - 1;
  return ((static_cast<std::uint64_t>(x + kVoxelAxisLimit) & mask) << (2 * kVoxelAxisBits)) |
         ((static_cast<std::uint64_t>(y + kVoxelAxisLimit) & mask) << kVoxelAxisBits) |
         (static_cast<std::uint64_t>(z + kVoxelAxisLimit) & mask);
}
inline std::uint64_t voxel_key(const VoxelCoord& c) { return voxel_key(c.x, c.y, c.z); }

inline VoxelCoord voxel_coord_of_key(std::uint64_t key) {
  constexpr std::uint64_t mask = (std::uint64_t{1} << kVoxelAxisBits) - 1;
  return {static_cast<std::int32_t>(static_cast<std::int64_t>((key >> (2 * kVoxelAxisBits)) & mask) - kVoxelAxisLimit),
          static_cast<std::int32_t>(static_cast<std::int64_t>((key >> kVoxelAxisBits) & mask) - kVoxelAxisLimit),
          static_cast<std::int32_t>(static_cast<std::int64_t>(key & mask) - kVoxelAxisLimit)};
}

}  // namespace ndtloc
