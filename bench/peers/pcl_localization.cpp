// Peer: pcl::NormalDistributionsTransform redoing the daemon's per-scan matches (bench_localization.cpp's
// match/<sensor>/ndtloc) on the same scans, predictions, map and settings, in the same run.
#include <benchmark/benchmark.h>

#include <chrono>

#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>

#include "bench_support.hpp"

namespace ndtloc::bench {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl(const std::vector<Eigen::Vector3f>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) (*out)[i].getVector3fMap() = points[i];
  return out;
}

void pcl_match(benchmark::State& state, const std::string& sensor) {
  const MatchSet& set = match_set(sensor);
  if (set.scans.empty()) return state.SkipWithError("no matches to redo");
  pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
  ndt.setResolution(static_cast<float>(set.resolution));
  ndt.setStepSize(0.1);
  ndt.setTransformationEpsilon(1e-4);  // PCL 1.13 compares it with the squared step: our 0.01
  ndt.setMaximumIterations(set.max_iterations);
  ndt.setOulierRatio(0.55);  // sic
  ndt.setInputTarget(to_pcl(set.map_points));  // its voxel grid and kd-tree, once
  std::vector<pcl::PointCloud<pcl::PointXYZ>::Ptr> scans;
  for (const auto& s : set.scans) scans.push_back(to_pcl(s));
  double worst = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    worst = 0;
    for (std::size_t i = 0; i < scans.size(); ++i) {
      ndt.setInputSource(scans[i]);
      pcl::PointCloud<pcl::PointXYZ> aligned;
      ndt.align(aligned, set.predictions[i].matrix().cast<float>());
      const Eigen::Vector3d t = ndt.getFinalTransformation().block<3, 1>(0, 3).cast<double>();
      worst = std::max(worst, (t - set.poses[i].translation()).norm());
    }
  }
  state.counters["scans"] = static_cast<double>(scans.size());
  state.counters["ms_per_scan"] = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count() /
                                  static_cast<double>(state.iterations() * scans.size());
  state.counters["off_daemon_m"] = worst;  // how far PCL's poses end from ours
}

}  // namespace

void register_pcl_localization_benchmarks() {
  for (const std::string sensor : {"vlp16", "vlp32c", "os1-128"})
    benchmark::RegisterBenchmark(("match/" + sensor + "/pcl").c_str(), [sensor](benchmark::State& s) { pcl_match(s, sensor); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
}

}  // namespace ndtloc::bench
