// Groups points by voxel key: a radix sort of (key, point index) that keeps point order inside a voxel,
// so per-voxel sums are the same whatever the thread count.
#pragma once

#include <cstdint>
#include <span>
#include <vector>

namespace ndtloc::detail {

struct VoxelRuns {
  std::vector<std::uint32_t> order;   // point indices, sorted by key, then by index
  std::vector<std::uint64_t> keys;    // keys[r]: key of run r, ascending
  std::vector<std::uint32_t> starts;  // run r is order[starts[r] .. starts[r + 1])
  std::size_t runs() const { return keys.size(); }
};

// keys[i] is point i's key; points with kNoVoxelKey are left out.
VoxelRuns group_by_voxel(std::span<const std::uint64_t> keys);

}  // namespace ndtloc::detail
