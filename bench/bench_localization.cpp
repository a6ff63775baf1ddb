// Localization end to end on this machine, per sensor class (VLP-16, VLP-32C, OS1-128), on a 10 s
// drive of the demo town simulated at the start of the run:
//   localize/<sensor>/max_rate/ndtloc   the daemon replaying as fast as possible (no DDS): the maximum
//                                       sustained scan rate (scans_per_s) and x_real_time (target >= 10)
//   localize/<sensor>/real_time/ndtloc  the daemon at real time, publishing over DDS (ROS_DOMAIN_ID):
//                                       latency from a scan's last packet to its pose being published,
//                                       latency_median_ms / _p99_ms / _max_ms (target p99 <= 20 ms on a
//                                       VLP-32C), p99_over_median and max_over_median (target 1.5 and
//                                       3), dropped and late scans
//   match/<sensor>/ndtloc               the per-scan NDT match alone, redone on the daemon's scans from
//                                       its predictions (2 threads, as the daemon); .../ndtloc_1thread
//                                       and, with the peers, .../pcl (pcl::NormalDistributionsTransform,
//                                       single-threaded) on the same scans, map and settings
#include <benchmark/benchmark.h>

#include <algorithm>
#include <atomic>
#include <chrono>

#include "bench_support.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/runtime/daemon.hpp"
#include "ndtloc/runtime/run_config.hpp"

namespace ndtloc::bench {
namespace {

constexpr const char* kSensors[] = {"vlp16", "vlp32c", "os1-128"};

void localize(benchmark::State& state, const std::string& sensor, bool real_time) {
  const DemoDrive& drive = demo_drive(sensor);
  if (drive.config.empty()) return state.SkipWithError("the demo drive could not be simulated");
  runtime::RunConfig config = runtime::read_run_config(drive.config);
  if (real_time) config.speed = 1.0, config.dds = true, config.node_name = "ndtloc_bench";
  runtime::DaemonSummary summary;
  for (auto _ : state) {
    runtime::Daemon daemon(config);
    const std::atomic<bool> never{false};
    summary = daemon.run(never);
  }
  state.counters["scans"] = static_cast<double>(summary.processed);
  state.counters["tracking"] = static_cast<double>(summary.good);
  state.counters["dropped"] = static_cast<double>(summary.dropped);
  if (real_time) {
    state.counters["latency_median_ms"] = summary.latency_ms.median;
    state.counters["latency_p99_ms"] = summary.latency_ms.p99;
    state.counters["latency_max_ms"] = summary.latency_ms.max;
    state.counters["late"] = static_cast<double>(summary.late);
    // The tail's shape (issue 14's target: p99 <= 1.5x and max <= 3x the median).
    const double median = std::max(summary.latency_ms.median, 1e-9);
    state.counters["p99_over_median"] = summary.latency_ms.p99 / median;
    state.counters["max_over_median"] = summary.latency_ms.max / median;
  } else {
    state.counters["scans_per_s"] = static_cast<double>(summary.processed) / summary.wall_s;
    state.counters["x_real_time"] = summary.data_s / summary.wall_s;
  }
}

void match(benchmark::State& state, const std::string& sensor, int threads) {
  const MatchSet& set = match_set(sensor);
  if (set.scans.empty()) return state.SkipWithError("no matches to redo (the demo drive could not be localized)");
  NdtOptions o;
  o.threads = threads;
  o.max_iterations = set.max_iterations;
  const NdtRegistration ndt(o);
  double worst = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    worst = 0;
    for (std::size_t i = 0; i < set.scans.size(); ++i) {
      const NdtResult r = ndt.align(set.map, set.scans[i], set.predictions[i]);
      worst = std::max(worst, (r.pose.translation() - set.poses[i].translation()).norm());
    }
  }
  state.counters["scans"] = static_cast<double>(set.scans.size());
  state.counters["ms_per_scan"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
                                  static_cast<double>(state.iterations() * set.scans.size());
  state.counters["off_daemon_m"] = worst;  // 0 with the daemon's own settings
}

const int registered = [] {
  for (const char* sensor : kSensors) {
    const std::string s = sensor;
    benchmark::RegisterBenchmark(("localize/" + s + "/max_rate/ndtloc").c_str(),
                                 [s](benchmark::State& st) { localize(st, s, false); })
        ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
    benchmark::RegisterBenchmark(("localize/" + s + "/real_time/ndtloc").c_str(),
                                 [s](benchmark::State& st) { localize(st, s, true); })
        ->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);
    benchmark::RegisterBenchmark(("match/" + s + "/ndtloc").c_str(), [s](benchmark::State& st) { match(st, s, 2); })
        ->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("match/" + s + "/ndtloc_1thread").c_str(),
                                 [s](benchmark::State& st) { match(st, s, 1); })
        ->Unit(benchmark::kMillisecond)->UseRealTime();
  }
  return 0;
}();

}  // namespace
}  // namespace ndtloc::bench
