// The 2-D NDT (Biber and Straßer) against the 3-D engine's planar mode (x, y, yaw over 3-D voxels) on
// the same planar scans: the indoor world's scans from four poses, matched 0.3 m and 5 degrees off,
// coarse to fine over 4, 2, 1 and 0.5 m (as a failed match and a search are; tracking matches at the
// finest alone). The 2-D map is the world's occupancy footprint at the scanner's height (one grid of
// cells, or Biber and Straßer's four); the 3-D map the world's sampled surfaces, the scan's points at
// the scanner's height. Compare the two in one run (this VM's speed varies from day to day and drifts
// within a run).
#include <benchmark/benchmark.h>

#include <algorithm>
#include <string>
#include <vector>

#include "ndtloc/core/laser_scan.hpp"
#include "ndtloc/core/ndt_2d.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/occupancy_grid.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/sim/map_sampling.hpp"
#include "ndtloc/sim/planar_lidar.hpp"
#include "ndtloc/sim/world.hpp"

namespace ndtloc::bench {
namespace {

constexpr double kHeight = 0.3;  // the scanner above the floor

Eigen::Isometry3d planar(double x, double y, double yaw, double z = 0) {
  Vector6d p = Vector6d::Zero();
  p << x, y, z, 0, 0, yaw;
  return pose_from_vector(p);
}

constexpr double kLevels[] = {4, 2, 1, 0.5};

struct Indoor {
  NdtPyramid2d cells, overlapping;
  NdtPyramid voxels;
  std::vector<Eigen::Isometry3d> truths, guesses;
  std::vector<std::vector<Eigen::Vector2f>> scans2d;
  std::vector<std::vector<Eigen::Vector3f>> scans3d;
};

const Indoor& indoor() {
  static const Indoor in = [] {
    Indoor s;
    const sim::World world = sim::read_world(std::string(NDTLOC_SOURCE_DIR) + "/maps/indoor/world.yaml");
    const std::vector<Eigen::Vector2f> surface = occupied_surface_points(sim::world_footprint(world, kHeight, 0.05));
    NdtMap2dOptions one;
    one.overlapping = false;
    s.cells = NdtPyramid2d::build(surface, kLevels, one);
    s.overlapping = NdtPyramid2d::build(surface, kLevels, {});
    NdtMapOptions vo;
    vo.kdtree = false;
    s.voxels = NdtPyramid::build(finite_points(sim::sample_map(world, 0.05, 1)), kLevels, vo);
    const sim::RayCaster caster(world, false);
    sim::PlanarLidarOptions lidar;
    lidar.fov_deg = 270;
    lidar.beams = 1081;
    for (const auto& t : {planar(4, 5, 0.3), planar(14, 9.5, -2.0), planar(15, 3, 1.2), planar(2, 9, -0.6)}) {
      const Eigen::Isometry3d sensor = t * planar(0, 0, 0, kHeight);
      std::vector<Eigen::Vector2f> points;
      laser_scan_points(sim::planar_scan(caster, sensor, sensor, 0, 0, lidar), points);
      std::vector<Eigen::Vector3f> points3d;
      for (const auto& p : points) points3d.emplace_back(p.x(), p.y(), static_cast<float>(kHeight));
      const Vector6d v = vector_from_pose(t);
      s.truths.push_back(t);
      s.guesses.push_back(planar(v[0] + 0.3, v[1] - 0.2, v[5] + 5 * M_PI / 180));
      s.scans2d.push_back(std::move(points));
      s.scans3d.push_back(std::move(points3d));
    }
    return s;
  }();
  return in;
}

void report(benchmark::State& state, const std::vector<NdtResult>& results, const Indoor& s, std::size_t points) {
  double time_ms = 0, error = 0;
  int iterations = 0;
  for (std::size_t i = 0; i < results.size(); ++i) {
    time_ms += results[i].time_ms;
    iterations += results[i].iterations;
    error = std::max(error, (results[i].pose.translation() - s.truths[i].translation()).head<2>().norm());
  }
  state.counters["iterations"] = static_cast<double>(iterations) / static_cast<double>(results.size());
  state.counters["points"] = static_cast<double>(points) / static_cast<double>(results.size());
  // Wall time per point and Newton iteration (line-search trials included), nanoseconds.
  state.counters["ns_per_point_iteration"] = time_ms * 1e6 / (static_cast<double>(points) / static_cast<double>(results.size()) *
                                                              std::max(1, iterations));
  state.counters["max_error_m"] = error;
}

void BM_Align2d(benchmark::State& state, bool overlapping) {
  const Indoor& s = indoor();
  NdtOptions o;
  o.threads = static_cast<int>(state.range(0));
  const NdtRegistration2d ndt(o);
  std::vector<NdtResult> results(s.scans2d.size());
  std::size_t points = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < s.scans2d.size(); ++i) {
      results[i] = align_coarse_to_fine(ndt, overlapping ? s.overlapping : s.cells, s.scans2d[i], s.guesses[i]);
      benchmark::DoNotOptimize(results[i].pose);
    }
  }
  for (const auto& scan : s.scans2d) points += scan.size();
  report(state, results, s, points);
}

void BM_AlignPlanar3d(benchmark::State& state) {
  const Indoor& s = indoor();
  NdtOptions o;
  o.planar = true;
  o.threads = static_cast<int>(state.range(0));
  const NdtRegistration ndt(o);
  std::vector<NdtResult> results(s.scans3d.size());
  std::size_t points = 0;
  for (auto _ : state) {
    for (std::size_t i = 0; i < s.scans3d.size(); ++i) {
      // The 3-D pose has the scanner's height in the scan; base_link stays on the floor.
      results[i] = align_coarse_to_fine(ndt, s.voxels, s.scans3d[i], s.guesses[i]);
      benchmark::DoNotOptimize(results[i].pose);
    }
  }
  for (const auto& scan : s.scans3d) points += scan.size();
  report(state, results, s, points);
}

BENCHMARK_CAPTURE(BM_Align2d, ndt2d_cells, false)->Name("align2d/indoor/ndt2d")->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_Align2d, ndt2d_overlapping, true)->Name("align2d/indoor/ndt2d_overlapping")->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_AlignPlanar3d)->Name("align2d/indoor/ndt3d_planar")->Arg(1)->Arg(2)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace ndtloc::bench
