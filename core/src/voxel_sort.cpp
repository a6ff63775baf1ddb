#include "voxel_sort.hpp"

#include <algorithm>
#include <array>
#include <bit>

#include "ndtloc/core/voxel_key.hpp"

namespace ndtloc::detail {

VoxelRuns group_by_voxel(std::span<const std::uint64_t> keys) {
  VoxelRuns out;
  // Keys relative to the smallest one, so that only the bits that vary are sorted (a LiDAR scan at a
  // 0.1 m leaf needs ~32 of the 63).
  std::uint64_t lo = kNoVoxelKey, hi = 0;
  std::size_t valid = 0;
  for (std::uint64_t k : keys) {
    if (k == kNoVoxelKey) continue;
    lo = std::min(lo, k);
    hi = std::max(hi, k);
    ++valid;
  }
  if (valid == 0) {
    out.starts.push_back(0);
    return out;
  }
  std::vector<std::uint64_t> k0(valid), k1(valid);
  std::vector<std::uint32_t> i0(valid), i1(valid);
  for (std::size_t i = 0, j = 0; i < keys.size(); ++i) {
    if (keys[i] == kNoVoxelKey) continue;
    k0[j] = keys[i] - lo;
    i0[j] = static_cast<std::uint32_t>(i);
    ++j;
  }
  // LSD radix sort, 11 bits a pass; stable, so equal keys keep ascending point indices.
  constexpr int kBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kBits;
  const int bits = std::bit_width(hi - lo);
  std::vector<std::uint32_t> count(kBuckets);
  for (int shift = 0; shift < bits; shift += kBits) {
    std::fill(count.begin(), count.end(), 0u);
    for (std::uint64_t k : k0) ++count[(k >> shift) & (kBuckets - 1)];
    std::uint32_t sum = 0;
    for (auto& c : count) {
      const std::uint32_t n = c;
      c = sum;
      sum += n;
    }
    for (std::size_t j = 0; j < valid; ++j) {
      const std::uint32_t dst = count[(k0[j] >> shift) & (kBuckets - 1)]++;
      k1[dst] = k0[j];
      i1[dst] = i0[j];
    }
    k0.swap(k1);
    i0.swap(i1);
  }
  out.order = std::move(i0);
  for (std::size_t j = 0; j < valid; ++j) {
    if (j == 0 || k0[j] != k0[j - 1]) {
      out.keys.push_back(k0[j] + lo);
      out.starts.push_back(static_cast<std::uint32_t>(j));
    }
  }
  out.starts.push_back(static_cast<std::uint32_t>(valid));
  return out;
}

}  // namespace ndtloc::detail
