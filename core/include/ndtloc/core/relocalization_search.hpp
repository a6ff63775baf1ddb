// Re-localization: NDT started from a grid of poses around a guess (x, y in the guess's frame, yaw),
// the best NVTL winning. The grid is searched ring by ring - ring k: x, y at 0 and +-k radius, yaw
// every yaw step out to +-k steps - and widened only once all of a ring's starts have been tried
// (the near ones are the likelier). A search may be spread over several calls, each with a budget of
// Newton iterations: the next call goes on where the last stopped, around its own guess. The
// Localizer runs one inline; a caller with a real-time deadline runs one off the matching path.
#pragma once

#include <cstddef>
#include <functional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/scan_matcher.hpp"

namespace ndtloc {

struct SearchGrid {
  double radius = 2.0;    // metres between rings in x and y
  double yaw_deg = 10.0;  // degrees between starts in yaw
  int rings = 3;          // the widest ring
};

struct SearchOutcome {
  NdtResult best;         // the best usable match so far (valid when `usable`)
  bool usable = false;
  bool accepted = false;  // `accept` took `best`: the search is over
  int starts = 0;         // alignments run by this call
};

class RelocalizationSearch {
 public:
  explicit RelocalizationSearch(SearchGrid grid = {});

  // Back to ring 1's first start (a new loss, a new initial pose).
  void reset();
  // Aligns (coarse to fine over the map's levels) from the grid's starts around `guess` until `accept` takes a result or `budget` Newton
  // iterations are spent (0: no limit; a begun start runs to its end, since a match cut short
  // cannot be judged by its NVTL). The guess itself is start 0 of every ring: run only when
  // `with_guess` (a caller that matched at the guess already passes false).
  SearchOutcome run(const ScanMatcher& matcher, std::span<const Eigen::Vector3f> points, const Eigen::Isometry3d& guess,
                    int budget, bool with_guess, const std::function<bool(const NdtResult&)>& accept);

  // Every start of the widest ring has been tried since the last reset.
  bool exhausted() const { return exhausted_; }

 private:
  void build_ring();

  SearchGrid grid_;
  std::vector<Eigen::Vector3d> starts_;  // (dx, dy, yaw) offsets from the guess; [0] is the guess
  int ring_ = 1, built_ring_ = 0;        // the ring to search; the ring starts_ holds
  std::size_t next_ = 1;                 // where the next call goes on
  bool exhausted_ = false;
};

// A match that ended where it could be judged: converged, out of iterations, or dithering.
bool usable(const NdtResult& m);

}  // namespace ndtloc
