// The NDT engine: voxel-grid downsampling, map build and alignment, on the real ndt-pair (when
// ../shared/data is there) and on generated clouds of 1k to 100k points, so cost against points shows.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <random>

#include <tbb/task_arena.h>

#include "bench_support.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/ndt_score.hpp"
#include "ndtloc/core/simd.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "test_support.hpp"

namespace ndtloc::bench {
namespace {

void report_alignment(benchmark::State& state, const NdtResult& r, std::size_t points) {
  state.counters["iterations"] = r.iterations;
  state.counters["points"] = static_cast<double>(points);
  // Wall time of the last run per point and Newton iteration (line-search trials included), nanoseconds.
  state.counters["ns_per_point_iteration"] =
      r.time_ms * 1e6 / (static_cast<double>(std::max<std::size_t>(points, 1)) * std::max(1, r.iterations));
}

void align_bench(benchmark::State& state, const NdtMap& map, const std::vector<Eigen::Vector3f>& source,
                 const Eigen::Isometry3d& guess, const NdtOptions& o, const Eigen::Isometry3d* reference) {
  const NdtRegistration ndt(o);
  NdtResult r;
  for (auto _ : state) {
    r = ndt.align(map, source, guess);
    benchmark::DoNotOptimize(r.pose);
  }
  report_alignment(state, r, source.size());
  if (reference) state.counters["error_m"] = (r.pose.translation() - reference->translation()).norm();
}

// The town block as a map, and scans of it: n points near (4, -6), seen 0.3 m and 2 degrees off.
struct Town {
  NdtMap map;
  std::vector<Eigen::Vector3f> all;
  Eigen::Isometry3d truth = Eigen::Isometry3d::Identity();
  Eigen::Isometry3d guess = Eigen::Isometry3d::Identity();  // 0.3 m and 2 degrees off the truth
  std::vector<Eigen::Vector3f> scan(std::size_t n) const {
    std::vector<Eigen::Vector3f> near;
    for (const auto& p : all)
      if ((p.head<2>() - Eigen::Vector2f(4, -6)).norm() < 40) near.push_back(p);
    std::mt19937 rng(7);
    std::shuffle(near.begin(), near.end(), rng);
    near.resize(std::min(n, near.size()));
    const Eigen::Isometry3d inv = truth.inverse();
    for (auto& p : near) p = (inv * p.cast<double>()).cast<float>();
    return near;
  }
};

const Town& town() {
  static const Town t = [] {
    Town town;
    town.all = finite_points(testing::make_town_block_cloud());
    town.map = NdtMap::build(town.all);
    Vector6d p;
    p << 4, -6, 0, 0, 0, 0.5;
    town.truth = pose_from_vector(p);
    p << 4.3, -5.8, 0.05, 0.01, -0.01, 0.5 + 0.035;
    town.guess = pose_from_vector(p);
    return town;
  }();
  return t;
}

// One case for the kernel benchmarks, fetched when a benchmark runs (not at registration).
struct KernelCase {
  const NdtMap& map;
  const std::vector<Eigen::Vector3f>& source;
  Eigen::Isometry3d guess, reference;
};

// The score kernel per instruction set this CPU has, side by side in one run, on `data`: the whole
// alignment at 2 threads from the guess (ns_per_point_iteration), and one Hessian evaluation at the
// reference on one thread (ns_per_point, and rel_diff: the largest difference from the baseline copy
// over score, gradient and Hessian, relative to each quantity's largest entry).
void register_kernel_benchmarks(const std::string& data, KernelCase (*get)()) {
  for (Simd simd : {Simd::Baseline, Simd::Avx2, Simd::Avx512}) {
    if (resolve_simd(simd) != simd) continue;
    const std::string prefix = "ndt_kernel/" + data + "/", level(to_string(simd));
    benchmark::RegisterBenchmark((prefix + "align_2threads/" + level + "/ndtloc").c_str(), [get, simd](benchmark::State& s) {
      const KernelCase c = get();
      NdtOptions o;
      o.threads = 2;
      o.simd = simd;
      align_bench(s, c.map, c.source, c.guess, o, &c.reference);
    })->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark((prefix + "hessian_1thread/" + level + "/ndtloc").c_str(), [get, simd](benchmark::State& s) {
      const KernelCase c = get();
      const NdtConstants k = ndt_constants(c.map.resolution(), NdtOptions{}.outlier_ratio);
      const Vector6d at = vector_from_pose(c.reference);
      tbb::task_arena one(1);
      const auto eval = [&](Simd level) {
        NdtEvaluation ev;
        one.execute([&] { ev = evaluate_ndt(c.map, c.source, at, NeighbourSearch::Direct7, k, NdtTerms::Hessian, level); });
        return ev;
      };
      NdtEvaluation ev;
      for (auto _ : s) ev = eval(simd);
      const NdtEvaluation base = eval(Simd::Baseline);
      s.counters["ns_per_point"] = benchmark::Counter(static_cast<double>(c.source.size()),
                                                      benchmark::Counter::kIsIterationInvariantRate | benchmark::Counter::kInvert);
      s.counters["rel_diff"] =
          std::max({std::abs(ev.score - base.score) / std::abs(base.score),
                    (ev.gradient - base.gradient).cwiseAbs().maxCoeff() / base.gradient.cwiseAbs().maxCoeff(),
                    (ev.hessian - base.hessian).cwiseAbs().maxCoeff() / base.hessian.cwiseAbs().maxCoeff()});
    })->Unit(benchmark::kMicrosecond)->UseRealTime();
  }
}

// The demo block with a 10k-point scan, as align/town/10k: always there.
KernelCase town_case() {
  static const std::vector<Eigen::Vector3f> scan = town().scan(10000);
  return {town().map, scan, town().guess, town().truth};
}

const int registered = [] {
  for (std::size_t n : {std::size_t{1000}, std::size_t{10000}, std::size_t{100000}}) {
    benchmark::RegisterBenchmark(("align/town/" + count_label(n) + "/direct7/ndtloc").c_str(), [n](benchmark::State& s) {
      const Town& t = town();
      align_bench(s, t.map, t.scan(n), t.guess, NdtOptions{}, &t.truth);
    })->Unit(benchmark::kMillisecond)->UseRealTime();
  }
  register_kernel_benchmarks("town_10k", &town_case);  // the real pair's below, with ../shared/data
  benchmark::RegisterBenchmark("voxel_grid/generated_124k/ndtloc", [](benchmark::State& s) {
    const PointCloud cloud = testing::make_xyzi_cloud(124000, 3);
    VoxelGridOptions o;
    o.leaf = Eigen::Vector3d::Constant(0.1);
    VoxelGrid grid(o);
    for (auto _ : s) benchmark::DoNotOptimize(grid.filter(cloud).size());
    s.SetItemsProcessed(static_cast<std::int64_t>(s.iterations() * cloud.size()));
  })->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("ndt_map_build/generated_10M/ndtloc", [](benchmark::State& s) {
    const auto points = finite_points(testing::make_xyzi_cloud(10000000, 4));
    std::size_t voxels = 0;
    for (auto _ : s) voxels = NdtMap::build(points).size();
    s.counters["voxels"] = static_cast<double>(voxels);
    s.SetItemsProcessed(static_cast<std::int64_t>(s.iterations() * points.size()));
  })->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(2);

  static const NdtPair* const pair_ptr = ndt_pair();
  if (pair_ptr == nullptr) return 0;
  benchmark::RegisterBenchmark("voxel_grid/ndt_pair_target/ndtloc", [](benchmark::State& s) {
    VoxelGridOptions o;
    o.leaf = Eigen::Vector3d::Constant(0.1);
    std::size_t out = 0;
    VoxelGrid grid(o);  // reused, as a scan-after-scan filter would be
    for (auto _ : s) out = grid.filter(pair_ptr->target_cloud).size();
    s.counters["output_points"] = static_cast<double>(out);
  })->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("ndt_map_build/ndt_pair_target/ndtloc", [](benchmark::State& s) {
    for (auto _ : s) benchmark::DoNotOptimize(NdtMap::build(pair_ptr->target).size());
  })->Unit(benchmark::kMillisecond)->UseRealTime();

  static const NdtMap map = NdtMap::build(pair_ptr->target);
  // The peers' published setting: both clouds at a 0.1 m leaf, resolution 1.0, identity guess.
  benchmark::RegisterBenchmark("align/ndt_pair/ndtloc", [](benchmark::State& s) {
    align_bench(s, map, pair_ptr->source, Eigen::Isometry3d::Identity(), NdtOptions{}, &pair_ptr->reference);
  })->Unit(benchmark::kMillisecond)->UseRealTime();
  const std::pair<const char*, NeighbourSearch> modes[] = {{"direct1", NeighbourSearch::Direct1},
                                                           {"direct27", NeighbourSearch::Direct27},
                                                           {"radius", NeighbourSearch::Radius}};
  for (const auto& [name, search] : modes) {
    const NeighbourSearch mode = search;
    benchmark::RegisterBenchmark((std::string("align_modes/ndt_pair/") + name + "/ndtloc").c_str(),
                                 [mode](benchmark::State& s) {
                                   NdtOptions o;
                                   o.search = mode;
                                   align_bench(s, map, pair_ptr->source, Eigen::Isometry3d::Identity(), o, &pair_ptr->reference);
                                 })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  benchmark::RegisterBenchmark("align_modes/ndt_pair/direct7_1thread/ndtloc", [](benchmark::State& s) {
    NdtOptions o;
    o.threads = 1;
    align_bench(s, map, pair_ptr->source, Eigen::Isometry3d::Identity(), o, &pair_ptr->reference);
  })->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("align_modes/ndt_pair/direct7_planar/ndtloc", [](benchmark::State& s) {
    NdtOptions o;
    o.planar = true;
    align_bench(s, map, pair_ptr->source, Eigen::Isometry3d::Identity(), o, &pair_ptr->reference);
  })->Unit(benchmark::kMillisecond)->UseRealTime();
  register_kernel_benchmarks("ndt_pair", +[]() -> KernelCase {
    return {map, pair_ptr->source, Eigen::Isometry3d::Identity(), pair_ptr->reference};
  });
  return 0;
}();

}  // namespace
}  // namespace ndtloc::bench
