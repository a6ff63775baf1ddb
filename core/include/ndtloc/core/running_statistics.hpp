// Statistics of an endless stream of non-negative values (latencies, errors) in constant memory, for
// a daemon that runs for months: count, mean, RMSE and max exactly; median and p99 from log-spaced
// bins, within 0.5 % of what statistics() gives for the same values (a bin's geometric middle,
// clamped to the values' range).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>

#include "ndtloc/core/trajectory.hpp"

namespace ndtloc {

class RunningStatistics {
 public:
  // Values below kMin share the first bin, above kMax the last; negative and NaN values count as 0.
  static constexpr double kMin = 1e-6, kMax = 1e6;

  void add(double value);
  std::size_t count() const { return count_; }
  // The smallest value v such that at least q of the values are <= v (as statistics()'s p99).
  double quantile(double q) const;
  // As statistics() of the values; median and p99 within the bins' resolution.
  Statistics summary() const;

 private:
  static constexpr std::size_t kBins = 2780;  // log(kMax / kMin) / log(1.01), plus the two ends
  static std::size_t bin(double value);
  double value_of(std::size_t bin) const;

  std::array<std::uint64_t, kBins> bins_{};
  std::size_t count_ = 0;
  double sum_ = 0, sum2_ = 0, min_ = 0, max_ = 0;
};

}  // namespace ndtloc
