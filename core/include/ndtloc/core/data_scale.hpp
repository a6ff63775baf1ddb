// The NDT's scale from the data, where the configuration gives none. KISS-ICP sizes its voxels by the
// sensor's reach (its default voxel is a hundredth of the maximum range); here the reach is measured:
// the 99th percentile of the scan's horizontal ranges, so that a few far returns do not set it. That
// hundredth, rounded to a power of two, is the finest NDT level and the scan's downsampling leaf -
// but no finer than the map's density carries: a voxel needs min_points points for a Gaussian, and
// at the finest level most of the map's points must lie in such voxels (two thirds of them).
// An outdoor scan reaching 60-130 m gets 1 m; a scanner in rooms reaching 12 m gets what its map
// carries, 0.5 m for a map at a 0.2 m leaf.
#pragma once

#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "ndtloc/core/point_view.hpp"

namespace ndtloc {

struct DataScale {
  double resolution = 1.0;    // metres: the finest NDT level and the scan's leaf
  double scan_reach = 0;      // metres: the scan's 99th percentile horizontal range
  double from_reach = 0;      // what the reach alone asks for
  double map_share = 0;       // of the map's points in voxels with a Gaussian, at `resolution`
};

inline constexpr double kMinDataScale = 0.25, kMaxDataScale = 2.0;

// The share of `map`'s finite points that lie in voxels of edge `resolution` holding at least
// `min_points` of them.
double share_in_gaussians(PointView map, double resolution, std::size_t min_points);

// From one scan (base_link or sensor frame: ranges from its origin) and the map's points; a scan or
// map that says nothing (empty) leaves the default, 1 m.
DataScale data_scale(std::span<const Eigen::Vector3f> scan, PointView map, std::size_t min_points = 6);

}  // namespace ndtloc
