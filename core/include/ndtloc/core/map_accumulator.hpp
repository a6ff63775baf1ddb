// A point-cloud map grown scan by scan: each scan moved by its pose and voxel-merged into the map,
// the whole re-merged whenever it has doubled, so memory follows the map's extent, not the number of
// scans. Mapping from a trajectory (`ndtloc map build`): the SLAM run's keyframes and poses in, a map
// for NDT out.
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/point_view.hpp"
#include "ndtloc/core/voxel_grid.hpp"

namespace ndtloc {

class MapAccumulator {
 public:
  explicit MapAccumulator(double leaf);
  // The scan's finite points moved by world <- body `pose`.
  void add(PointView scan, const Eigen::Isometry3d& pose);
  // The map: one point (the centroid) per voxel of `leaf`.
  std::vector<Eigen::Vector3f> points();
  std::size_t scans() const { return scans_; }

 private:
  void merge();
  VoxelGrid grid_;
  std::vector<Eigen::Vector3f> map_, moved_, merged_;
  std::size_t merged_size_ = 0, scans_ = 0;
};

}  // namespace ndtloc
