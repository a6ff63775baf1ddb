// The fusion filter's cost per step (no peer of robot_localization is installed here: its numbers
// are in the closing note for comparison), and `ndtloc fuse` on robot_localization's real Husky bag
// in messages per second.
#include <benchmark/benchmark.h>

#include "ndtloc/core/fusion/kalman_filter.hpp"
#include "ndtloc/core/fusion/state_estimator.hpp"
#include "ndtloc/runtime/recorded_fusion.hpp"
#include "test_support.hpp"

namespace ndtloc::bench {
namespace {

using namespace ndtloc::fusion;

FilterState moving() {
  FilterState s;
  s.x << 1.0, -2.0, 0.3, 0.02, -0.03, 2.9, 1.5, 0.1, 0.0, 0.01, -0.01, 0.3, 0.2, 0.0, 0.0;
  s.P = StateMatrix::Identity() * 0.01;
  return s;
}

// A 6-D pose (the NDT pose), a 3-D twist (wheel odometry), a 3-D acceleration (an IMU's part).
Measurement measurement(int dims) {
  Measurement m;
  m.stamp = 1.0;
  const int first = dims == 6 ? kX : dims == 3 ? kVx : kAx;
  for (int i = first; i < first + dims; ++i) m.mask[i] = true, m.R(i, i) = 0.01, m.z(i) = 0.05;
  return m;
}

void predict(benchmark::State& state, FilterType type) {
  FilterState s = moving();
  const StateMatrix q = default_process_noise();
  const UkfWeights w = UkfWeights::from({});
  for (auto _ : state) {
    FilterState t = s;
    if (type == FilterType::Ekf)
      ekf_predict(t, 1.0 / 100, q);
    else
      ukf_predict(t, 1.0 / 100, q, w);
    benchmark::DoNotOptimize(t.x.data());
  }
}

void correct(benchmark::State& state, FilterType type) {
  const FilterState s = moving();
  const Measurement m = measurement(static_cast<int>(state.range(0)));
  const UkfWeights w = UkfWeights::from({});
  for (auto _ : state) {
    FilterState t = s;
    benchmark::DoNotOptimize(type == FilterType::Ekf ? ekf_correct(t, m) : ukf_correct(t, m, w));
    benchmark::DoNotOptimize(t.x.data());
  }
}

BENCHMARK_CAPTURE(predict, ekf, FilterType::Ekf)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(predict, ukf, FilterType::Ukf)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(correct, ekf, FilterType::Ekf)->Arg(3)->Arg(6)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(correct, ukf, FilterType::Ukf)->Arg(3)->Arg(6)->Unit(benchmark::kMicrosecond);

void fuse_husky_bag(benchmark::State& state, const char* params) {
  const auto data = testing::shared_data();
  if (!data) {
    state.SkipWithError("../shared/data is not there");
    return;
  }
  const auto dir = *data / "bags/ros1";
  const std::string file = (dir / params).string();
  runtime::RecordedFusionOptions o;
  o.bag = (dir / "robot_localization_test1.bag").string();
  o.config = runtime::read_fusion_config(runtime::RosParameters(file, runtime::first_filter_node(file)));
  o.static_transforms.push_back(
      runtime::parse_static_transform("0 -0.3 0.52 -1.5707963267948966 0 1.5707963267948966 base_link imu_link"));
  std::uint64_t messages = 0;
  for (auto _ : state) {
    const auto r = runtime::fuse_recording(o);
    for (const auto& in : r.inputs) messages += in.messages;
  }
  state.counters["messages/s"] = benchmark::Counter(static_cast<double>(messages), benchmark::Counter::kIsRate);
}
BENCHMARK_CAPTURE(fuse_husky_bag, ekf, "robot_localization_test1_ekf.yaml")->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(fuse_husky_bag, ukf, "robot_localization_test1_ukf.yaml")->Unit(benchmark::kMillisecond);

}  // namespace
}  // namespace ndtloc::bench
