#include "ndtloc/core/ndt_map_2d.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ndtloc/core/ndt_pyramid.hpp"
#include "gaussian_fit.hpp"
#include "voxel_sort.hpp"

namespace ndtloc {
namespace {

// One cell's Gaussian (gaussian_fit.hpp): Biber and Straßer's q and Σ, conditioned as the 3-D map's.
bool fit_gaussian_2d(std::span<const Eigen::Vector2f> points, std::span<const std::uint32_t> idx, double ratio,
                     NdtCell2d& cell, Eigen::Matrix2d& covariance) {
  return detail::fit_gaussian<2>(
      idx, [&](std::uint32_t i) -> Eigen::Vector2d { return points[i].cast<double>(); }, ratio, cell.mean, covariance,
      cell.inverse_covariance);
}

}  // namespace

NdtMap2d NdtMap2d::build(std::span<const Eigen::Vector2f> points, const NdtMap2dOptions& options) {
  if (!(options.cell > 0) || !std::isfinite(options.cell)) throw std::invalid_argument("NdtMap2d: cell must be positive");
  if (points.size() >= std::numeric_limits<std::uint32_t>::max()) throw std::invalid_argument("NdtMap2d: more than 2^32 points");
  NdtMap2d map;
  map.options_ = options;
  map.options_.min_points = std::max<std::size_t>(options.min_points, 3);  // a covariance needs 3 points
  map.inv_cell_ = 1.0 / options.cell;

  auto data = std::make_shared<detail::NdtMap2dData>();
  detail::VoxelRuns runs;
  std::vector<NdtCell2d> cells;
  std::vector<Eigen::Matrix2d> covs;
  std::vector<unsigned char> ok;
  for (int g = 0; g < map.grids(); ++g) {
    const Eigen::Vector2d o = grid_offset_2d(g, options.cell);
    detail::group_by_voxel(
        points.size(),
        [&](std::size_t i, Eigen::Vector3d& p) {
          p = {points[i].x() + o.x(), points[i].y() + o.y(), 0.0};
          return std::isfinite(points[i].x()) && std::isfinite(points[i].y());
        },
        Eigen::Vector3d(map.inv_cell_, map.inv_cell_, 1.0), runs);
    cells.assign(runs.runs(), {});
    covs.assign(runs.runs(), Eigen::Matrix2d::Zero());
    ok.assign(runs.runs(), 0);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, runs.runs(), 256), [&](const auto& r) {
      for (std::size_t v = r.begin(); v != r.end(); ++v) {
        const std::span<const std::uint32_t> idx(runs.order.data() + runs.starts[v], runs.starts[v + 1] - runs.starts[v]);
        ok[v] = idx.size() >= map.options_.min_points &&
                fit_gaussian_2d(points, idx, options.eigenvalue_ratio, cells[v], covs[v]);
      }
    });
    for (std::size_t v = 0; v < runs.runs(); ++v) {
      if (!ok[v]) continue;
      const VoxelCoord c = voxel_coord_of_key(runs.keys[v]);
      data->cells.push_back(cells[v]);
      data->covariances.push_back(covs[v]);
      data->counts.push_back(runs.starts[v + 1] - runs.starts[v]);
      data->keys.push_back(voxel_key(c.x, c.y, g));
    }
  }
  data->index = KeyIndex(data->keys, "NdtMap2d: cell");
  map.data_ = std::move(data);
  return map;
}

std::size_t NdtMap2d::memory_bytes() const {
  if (!data_) return 0;
  const auto& d = *data_;
  return d.cells.capacity() * sizeof(NdtCell2d) + d.covariances.capacity() * sizeof(Eigen::Matrix2d) +
         d.counts.capacity() * sizeof(std::uint32_t) + d.keys.capacity() * sizeof(std::uint64_t) + d.index.memory_bytes();
}

NdtPyramid2d NdtPyramid2d::build(std::span<const Eigen::Vector2f> points, std::span<const double> cells,
                                 const NdtMap2dOptions& options) {
  NdtPyramid2d out;
  for (const double c : pyramid_levels(cells)) {
    NdtMap2dOptions o = options;
    o.cell = c;
    out.levels.push_back(NdtMap2d::build(points, o));
  }
  return out;
}

NdtPyramid2d NdtPyramid2d::of(NdtMap2d map) {
  NdtPyramid2d out;
  out.levels.push_back(std::move(map));
  return out;
}

std::vector<double> NdtPyramid2d::cells() const {
  std::vector<double> out;
  for (const NdtMap2d& m : levels) out.push_back(m.cell_size());
  return out;
}

}  // namespace ndtloc
