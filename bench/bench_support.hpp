// Shared pieces of the benchmark suite: generated input files and peer registration.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/io/pcd.hpp"

namespace ndtloc::bench {

// This run's scratch directory ($NDTLOC_BENCH_DIR or the system temp dir), removed at exit.
const std::filesystem::path& scratch_dir();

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

// A drive of `seconds` through the bundled demo town (maps/demo) simulated by `ndtloc sim` once per
// run and sensor (vlp16, vlp32c, os1-128), its survey map, and the daemon's configuration for it
// (replayed as fast as possible, no DDS, odometry from the drive). Empty paths when the simulation
// failed (the reason is printed).
struct DemoDrive {
  std::string sensor, map_pcd, config;
  double seconds = 0;
};
const DemoDrive& demo_drive(const std::string& sensor, double seconds = 10);

// The per-scan matches the daemon made on a drive: each scan as matched (deskewed, downsampled,
// base_link), the prediction it started from, and the map's points, for the NDT engines to redo.
struct MatchSet {
  std::vector<Eigen::Vector3f> map_points;
  NdtMap map;  // of map_points, at the daemon's resolution
  double resolution = 1.0;
  int max_iterations = 30;
  std::vector<std::vector<Eigen::Vector3f>> scans;
  std::vector<Eigen::Isometry3d> predictions, poses;
};
const MatchSet& match_set(const std::string& sensor);

// Registers the peer (PCL) benchmarks; defined only when the suite is built with NDTLOC_PEERS.
void register_peer_benchmarks();

}  // namespace ndtloc::bench
