#include "voxel_sort.hpp"

#include <bit>

namespace ndtloc::detail {

void radix_sort_keys(VoxelRuns& out, std::size_t n, int bits, bool packed_index) {
  // LSD radix sort, 11 bits a pass; stable, so equal keys keep ascending point indices. Packed keys
  // carry the index in the low 32 bits and sort on the bits above.
  constexpr int kBits = 11;
  constexpr std::size_t kBuckets = std::size_t{1} << kBits;
  auto& k0 = out.k0;
  auto& k1 = out.k1;
  auto& i0 = out.order;
  auto& i1 = out.i1;
  k1.resize(n);
  if (!packed_index) i1.resize(n);
  auto& count = out.count;
  count.resize(kBuckets);
  const int first = packed_index ? 32 : 0;
  for (int shift = first; shift < first + bits; shift += kBits) {
    std::fill(count.begin(), count.end(), 0u);
    for (std::size_t j = 0; j < n; ++j) ++count[(k0[j] >> shift) & (kBuckets - 1)];
    std::uint32_t sum = 0;
    for (auto& c : count) {
      const std::uint32_t m = c;
      c = sum;
      sum += m;
    }
    if (packed_index) {
      for (std::size_t j = 0; j < n; ++j) k1[count[(k0[j] >> shift) & (kBuckets - 1)]++] = k0[j];
    } else {
      for (std::size_t j = 0; j < n; ++j) {
        const std::uint32_t at = count[(k0[j] >> shift) & (kBuckets - 1)]++;
        k1[at] = k0[j];
        i1[at] = i0[j];
      }
      i0.swap(i1);
    }
    k0.swap(k1);
  }
}

}  // namespace ndtloc::detail
