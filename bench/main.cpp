// ndtloc_bench: the microbenchmark suite. Google Benchmark's flags apply (--benchmark_filter,
// --benchmark_format=json, --benchmark_out=...). Benchmarks named ".../ndtloc" and ".../<peer>" with the
// same prefix are compared at the end: the ratio is the peer's time over ours (higher is better for us).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <cstring>
#include <map>
#include <string>
#include <vector>

#include "bench_support.hpp"

namespace {

// Forwards everything to the normal reporter and remembers each benchmark's time for the ratio table.
class RatioReporter : public benchmark::BenchmarkReporter {
 public:
  explicit RatioReporter(benchmark::BenchmarkReporter* inner) : inner_(inner) {}
  bool ReportContext(const Context& context) override { return inner_->ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs) {
      if (r.error_occurred || (r.run_type == Run::RT_Aggregate && r.aggregate_name != "median")) continue;
      std::string name = r.benchmark_name();
      for (const char* suffix : {"_median", "/real_time"})
        if (const auto cut = name.find(suffix); cut != std::string::npos) name.erase(cut, std::strlen(suffix));
      times_[name] = r.GetAdjustedRealTime() * multiplier(r.time_unit);
    }
    inner_->ReportRuns(runs);
  }
  void Finalize() override {
    inner_->Finalize();
    print_ratios();
  }

 private:
  static double multiplier(benchmark::TimeUnit u) {
    switch (u) {
      case benchmark::kNanosecond: return 1e-6;
      case benchmark::kMicrosecond: return 1e-3;
      case benchmark::kMillisecond: return 1.0;
      case benchmark::kSecond: return 1e3;
    }
    return 1.0;
  }
  void print_ratios() const {
    // Ratios go to stderr so that --benchmark_format=json keeps stdout a single JSON document.
    bool header = false;
    for (const auto& [name, ours] : times_) {
      const auto slash = name.rfind("/ndtloc");
      if (slash == std::string::npos || slash + 7 != name.size()) continue;
      const std::string prefix = name.substr(0, slash + 1);
      for (const auto& [other, theirs] : times_) {
        if (other.rfind(prefix, 0) != 0 || other == name || other.find('/', prefix.size()) != std::string::npos)
          continue;
        if (!header) {
          std::fprintf(stderr, "\n%-44s %12s %12s %8s\n", "peer comparison (same run)", "ndtloc ms", "peer ms", "ratio");
          header = true;
        }
        std::fprintf(stderr, "%-44s %12.3f %12.3f %7.2fx  (%s)\n", prefix.substr(0, prefix.size() - 1).c_str(), ours,
                     theirs, theirs / ours, other.substr(prefix.size()).c_str());
      }
    }
  }

  benchmark::BenchmarkReporter* inner_;
  std::map<std::string, double> times_;
};

}  // namespace

int main(int argc, char** argv) {
  bool json = false;
  for (int i = 1; i < argc; ++i) json = json || std::strcmp(argv[i], "--benchmark_format=json") == 0;
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
#ifdef NDTLOC_PEERS
  ndtloc::bench::register_peer_benchmarks();
#endif
  benchmark::ConsoleReporter console;
  benchmark::JSONReporter json_reporter;
  RatioReporter reporter(json ? static_cast<benchmark::BenchmarkReporter*>(&json_reporter) : &console);
  benchmark::RunSpecifiedBenchmarks(&reporter);
  benchmark::Shutdown();
  return 0;
}
