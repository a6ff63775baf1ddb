// Shared pieces of the benchmark suite: generated input files and peer registration.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ndtloc/io/pcd.hpp"

namespace ndtloc::bench {

// A generated x/y/z/intensity PCD of `points` points in `data` encoding, written once per run into a
// scratch directory ($NDTLOC_BENCH_DIR or the system temp dir) that is removed at exit.
const std::string& generated_pcd(std::size_t points, io::PcdData data);

// "1M", "10M", "100k": how benchmark names spell a point count.
std::string count_label(std::size_t points);

// The ndt-pair of ../shared/data (nullptr when absent): the target as read, both clouds at a 0.1 m
// voxel grid (the setting ndt_omp, fast_gicp and small_gicp publish timings on), and the reference.
struct NdtPair {
  PointCloud target_cloud;
  std::vector<Eigen::Vector3f> target, source;
  Eigen::Isometry3d reference = Eigen::Isometry3d::Identity();
};
const NdtPair* ndt_pair();

// Registers the peer (PCL) benchmarks; defined only when the suite is built with NDTLOC_PEERS.
void register_peer_benchmarks();

}  // namespace ndtloc::bench
