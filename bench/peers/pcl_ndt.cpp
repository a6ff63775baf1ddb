// Peers: pcl::VoxelGrid and pcl::NormalDistributionsTransform on the same data and settings as
// bench_ndt.cpp, in the same run.
#include <benchmark/benchmark.h>

#include <pcl/filters/voxel_grid.h>
#include <pcl/point_types.h>
#include <pcl/registration/ndt.h>

#include "bench_support.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "test_support.hpp"

namespace ndtloc::bench {
namespace {

pcl::PointCloud<pcl::PointXYZI>::Ptr to_pcl_xyzi(const PointCloud& cloud) {
  pcl::PointCloud<pcl::PointXYZI>::Ptr out(new pcl::PointCloud<pcl::PointXYZI>);
  const auto x = cloud.column<float>("x"), y = cloud.column<float>("y"), z = cloud.column<float>("z");
  const auto in = cloud.column<float>("intensity");
  out->resize(cloud.size());
  for (std::size_t i = 0; i < cloud.size(); ++i) {
    auto& p = (*out)[i];
    p.x = x[i], p.y = y[i], p.z = z[i], p.intensity = in.empty() ? 0.f : in[i];
  }
  return out;
}

pcl::PointCloud<pcl::PointXYZ>::Ptr to_pcl_xyz(const std::vector<Eigen::Vector3f>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr out(new pcl::PointCloud<pcl::PointXYZ>);
  out->resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) (*out)[i].getVector3fMap() = points[i];
  return out;
}

void pcl_voxel_grid(benchmark::State& s, const pcl::PointCloud<pcl::PointXYZI>::Ptr& cloud) {
  pcl::VoxelGrid<pcl::PointXYZI> grid;
  grid.setLeafSize(0.1f, 0.1f, 0.1f);
  grid.setInputCloud(cloud);
  std::size_t out = 0;
  for (auto _ : s) {
    pcl::PointCloud<pcl::PointXYZI> filtered;
    grid.filter(filtered);
    out = filtered.size();
  }
  s.counters["output_points"] = static_cast<double>(out);
}

// PCL 1.13 compares trans_epsilon with the squared step (ndt-peers.md): 1e-4 is our 0.01.
void configure(pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ>& ndt) {
  ndt.setResolution(1.0f);
  ndt.setStepSize(0.1);
  ndt.setTransformationEpsilon(1e-4);
  ndt.setMaximumIterations(35);
  ndt.setOulierRatio(0.55);  // sic, PCL 1.13 spelling
}

}  // namespace

void register_pcl_ndt_benchmarks() {
  benchmark::RegisterBenchmark("voxel_grid/generated_124k/pcl", [](benchmark::State& s) {
    pcl_voxel_grid(s, to_pcl_xyzi(testing::make_xyzi_cloud(124000, 3)));
  })->Unit(benchmark::kMillisecond)->UseRealTime();

  const NdtPair* pair = ndt_pair();
  if (pair == nullptr) return;
  benchmark::RegisterBenchmark("voxel_grid/ndt_pair_target/pcl", [pair](benchmark::State& s) {
    pcl_voxel_grid(s, to_pcl_xyzi(pair->target_cloud));
  })->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("ndt_map_build/ndt_pair_target/pcl", [pair](benchmark::State& s) {
    const auto target = to_pcl_xyz(pair->target);
    for (auto _ : s) {
      pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
      configure(ndt);
      ndt.setInputTarget(target);  // builds PCL's voxel grid and kd-tree
      benchmark::DoNotOptimize(&ndt);
    }
  })->Unit(benchmark::kMillisecond)->UseRealTime();
  benchmark::RegisterBenchmark("align/ndt_pair/pcl", [pair](benchmark::State& s) {
    const auto target = to_pcl_xyz(pair->target), source = to_pcl_xyz(pair->source);
    pcl::NormalDistributionsTransform<pcl::PointXYZ, pcl::PointXYZ> ndt;
    configure(ndt);
    ndt.setInputTarget(target);
    Eigen::Matrix4f result = Eigen::Matrix4f::Identity();
    for (auto _ : s) {
      ndt.setInputSource(source);
      pcl::PointCloud<pcl::PointXYZ> aligned;
      ndt.align(aligned, Eigen::Matrix4f::Identity());
      result = ndt.getFinalTransformation();
    }
    s.counters["iterations"] = ndt.getFinalNumIteration();
    s.counters["error_m"] = (result.block<3, 1>(0, 3).cast<double>() - pair->reference.translation()).norm();
  })->Unit(benchmark::kMillisecond)->UseRealTime();
}

}  // namespace ndtloc::bench
