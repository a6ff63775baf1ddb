// Coarse to fine over a pyramid's levels, the 3-D and the 2-D NDT's alike (Magnusson 2009, sec.
// 6.2.2): each level aligns from where the coarser one ended, its step and convergence threshold
// scaled by its size over the finest's; a coarse level that does not end usable passes its start on.
// The result is the finest level's, with the iterations and the time of all levels. Private to core.
#pragma once

#include <cstddef>

#include <Eigen/Geometry>

#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/relocalization_search.hpp"

namespace ndtloc::detail {

// levels: coarsest first, not empty; size(level) its cell or voxel edge; align(level, start, scale).
// Levels before `first` are left out (a guess known well enough needs no wider basin).
template <class Levels, class Size, class Align>
NdtResult coarse_to_fine(const Levels& levels, Size&& size, Align&& align, const Eigen::Isometry3d& guess,
                         std::size_t first = 0) {
  const double fine = size(levels.back());
  Eigen::Isometry3d start = guess;
  int iterations = 0, oscillations = 0;
  double time_ms = 0;
  for (std::size_t k = first; k + 1 < levels.size(); ++k) {
    const NdtResult r = align(levels[k], start, size(levels[k]) / fine);
    iterations += r.iterations;
    oscillations += r.oscillations;
    time_ms += r.time_ms;
    if (usable(r)) start = r.pose;
  }
  NdtResult out = align(levels.back(), start, 1.0);
  out.iterations += iterations;
  out.oscillations += oscillations;
  out.time_ms += time_ms;
  return out;
}

}  // namespace ndtloc::detail
