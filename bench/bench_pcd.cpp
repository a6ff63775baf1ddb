// PCD load throughput on generated x/y/z/intensity maps of 1M and 10M points, and on the real room scan.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "bench_support.hpp"
#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc::bench {
namespace {

void load(benchmark::State& state, const std::string& path, int threads) {
  const auto bytes = std::filesystem::file_size(path);
  std::size_t points = 0;
  for (auto _ : state) {
    const PointCloud cloud = io::read_pcd(path, {io::NonFinite::Keep, threads});
    points = cloud.size();
    benchmark::DoNotOptimize(cloud.column_bytes(0).data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * points));
}

const int registered = [] {
  for (std::size_t n : {std::size_t{1000000}, std::size_t{10000000}}) {
    for (auto data : {io::PcdData::Binary, io::PcdData::BinaryCompressed, io::PcdData::Ascii}) {
      const std::string group = "pcd_load/" + std::string(io::to_string(data)) + "/" + count_label(n);
      benchmark::RegisterBenchmark((group + "/ndtloc").c_str(),
                                   [n, data](benchmark::State& s) { load(s, generated_pcd(n, data), 0); })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
    // One thread, to show what the parallel ascii parse gains (not a peer: a name of its own).
    benchmark::RegisterBenchmark(("pcd_load_1thread/ascii/" + count_label(n) + "/ndtloc").c_str(),
                                 [n](benchmark::State& s) { load(s, generated_pcd(n, io::PcdData::Ascii), 1); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  if (const auto data = testing::shared_data(); data && std::filesystem::exists(*data / "pcd/room/room_scan1.pcd")) {
    const std::string path = (*data / "pcd/room/room_scan1.pcd").string();
    benchmark::RegisterBenchmark("pcd_load/room_scan1/ndtloc", [path](benchmark::State& s) { load(s, path, 0); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  return 0;
}();

}  // namespace
}  // namespace ndtloc::bench
