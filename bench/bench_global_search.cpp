// Global localization: the global search's time against the map's size (the demo town, and towns 4
// and 16 times its area made of its copies - ambiguous by construction, so the search must refuse
// them, which it may only do after looking everywhere), and coarse-to-fine alignment against a
// single resolution on the real ndt-pair, both measured side by side in one run.
#include <benchmark/benchmark.h>

#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>

#include "bench_support.hpp"
#include "ndtloc/core/global_search.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/score_grid.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/sim/map_sampling.hpp"
#include "ndtloc/sim/static_scan.hpp"
#include "ndtloc/sim/world.hpp"

namespace ndtloc::bench {
namespace {

// The demo town tiled n x n (its 300 m square repeated), mapped at 0.3 m.
sim::World tiled_town(int n) {
  const sim::World one = sim::read_world(std::string(NDTLOC_SOURCE_DIR) + "/maps/demo/world.yaml");
  sim::World w = one;
  w.boxes.clear(), w.cylinders.clear(), w.crowns.clear();
  const Eigen::Vector2d size = one.ground.max - one.ground.min;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector2d shift(i * size.x(), j * size.y());
      for (sim::Box b : one.boxes) b.center += shift, w.boxes.push_back(b);
      for (sim::Cylinder c : one.cylinders) c.center += shift, w.cylinders.push_back(c);
      for (sim::Crown c : one.crowns) c.center += shift, w.crowns.push_back(c);
    }
  w.ground.max = one.ground.min + n * size;
  return w;
}

struct Town {
  NdtPyramid maps;
  ScoreGrid grid;
  std::vector<Eigen::Vector3f> scan;  // at (-30, 40) in the first copy, facing north-east
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  std::size_t map_points = 0;
};

const Town& town(int n) {
  static std::map<int, std::unique_ptr<Town>> towns;
  auto& t = towns[n];
  if (t) return *t;
  t = std::make_unique<Town>();
  const sim::World world = tiled_town(n);
  const std::vector<Eigen::Vector3f> points = finite_points(sim::sample_map(world, 0.3, 1));
  t->map_points = points.size();
  t->maps = NdtPyramid::build(points, std::vector<double>{4, 2, 1});
  t->grid = ScoreGrid::build(t->maps.finest());
  const sim::RayCaster caster(world);
  t->truth = Eigen::Isometry3d(Eigen::Translation3d(-30, 40, world.ground.height(-30, 40)) *
                               Eigen::AngleAxisd(0.8, Eigen::Vector3d::UnitZ()));
  sim::StaticScanOptions so;
  so.base_from_sensor.translation() = Eigen::Vector3d(0, 0, 1.9);
  VoxelGridOptions f;
  f.leaf = Eigen::Vector3d::Constant(1.0);
  t->scan = voxel_grid(sim::static_scan(caster, t->truth, so), f);
  return *t;
}

void global_search_town(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const Town& t = town(n);
  const NdtRegistration ndt;
  GlobalSearchResult r;
  for (auto _ : state) r = global_search(t.grid, t.maps, ndt, t.scan, {});
  state.counters["map_km2"] = n * n * 0.09;
  state.counters["map_points"] = static_cast<double>(t.map_points);
  state.counters["grid_mb"] = static_cast<double>(t.grid.memory_bytes()) / 1e6;
  state.counters["evaluated"] = static_cast<double>(r.evaluated);
  state.counters["accepted"] = r.accepted;
  state.counters["ambiguity"] = r.ambiguity;
  state.counters["best_error_m"] =
      r.hypotheses.empty() ? -1 : (r.hypotheses[0].pose.translation() - t.truth.translation()).norm();
}
BENCHMARK(global_search_town)->Arg(1)->Arg(2)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

// The same query within a 10 m disk (a GNSS fix): the grid's work shrinks to the disk.
void global_search_town_disk(benchmark::State& state) {
  const Town& t = town(static_cast<int>(state.range(0)));
  const NdtRegistration ndt;
  GlobalSearchPrior disk;
  disk.center = t.truth.translation().head<2>() + Eigen::Vector2d(4, -3);
  disk.radius = 10;
  GlobalSearchResult r;
  for (auto _ : state) r = global_search(t.grid, t.maps, ndt, t.scan, disk);
  state.counters["evaluated"] = static_cast<double>(r.evaluated);
  state.counters["accepted"] = r.accepted;
}
BENCHMARK(global_search_town_disk)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(3);

// Coarse to fine (4, 2, 1 m) against the 1 m level alone on the ndt-pair from the peers' identity
// guess, alternated in one loop so that both see the same machine: the ratio is the result.
const int kPyramidBench = [] {
  static const NdtPair* const pair = ndt_pair();
  if (pair == nullptr) return 0;
  benchmark::RegisterBenchmark("align_coarse_to_fine/ndt_pair/4,2,1_vs_1/ndtloc", [](benchmark::State& s) {
    static const NdtPyramid pyramid = NdtPyramid::build(pair->target, std::vector<double>{4, 2, 1});
    static const NdtPyramid single = NdtPyramid::of(pyramid.finest());
    const NdtRegistration ndt;
    double multi_ms = 0, single_ms = 0;
    NdtResult m, o;
    for (auto _ : s) {
      m = align_coarse_to_fine(ndt, pyramid, pair->source, Eigen::Isometry3d::Identity());
      o = align_coarse_to_fine(ndt, single, pair->source, Eigen::Isometry3d::Identity());
      multi_ms += m.time_ms, single_ms += o.time_ms;
    }
    s.counters["coarse_to_fine_ms"] = multi_ms / static_cast<double>(s.iterations());
    s.counters["single_ms"] = single_ms / static_cast<double>(s.iterations());
    s.counters["time_ratio"] = multi_ms / single_ms;
    s.counters["error_m"] = (m.pose.translation() - pair->reference.translation()).norm();
    s.counters["single_error_m"] = (o.pose.translation() - pair->reference.translation()).norm();
    s.counters["iterations"] = m.iterations;
  })->Unit(benchmark::kMillisecond)->UseRealTime();
  return 0;
}();

}  // namespace
}  // namespace ndtloc::bench
