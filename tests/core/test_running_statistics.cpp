// RunningStatistics against statistics() of the same values: exact where it keeps exact sums, within
// the bins' 0.5 % for the quantiles, and the same memory after a million values as after one.
#include <gtest/gtest.h>

#include <random>
#include <vector>

#include "ndtloc/core/running_statistics.hpp"

namespace ndtloc {
namespace {

TEST(RunningStatistics, AgreesWithTheSortedStatistics) {
  std::mt19937 rng(7);
  std::lognormal_distribution<double> latency(std::log(5.0), 0.6);  // ms, a long right tail
  RunningStatistics running;
  std::vector<double> all;
  for (int i = 0; i < 100001; ++i) {
    const double v = latency(rng);
    running.add(v);
    all.push_back(v);
  }
  const Statistics want = statistics(all), got = running.summary();
  EXPECT_EQ(got.count, want.count);
  EXPECT_EQ(got.max, want.max);
  EXPECT_NEAR(got.mean, want.mean, 1e-9 * want.mean);
  EXPECT_NEAR(got.rmse, want.rmse, 1e-9 * want.rmse);
  EXPECT_NEAR(got.median, want.median, 0.005 * want.median);
  EXPECT_NEAR(got.p99, want.p99, 0.005 * want.p99);
}

TEST(RunningStatistics, EdgesAndBadValues) {
  RunningStatistics s;
  EXPECT_EQ(s.summary().count, 0u);
  EXPECT_EQ(s.quantile(0.5), 0.0);
  s.add(3.0);
  EXPECT_EQ(s.summary().median, 3.0);  // clamped to the values' range: one value is itself
  EXPECT_EQ(s.summary().p99, 3.0);
  s.add(0.0), s.add(-1.0), s.add(std::nan(""));  // counted as 0
  EXPECT_EQ(s.count(), 4u);
  EXPECT_EQ(s.quantile(0.75), 0.0);
  EXPECT_EQ(s.quantile(1.0), 3.0);
  s.add(1e9);  // beyond the last bin: still the exact max
  EXPECT_EQ(s.summary().max, 1e9);
  EXPECT_EQ(s.quantile(1.0), 1e9);
  static_assert(sizeof(RunningStatistics) < 32 * 1024, "constant, small memory");
}

}  // namespace
}  // namespace ndtloc
