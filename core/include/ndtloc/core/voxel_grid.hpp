// Voxel-grid downsampling: every occupied voxel becomes the centroid of its points.
//
// Output is sorted by voxel key (x, then y, then z), and every centroid is summed in point order, so the
// result is the same bit for bit whatever the thread count.
#pragma once

#include <cstddef>
#include <limits>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/point_cloud.hpp"
#include "ndtloc/core/point_view.hpp"

namespace ndtloc {

struct VoxelGridOptions {
  Eigen::Vector3d leaf{0.1, 0.1, 0.1};  // leaf size per axis, metres
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();  // a corner of the grid's cells, metres
  std::size_t min_points = 1;           // voxels with fewer points are dropped
  double min_range = 0.0;               // crop by distance from the origin (sensor), metres
  double max_range = std::numeric_limits<double>::infinity();
  bool intensity = true;                // average a float32 "intensity" field when the cloud has one
};

// A downsampler that keeps its sort buffers between calls: filtering scan after scan into the caller's
// buffer allocates nothing once warm. Not for concurrent use; give each thread its own.
class VoxelGrid {
 public:
  explicit VoxelGrid(VoxelGridOptions options = {});
  ~VoxelGrid();
  VoxelGrid(VoxelGrid&&) noexcept;
  VoxelGrid& operator=(VoxelGrid&&) noexcept;

  const VoxelGridOptions& options() const { return options_; }

  // x, y, z (float32) and, when requested and present, intensity (float32). Non-finite points are
  // dropped. Throws std::invalid_argument for a cloud without float32 x/y/z or a leaf that is not positive.
  PointCloud filter(const PointCloud& cloud);
  // Points read where they lie (a cloud's columns, an array of Vector3f); non-finite ones dropped.
  std::vector<Eigen::Vector3f> filter(PointView points);
  // The same into the caller's buffer (resized): once it and the grid are warm, no allocation.
  // `points` must not alias `out`.
  void filter(PointView points, std::vector<Eigen::Vector3f>& out);

 private:
  struct Scratch;
  VoxelGridOptions options_;
  std::unique_ptr<Scratch> scratch_;
};

// One-off forms of VoxelGrid::filter.
PointCloud voxel_grid(const PointCloud& cloud, const VoxelGridOptions& options);
std::vector<Eigen::Vector3f> voxel_grid(PointView points, const VoxelGridOptions& options);

// The finite x/y/z of a cloud (float32 or float64 fields) as points.
std::vector<Eigen::Vector3f> finite_points(const PointCloud& cloud);
// Whether the cloud has a point with finite x, y, z (float32 or float64 fields).
bool has_finite_point(const PointCloud& cloud);
// The points as a cloud of float32 x, y, z.
PointCloud xyz_cloud(std::span<const Eigen::Vector3f> points);
// The cloud itself when its x, y, z are float32 (PointView::of sees it), else its finite points as
// xyz_cloud: a map is built from what this returns, converted at most once.
PointCloud with_float_xyz(PointCloud cloud);

}  // namespace ndtloc
