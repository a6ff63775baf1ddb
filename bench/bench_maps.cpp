// Large maps: compiling a map per tile (points/s), reading a compiled tile (from the page cache and
// after the file's pages were dropped), and a compiled 10 M-point map loaded against the same map
// fitted from its PCD (the daemon's start with a PCD). All in one run, side by side.
#include <benchmark/benchmark.h>

#include <fcntl.h>
#include <unistd.h>

#include <filesystem>

#include "bench_support.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/compiled_map.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/pcd.hpp"

namespace ndtloc::bench {
namespace {

io::CompiledMapSettings one_metre() {
  io::CompiledMapSettings s;
  s.tile_x = s.tile_y = 20;
  s.resolutions = {1.0};
  return s;
}

// The 10 M-point map (200 m x 200 m x 22 m of uniform points), compiled once.
const std::string& compiled_10m() {
  static const std::string path = [] {
    const std::string p = (scratch_dir() / "xyzi_10M.ndt").string();
    if (!std::filesystem::exists(p)) io::compile_map(generated_pcd(10000000, io::PcdData::Binary), one_metre(), p);
    return p;
  }();
  return path;
}

void compile(benchmark::State& state) {
  const std::string& pcd = generated_pcd(10000000, io::PcdData::Binary);
  const std::string out = (scratch_dir() / "compile_bench.ndt").string();
  std::uint64_t points = 0;
  for (auto _ : state) points = io::compile_map(pcd, one_metre(), out);
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * points));
}

// The daemon's start: the PCD read and fitted, or the compiled map read and indexed.
void start_from_pcd(benchmark::State& state) {
  const std::string& pcd = generated_pcd(10000000, io::PcdData::Binary);
  for (auto _ : state) {
    const NdtMap map = NdtMap::build(finite_points(io::read_map_cloud(pcd)));
    benchmark::DoNotOptimize(map.size());
  }
}
void start_from_compiled(benchmark::State& state) {
  const std::string& ndt = compiled_10m();
  for (auto _ : state) {
    const std::vector<NdtMap> maps = io::read_compiled_levels(io::CompiledMap(ndt));
    benchmark::DoNotOptimize(maps.back().size());
  }
}

// One 20 m tile's voxels, decoded and checked; `cold`: the file's pages dropped first.
void tile_read(benchmark::State& state, bool cold) {
  const io::CompiledMap map(compiled_10m());
  std::vector<std::vector<NdtVoxelRecord>> levels;
  std::size_t i = 0, voxels = 0;
  for (auto _ : state) {
    if (cold) {
      state.PauseTiming();
      map.release(i);  // unmapped from this process first, or the page cache keeps them for it
      const int fd = ::open(map.path().c_str(), O_RDONLY);
      ::posix_fadvise(fd, 0, 0, POSIX_FADV_DONTNEED);
      ::close(fd);
      state.ResumeTiming();
    }
    levels.assign(1, {});
    map.append(i, levels);
    voxels += levels[0].size();
    i = (i + 1) % map.tiles().size();
  }
  state.counters["voxels_per_tile"] = static_cast<double>(voxels) / static_cast<double>(state.iterations());
}

const int registered = [] {
  benchmark::RegisterBenchmark("map_compile/10M/ndtloc", compile)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
  benchmark::RegisterBenchmark("map_start/10M/pcd_fit", start_from_pcd)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
  benchmark::RegisterBenchmark("map_start/10M/compiled", start_from_compiled)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);
  benchmark::RegisterBenchmark("tile_read/page_cache", [](benchmark::State& s) { tile_read(s, false); })->Unit(benchmark::kMicrosecond);
  benchmark::RegisterBenchmark("tile_read/dropped", [](benchmark::State& s) { tile_read(s, true); })->Unit(benchmark::kMicrosecond);
  return 0;
}();

}  // namespace
}  // namespace ndtloc::bench
