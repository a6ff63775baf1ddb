// The NDT map: a voxel hash of Gaussians (Magnusson 2009, ch. 6) built from a map cloud.
//
// Each voxel with at least min_points points gets a mean and a covariance whose small eigenvalues are
// raised to eigenvalue_ratio * the largest (eq. 6.11), with the inverse precomputed. Voxels live in a
// flat vector behind an open-addressing hash of 64-bit keys (KeyIndex); a nanoflann kd-tree over the means serves
// the RADIUS search. Immutable once built: any number of threads query it without locks, and copies
// share the data.
#pragma once

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/key_index.hpp"
#include "ndtloc/core/point_view.hpp"
#include "ndtloc/core/voxel_key.hpp"

namespace ndtloc {

enum class NeighbourSearch {
  Direct1,   // the voxel holding the point
  Direct7,   // it and its 6 face neighbours
  Direct27,  // the 3x3x3 block around it
  Radius,    // every voxel whose mean lies within one resolution (PCL's radiusSearch)
};

struct NdtMapOptions {
  double resolution = 1.0;          // voxel edge, metres
  std::size_t min_points = 6;       // points a voxel needs for a Gaussian (PCL's default)
  double eigenvalue_ratio = 0.01;   // eq. 6.11: λ >= ratio * λmax
  // The kd-tree over the means that only the RADIUS search uses; a matcher on a direct search goes
  // without (a tile set is indexed in a third of the time, and the map is smaller).
  bool kdtree = true;
};

// The hot part of a voxel, what the score needs.
struct NdtVoxel {
  Eigen::Vector3d mean;
  Eigen::Matrix3d inverse_covariance;
};

// One voxel's Gaussian as the build left it: what a compiled map stores, so that a map made of
// records scores bit for bit like the map they came from.
struct NdtVoxelRecord {
  std::uint64_t key = kNoVoxelKey;  // voxel_key of its integer coordinates
  std::uint32_t count = 0;          // points it was fitted to
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Identity();          // conditioned (eq. 6.11)
  Eigen::Matrix3d inverse_covariance = Eigen::Matrix3d::Identity();
};

namespace detail {
struct NdtMapData {
  std::vector<NdtVoxel> voxels;
  std::vector<Eigen::Matrix3d> covariances;
  std::vector<std::uint32_t> counts;
  std::vector<std::uint64_t> keys;
  KeyIndex index;  // key -> voxel
};
struct NdtKdTree;
}  // namespace detail

class NdtMap {
 public:
  NdtMap() = default;
  // Parallel build; the result does not depend on the thread count. Non-finite points are left out.
  // Throws std::invalid_argument for a resolution that is not positive.
  static NdtMap build(PointView points, const NdtMapOptions& options = {});
  // A map of voxels built before (a compiled map's tiles): indexed, not fitted again. Records come
  // in any order (kept sorted by key, as build() keeps them, so the result equals the map they came
  // from, kd-tree included). Throws std::invalid_argument for a bad resolution, a key twice or a
  // non-finite record.
  static NdtMap from_records(std::vector<NdtVoxelRecord> records, const NdtMapOptions& options);
  // What from_records() of this many voxels takes at most (the budget a tile loader plans with).
  static std::size_t max_bytes(std::size_t voxels);

  double resolution() const { return options_.resolution; }
  const NdtMapOptions& options() const { return options_; }
  std::size_t size() const { return data_ ? data_->voxels.size() : 0; }
  bool empty() const { return size() == 0; }
  const NdtVoxel& voxel(std::size_t i) const { return data_->voxels[i]; }
  const Eigen::Matrix3d& covariance(std::size_t i) const { return data_->covariances[i]; }
  std::uint32_t point_count(std::size_t i) const { return data_->counts[i]; }
  VoxelCoord coord(std::size_t i) const { return voxel_coord_of_key(data_->keys[i]); }
  NdtVoxelRecord record(std::size_t i) const;
  std::size_t memory_bytes() const;                                  // whole map
  std::size_t bytes_per_voxel() const { return empty() ? 0 : memory_bytes() / size(); }

  // Index of the voxel with this key, or -1 (none, or too few points for a Gaussian).
  std::int64_t find(std::uint64_t key) const;

  // Calls fn(const NdtVoxel&) for every Gaussian the search finds for point p, in a fixed order.
  template <class Fn> void for_each_neighbour(const Eigen::Vector3d& p, NeighbourSearch search, Fn&& fn) const;

 private:
  void radius_search(const Eigen::Vector3d& p, void (*call)(void*, std::uint32_t), void* context) const;
  void index(std::shared_ptr<detail::NdtMapData> data);

  NdtMapOptions options_;
  std::shared_ptr<const detail::NdtMapData> data_;
  std::shared_ptr<const detail::NdtKdTree> kdtree_;
  double inv_resolution_ = 1.0;
};

inline std::int64_t NdtMap::find(std::uint64_t key) const { return data_ ? data_->index.find(key) : -1; }

template <class Fn> void NdtMap::for_each_neighbour(const Eigen::Vector3d& p, NeighbourSearch search, Fn&& fn) const {
  if (!data_) return;
  if (search == NeighbourSearch::Radius) {
    auto call = [](void* ctx, std::uint32_t i) {
      auto* self = static_cast<std::pair<const NdtMap*, Fn*>*>(ctx);
      (*self->second)(self->first->data_->voxels[i]);
    };
    std::pair<const NdtMap*, Fn*> ctx{this, &fn};
    radius_search(p, call, &ctx);
    return;
  }
  const double fx = std::floor(p.x() * inv_resolution_), fy = std::floor(p.y() * inv_resolution_),
               fz = std::floor(p.z() * inv_resolution_);
  // Outside the key range (or NaN): nothing there. The margin keeps neighbours in range too.
  if (!(std::abs(fx) < kVoxelAxisLimit - 1 && std::abs(fy) < kVoxelAxisLimit - 1 && std::abs(fz) < kVoxelAxisLimit - 1))
    return;
  const auto x = static_cast<std::int64_t>(fx), y = static_cast<std::int64_t>(fy), z = static_cast<std::int64_t>(fz);
  auto visit = [&](std::int64_t dx, std::int64_t dy, std::int64_t dz) {
    const std::int64_t i = find(voxel_key(x + dx, y + dy, z + dz));
    if (i >= 0) fn(data_->voxels[static_cast<std::size_t>(i)]);
  };
  switch (search) {
    case NeighbourSearch::Direct1:
      visit(0, 0, 0);
      break;
    case NeighbourSearch::Direct7:
      visit(0, 0, 0);
      visit(-1, 0, 0), visit(1, 0, 0);
      visit(0, -1, 0), visit(0, 1, 0);
      visit(0, 0, -1), visit(0, 0, 1);
      break;
    case NeighbourSearch::Direct27:
      for (int dx = -1; dx <= 1; ++dx)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dz = -1; dz <= 1; ++dz) visit(dx, dy, dz);
      break;
    case NeighbourSearch::Radius:
      break;
  }
}

}  // namespace ndtloc
