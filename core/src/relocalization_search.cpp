#include "ndtloc/core/relocalization_search.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ndtloc {

bool usable(const NdtResult& m) {
  return m.reason == StopReason::Converged || m.reason == StopReason::MaxIterations || m.reason == StopReason::Oscillation;
}

RelocalizationSearch::RelocalizationSearch(SearchGrid grid) : grid_(grid) {}

void RelocalizationSearch::reset() {
  ring_ = 1;
  next_ = 1;
  exhausted_ = false;
}

void RelocalizationSearch::build_ring() {
  // The basin of a match is a few degrees wide in yaw, but metres in x and y: yaw is stepped finer.
  const double r = grid_.radius * ring_, a = grid_.yaw_deg * M_PI / 180;
  starts_.clear();
  for (int k = 0; k < 2 * ring_ + 1; ++k) {
    const int step = (k + 1) / 2;                      // 0, 1, 1, 2, 2, ...
    const double yaw = (k % 2 == 1 ? -step : step) * a;  // 0, -a, +a, -2a, +2a, ...
    for (const double dx : {0.0, -r, r})
      for (const double dy : {0.0, -r, r}) starts_.emplace_back(dx, dy, yaw);
  }
  built_ring_ = ring_;
  next_ = 1;
}

SearchOutcome RelocalizationSearch::run(const ScanMatcher& matcher, std::span<const Eigen::Vector3f> points,
                                        const Eigen::Isometry3d& guess, int budget, bool with_guess,
                                        const std::function<bool(const NdtResult&)>& accept) {
  if (built_ring_ != ring_) build_ring();
  SearchOutcome out;
  auto consider = [&](const Eigen::Vector3d& offset) {
    Eigen::Isometry3d start = guess;
    start.translate(Eigen::Vector3d(offset.x(), offset.y(), 0));
    start.rotate(Eigen::AngleAxisd(offset.z(), Eigen::Vector3d::UnitZ()));
    ++out.starts;
    NdtResult m = matcher.align_coarse_to_fine(points, start);
    const int iterations = std::max(1, m.iterations);
    if (accept(m)) {
      out.best = std::move(m), out.usable = out.accepted = true;
      reset();
    } else if (usable(m) && (!out.usable || m.nvtl > out.best.nvtl)) {
      out.best = std::move(m), out.usable = true;
    }
    return iterations;
  };
  if (with_guess && (consider(starts_[0]), out.accepted)) return out;
  const int limit = budget > 0 ? budget : std::numeric_limits<int>::max();
  int spent = 0;
  for (std::size_t tried = 1; tried < starts_.size() && spent < limit && !out.accepted; ++tried) {
    spent += consider(starts_[next_]);
    if (out.accepted) break;
    if (++next_ == starts_.size()) {
      next_ = 1;
      exhausted_ = exhausted_ || ring_ >= grid_.rings;
      ring_ = std::min(ring_ + 1, std::max(1, grid_.rings));
      if (built_ring_ != ring_) break;  // the next call goes on in the wider ring
    }
  }
  return out;
}

}  // namespace ndtloc
