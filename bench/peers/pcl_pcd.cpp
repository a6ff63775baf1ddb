// Peer: pcl::io::loadPCDFile on the same files as bench_pcd.cpp, in the same run.
#include <benchmark/benchmark.h>

#include <filesystem>

#include <pcl/io/pcd_io.h>
#include <pcl/point_types.h>

#include "bench_support.hpp"
#include "test_support.hpp"

namespace ndtloc::bench {
namespace {

template <class Point> void pcl_load(benchmark::State& state, const std::string& path) {
  const auto bytes = std::filesystem::file_size(path);
  std::size_t points = 0;
  for (auto _ : state) {
    pcl::PointCloud<Point> cloud;
    if (pcl::io::loadPCDFile(path, cloud) != 0) {
      state.SkipWithError("pcl::io::loadPCDFile failed");
      return;
    }
    points = cloud.size();
    benchmark::DoNotOptimize(cloud.points.data());
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * bytes));
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * points));
}

}  // namespace

void register_pcl_pcd_benchmarks() {
  for (std::size_t n : {std::size_t{1000000}, std::size_t{10000000}}) {
    for (auto data : {io::PcdData::Binary, io::PcdData::BinaryCompressed, io::PcdData::Ascii}) {
      const std::string group = "pcd_load/" + std::string(io::to_string(data)) + "/" + count_label(n);
      benchmark::RegisterBenchmark((group + "/pcl").c_str(),
                                   [n, data](benchmark::State& s) { pcl_load<pcl::PointXYZI>(s, generated_pcd(n, data)); })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime();
    }
  }
  if (const auto data = testing::shared_data(); data && std::filesystem::exists(*data / "pcd/room/room_scan1.pcd")) {
    const std::string path = (*data / "pcd/room/room_scan1.pcd").string();
    benchmark::RegisterBenchmark("pcd_load/room_scan1/pcl",
                                 [path](benchmark::State& s) { pcl_load<pcl::PointXYZ>(s, path); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
}

void register_pcl_ndt_benchmarks();           // peers/pcl_ndt.cpp
void register_pcl_localization_benchmarks();  // peers/pcl_localization.cpp

void register_peer_benchmarks() {
  register_pcl_pcd_benchmarks();
  register_pcl_ndt_benchmarks();
  register_pcl_localization_benchmarks();
}

}  // namespace ndtloc::bench
