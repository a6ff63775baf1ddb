// Groups points by voxel: a radix sort of (voxel, point index) that keeps point order inside a voxel,
// so per-voxel sums are the same whatever the thread count.
//
// Keys are mixed-radix indices over the occupied box of voxels, not the packed 63-bit keys: a LiDAR
// scan at a 0.1 m leaf needs ~27 bits, three 11-bit passes over one array of (key << 32 | index).
#pragma once

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include <Eigen/Core>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/parallel_reduce.h>

#include "ndtloc/core/voxel_key.hpp"

namespace ndtloc::detail {

struct VoxelRuns {
  std::vector<std::uint32_t> order;   // point indices, sorted by voxel, then by index
  std::vector<std::uint64_t> keys;    // keys[r]: packed voxel_key of run r, ascending
  std::vector<std::uint32_t> starts;  // run r is order[starts[r] .. starts[r + 1])
  std::size_t runs() const { return keys.size(); }

  // Sort buffers, kept so that a VoxelRuns reused scan after scan stops allocating once warm.
  std::vector<std::uint64_t> k0, k1;
  std::vector<std::uint32_t> i1;
  std::vector<std::uint32_t> count;
};

// floor() as an integer without a libm call (baseline x86-64 has no SSE4.1 round).
inline std::int64_t floor_to_int(double v) {
  const auto i = static_cast<std::int64_t>(v);
  return i - (v < static_cast<double>(i));
}

struct PointBox {
  double lo[3] = {std::numeric_limits<double>::infinity(), std::numeric_limits<double>::infinity(),
                  std::numeric_limits<double>::infinity()};
  double hi[3] = {-std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                  -std::numeric_limits<double>::infinity()};
  std::size_t valid = 0;
};

// Sorts the radix keys already in out.k0 (and, for wide keys, indices in out.order); `bits` wide.
void radix_sort_keys(VoxelRuns& out, std::size_t n, int bits, bool packed_index);

// point(i, p) sets p and returns false for a point to leave out (non-finite, cropped).
template <class PointAt>
void group_by_voxel(std::size_t n, PointAt&& point, const Eigen::Vector3d& inv_leaf, VoxelRuns& out) {
  out.order.clear();
  out.keys.clear();
  out.starts.clear();
  const double ix = inv_leaf.x(), iy = inv_leaf.y(), iz = inv_leaf.z();
  constexpr double kLimit = static_cast<double>(kVoxelAxisLimit - 1);
  // Scaled coordinates of point i, false when it is left out. Also false for NaN; the margin keeps the
  // packed key in range.
  auto scaled = [&](std::size_t i, double s[3]) {
    Eigen::Vector3d p;
    if (!point(i, p)) return false;
    s[0] = p.x() * ix, s[1] = p.y() * iy, s[2] = p.z() * iz;
    return s[0] > -kLimit && s[0] < kLimit && s[1] > -kLimit && s[1] < kLimit && s[2] > -kLimit && s[2] < kLimit;
  };
  // The box of scaled coordinates; floor is monotonic, so it bounds the voxel coordinates too.
  const PointBox box = tbb::parallel_reduce(
      tbb::blocked_range<std::size_t>(0, n, 4096), PointBox{},
      [&](const tbb::blocked_range<std::size_t>& r, PointBox b) {
        double s[3];
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          if (!scaled(i, s)) continue;
          for (int d = 0; d < 3; ++d) b.lo[d] = std::min(b.lo[d], s[d]), b.hi[d] = std::max(b.hi[d], s[d]);
          ++b.valid;
        }
        return b;
      },
      [](PointBox a, const PointBox& b) {
        for (int d = 0; d < 3; ++d) a.lo[d] = std::min(a.lo[d], b.lo[d]), a.hi[d] = std::max(a.hi[d], b.hi[d]);
        a.valid += b.valid;
        return a;
      });
  if (box.valid == 0) {
    out.starts.push_back(0);
    return;
  }
  const std::int64_t lo[3] = {floor_to_int(box.lo[0]), floor_to_int(box.lo[1]), floor_to_int(box.lo[2])};
  const std::int64_t hi[3] = {floor_to_int(box.hi[0]), floor_to_int(box.hi[1]), floor_to_int(box.hi[2])};
  const std::uint64_t ny = static_cast<std::uint64_t>(hi[1] - lo[1] + 1);
  const std::uint64_t nz = static_cast<std::uint64_t>(hi[2] - lo[2] + 1);
  const std::uint64_t cells = static_cast<std::uint64_t>(hi[0] - lo[0] + 1) * ny * nz;  // < 2^63
  // Left-out points get the key one past the last cell and sort to the end, after the valid ones.
  const bool packed = cells < (std::uint64_t{1} << 32) - 1;
  const std::uint64_t none = cells;
  out.k0.resize(n);
  if (!packed) out.order.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const tbb::blocked_range<std::size_t>& r) {
    double s[3];
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      std::uint64_t key = none;
      if (scaled(i, s))
        key = (static_cast<std::uint64_t>(floor_to_int(s[0]) - lo[0]) * ny +
               static_cast<std::uint64_t>(floor_to_int(s[1]) - lo[1])) * nz +
              static_cast<std::uint64_t>(floor_to_int(s[2]) - lo[2]);
      if (packed) {
        out.k0[i] = key << 32 | i;
      } else {
        out.k0[i] = key;
        out.order[i] = static_cast<std::uint32_t>(i);
      }
    }
  });
  radix_sort_keys(out, n, std::bit_width(none), packed);

  // Runs over the valid prefix; the packed voxel key is decoded once per run.
  const std::size_t valid = box.valid;
  out.order.resize(n);
  if (packed)
    for (std::size_t j = 0; j < valid; ++j) out.order[j] = static_cast<std::uint32_t>(out.k0[j]);
  out.order.resize(valid);
  auto cell_of = [&](std::size_t j) { return packed ? out.k0[j] >> 32 : out.k0[j]; };
  for (std::size_t j = 0; j < valid; ++j) {
    const std::uint64_t cell = cell_of(j);
    if (j != 0 && cell == cell_of(j - 1)) continue;
    const std::int64_t z = static_cast<std::int64_t>(cell % nz) + lo[2];
    const std::int64_t y = static_cast<std::int64_t>((cell / nz) % ny) + lo[1];
    const std::int64_t x = static_cast<std::int64_t>(cell / nz / ny) + lo[0];
    out.keys.push_back(voxel_key(x, y, z));
    out.starts.push_back(static_cast<std::uint32_t>(j));
  }
  out.starts.push_back(static_cast<std::uint32_t>(valid));
}

}  // namespace ndtloc::detail
