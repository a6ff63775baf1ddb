#include "ndtloc/core/running_statistics.hpp"

#include <algorithm>
#include <cmath>

namespace ndtloc {
namespace {

const double kLogStep = std::log(1.01);

}  // namespace

std::size_t RunningStatistics::bin(double value) {
  if (!(value > kMin)) return 0;
  if (value >= kMax) return kBins - 1;
  const auto b = static_cast<std::size_t>(std::log(value / kMin) / kLogStep) + 1;
  return std::min(b, kBins - 2);
}

double RunningStatistics::value_of(std::size_t b) const {
  if (b == 0) return min_;
  if (b == kBins - 1) return max_;
  // Bin b holds (kMin 1.01^(b-1), kMin 1.01^b]: its geometric middle is within 0.5 % of any of them.
  const double middle = kMin * std::exp((static_cast<double>(b) - 0.5) * kLogStep);
  return std::clamp(middle, min_, max_);
}

void RunningStatistics::add(double value) {
  if (!(value >= 0)) value = 0;
  min_ = count_ == 0 ? value : std::min(min_, value);
  max_ = count_ == 0 ? value : std::max(max_, value);
  ++count_;
  sum_ += value, sum2_ += value * value;
  ++bins_[bin(value)];
}

double RunningStatistics::quantile(double q) const {
  if (count_ == 0) return 0;
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(q * static_cast<double>(count_))));
  if (rank >= count_) return max_;  // the largest value is kept exactly
  std::uint64_t seen = 0;
  for (std::size_t b = 0; b < kBins; ++b)
    if ((seen += bins_[b]) >= rank) return value_of(b);
  return max_;
}

Statistics RunningStatistics::summary() const {
  Statistics s;
  s.count = count_;
  if (count_ == 0) return s;
  const double n = static_cast<double>(count_);
  s.mean = sum_ / n;
  s.rmse = std::sqrt(sum2_ / n);
  s.max = max_;
  s.median = quantile(0.5);
  s.p99 = quantile(0.99);
  return s;
}

}  // namespace ndtloc
