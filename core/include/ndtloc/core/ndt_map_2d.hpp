// The 2-D NDT map of Biber and Straßer (2003): the plane divided into square cells, each cell with at
// least three points given the normal distribution of its points (mean q, covariance Σ); optionally
// four such grids, shifted by half a cell along x, y and both, so that every point of the plane lies
// in four cells and the score has no cell-border steps the grids do not smooth over.
// Covariances are conditioned as the 3-D map's are (Magnusson 2009, eq. 6.11: the small eigenvalue
// raised to eigenvalue_ratio * the large one): a wall's cell is a thin ellipse, not a singular one.
// Cells live in a flat vector behind a KeyIndex; the key of a cell is voxel_key(x, y, grid). Immutable
// once built; copies share the cells.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/key_index.hpp"
#include "ndtloc/core/voxel_key.hpp"

namespace ndtloc {

struct NdtMap2dOptions {
  double cell = 0.5;               // cell edge, metres
  std::size_t min_points = 3;      // points a cell needs for a distribution (at least 3)
  // eq. 6.11: λ_small >= ratio * λ_large. Higher than the 3-D map's 0.01: a wall's cell of an
  // occupancy map is a line of cell centres, and at 0.01 its distribution (1.4 mm across a 0.5 m
  // cell) is thinner than the map's own quantization (half a 5 cm pixel); at 0.05, offsets of 0.5 m
  // and 10 degrees came back 70 of 70 times on the indoor and street scenes, against 47 at 0.01.
  double eigenvalue_ratio = 0.05;
  // Biber and Straßer's four grids shifted by half a cell. On by default: with one grid, offsets of
  // 0.5 m and 10 degrees came back 20 of 40 times indoors (coarse to fine), with four 40 of 40.
  bool overlapping = true;
};

struct NdtCell2d {
  Eigen::Vector2d mean;
  Eigen::Matrix2d inverse_covariance;
};

namespace detail {
struct NdtMap2dData {
  std::vector<NdtCell2d> cells;
  std::vector<Eigen::Matrix2d> covariances;
  std::vector<std::uint32_t> counts;
  std::vector<std::uint64_t> keys;
  KeyIndex index;
};
}  // namespace detail

class NdtMap2d {
 public:
  NdtMap2d() = default;
  // Parallel build; the result does not depend on the thread count. Non-finite points are left out.
  // Throws std::invalid_argument for a cell size that is not positive or one so small that the
  // points' extent overflows the cell keys.
  static NdtMap2d build(std::span<const Eigen::Vector2f> points, const NdtMap2dOptions& options = {});

  double cell_size() const { return options_.cell; }
  const NdtMap2dOptions& options() const { return options_; }
  int grids() const { return options_.overlapping ? 4 : 1; }
  std::size_t size() const { return data_ ? data_->cells.size() : 0; }
  bool empty() const { return size() == 0; }
  const NdtCell2d& cell(std::size_t i) const { return data_->cells[i]; }
  const Eigen::Matrix2d& covariance(std::size_t i) const { return data_->covariances[i]; }
  std::uint32_t point_count(std::size_t i) const { return data_->counts[i]; }
  int grid_of(std::size_t i) const { return voxel_coord_of_key(data_->keys[i]).z; }
  std::size_t memory_bytes() const;

  // Calls fn(const NdtCell2d&) for the cell holding p in each grid that has a distribution there,
  // grid 0 first.
  template <class Fn> void for_each_cell(const Eigen::Vector2d& p, Fn&& fn) const;

 private:
  NdtMap2dOptions options_;
  std::shared_ptr<const detail::NdtMap2dData> data_;
  double inv_cell_ = 1.0;
};

// Levels coarsest first, the last the map tracking uses (as NdtPyramid for the 3-D map): a coarse
// level's wide distributions pull a guess that is metres off towards the pose. Copies share the cells.
struct NdtPyramid2d {
  std::vector<NdtMap2d> levels;

  // One NdtMap2d per cell size (in any order; kept coarsest first, duplicates dropped), each with
  // `options` but its own cell. Throws std::invalid_argument for none or one that is not positive.
  static NdtPyramid2d build(std::span<const Eigen::Vector2f> points, std::span<const double> cells,
                            const NdtMap2dOptions& options = {});
  static NdtPyramid2d of(NdtMap2d map);  // a single level

  bool empty() const { return levels.empty() || levels.back().empty(); }
  const NdtMap2d& finest() const { return levels.back(); }
  std::vector<double> cells() const;
};

// Grid g's cells are shifted by half a cell: by -offset along x for g = 1, 3 and along y for g = 2, 3
// (a point at p lies in the cell floor((p + offset) / cell) of that grid).
inline Eigen::Vector2d grid_offset_2d(int grid, double cell) {
  return {(grid & 1) ? 0.5 * cell : 0.0, (grid & 2) ? 0.5 * cell : 0.0};
}

template <class Fn> void NdtMap2d::for_each_cell(const Eigen::Vector2d& p, Fn&& fn) const {
  if (!data_) return;
  const int n = grids();
  for (int g = 0; g < n; ++g) {
    const Eigen::Vector2d o = grid_offset_2d(g, options_.cell);
    const double fx = std::floor((p.x() + o.x()) * inv_cell_), fy = std::floor((p.y() + o.y()) * inv_cell_);
    if (!(std::abs(fx) < kVoxelAxisLimit - 1 && std::abs(fy) < kVoxelAxisLimit - 1)) return;  // off the keys, or NaN
    const std::int64_t i = data_->index.find(voxel_key(static_cast<std::int64_t>(fx), static_cast<std::int64_t>(fy), g));
    if (i >= 0) fn(data_->cells[static_cast<std::size_t>(i)]);
  }
}

}  // namespace ndtloc
