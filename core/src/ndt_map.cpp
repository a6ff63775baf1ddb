#include "ndtloc/core/ndt_map.hpp"

#include <algorithm>
#include <bit>
#include <limits>
#include <stdexcept>

#include <Eigen/Eigenvalues>
#include <nanoflann.hpp>
#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "gaussian_fit.hpp"
#include "voxel_sort.hpp"

namespace ndtloc {
namespace detail {

// nanoflann's view of the voxel means.
struct MeanCloud {
  const std::vector<NdtVoxel>* voxels;
  std::size_t kdtree_get_point_count() const { return voxels->size(); }
  double kdtree_get_pt(std::size_t i, std::size_t dim) const { return (*voxels)[i].mean[static_cast<int>(dim)]; }
  template <class Box> bool kdtree_get_bbox(Box&) const { return false; }
};

struct NdtKdTree {
  using Tree = nanoflann::KDTreeSingleIndexAdaptor<nanoflann::L2_Simple_Adaptor<double, MeanCloud>, MeanCloud, 3,
                                                   std::uint32_t>;
  std::shared_ptr<const NdtMapData> data;  // keeps the means alive
  MeanCloud cloud;
  Tree tree;
  std::size_t bytes = 0;
  explicit NdtKdTree(std::shared_ptr<const NdtMapData> d)
      : data(std::move(d)), cloud{&data->voxels}, tree(3, cloud, nanoflann::KDTreeSingleIndexAdaptorParams(10)) {
    tree.buildIndex();
    bytes = tree.usedMemory(tree);
  }
};

// Calls back for every mean within the radius, without collecting them into a vector.
struct CallbackResultSet {
  double radius2;
  void (*call)(void*, std::uint32_t);
  void* context;
  std::size_t found = 0;
  void init() {}
  std::size_t size() const { return found; }
  bool full() const { return true; }
  double worstDist() const { return radius2; }
  bool addPoint(double dist, std::uint32_t index) {
    if (dist < radius2) {
      call(context, index);
      ++found;
    }
    return true;
  }
};

}  // namespace detail

namespace {

// One voxel's Gaussian (gaussian_fit.hpp).
bool fit_gaussian(const PointView& points, std::span<const std::uint32_t> idx, double ratio,
                  NdtVoxel& voxel, Eigen::Matrix3d& covariance) {
  return detail::fit_gaussian<3>(
      idx, [&](std::uint32_t i) -> Eigen::Vector3d { return points[i].cast<double>(); }, ratio, voxel.mean, covariance,
      voxel.inverse_covariance);
}

}  // namespace

NdtMap NdtMap::build(PointView points, const NdtMapOptions& options) {
  if (!(options.resolution > 0) || !std::isfinite(options.resolution))
    throw std::invalid_argument("NdtMap: resolution must be positive");
  if (points.size() >= std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("NdtMap: more than 2^32 points");
  NdtMap map;
  map.options_ = options;
  map.options_.min_points = std::max<std::size_t>(options.min_points, 3);  // a covariance needs 3 points
  map.inv_resolution_ = 1.0 / options.resolution;

  detail::VoxelRuns runs;
  detail::group_by_voxel(
      points.size(),
      [&](std::size_t i, Eigen::Vector3d& p) {
        p = points[i].cast<double>();
        return points.finite(i);
      },
      Eigen::Vector3d::Constant(map.inv_resolution_), runs);

  std::vector<NdtVoxel> voxels(runs.runs());
  std::vector<Eigen::Matrix3d> covs(runs.runs());
  std::vector<unsigned char> ok(runs.runs());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, runs.runs(), 256), [&](const auto& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      const std::span<const std::uint32_t> idx(runs.order.data() + runs.starts[v], runs.starts[v + 1] - runs.starts[v]);
      ok[v] = idx.size() >= map.options_.min_points &&
              fit_gaussian(points, idx, options.eigenvalue_ratio, voxels[v], covs[v]);
    }
  });

  auto data = std::make_shared<detail::NdtMapData>();
  for (std::size_t v = 0; v < runs.runs(); ++v) {
    if (!ok[v]) continue;
    data->voxels.push_back(voxels[v]);
    data->covariances.push_back(covs[v]);
    data->counts.push_back(runs.starts[v + 1] - runs.starts[v]);
    data->keys.push_back(runs.keys[v]);
  }
  map.index(std::move(data));
  return map;
}

void NdtMap::index(std::shared_ptr<detail::NdtMapData> data) {
  data->index = KeyIndex(data->keys, "NdtMap: voxel");
  data_ = std::move(data);
  if (!data_->voxels.empty() && options_.kdtree) kdtree_ = std::make_shared<const detail::NdtKdTree>(data_);
}

NdtMap NdtMap::from_records(std::vector<NdtVoxelRecord> records, const NdtMapOptions& options) {
  if (!(options.resolution > 0) || !std::isfinite(options.resolution))
    throw std::invalid_argument("NdtMap: resolution must be positive");
  if (records.size() >= std::numeric_limits<std::uint32_t>::max()) throw std::invalid_argument("NdtMap: more than 2^32 voxels");
  // Sorted by key through an index: the records are 184 bytes, the index 16.
  std::vector<std::pair<std::uint64_t, std::uint32_t>> order(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) order[i] = {records[i].key, static_cast<std::uint32_t>(i)};
  std::sort(order.begin(), order.end());
  NdtMap map;
  map.options_ = options;
  map.options_.min_points = std::max<std::size_t>(options.min_points, 3);
  map.inv_resolution_ = 1.0 / options.resolution;
  auto data = std::make_shared<detail::NdtMapData>();
  data->voxels.reserve(records.size());
  data->covariances.reserve(records.size());
  data->counts.reserve(records.size());
  data->keys.reserve(records.size());
  for (const auto& [key, i] : order) {
    const NdtVoxelRecord& r = records[i];
    if (r.key == kNoVoxelKey || !r.mean.allFinite() || !r.covariance.allFinite() || !r.inverse_covariance.allFinite())
      throw std::invalid_argument("NdtMap: a voxel record that is not finite");
    data->voxels.push_back({r.mean, r.inverse_covariance});
    data->covariances.push_back(r.covariance);
    data->counts.push_back(r.count);
    data->keys.push_back(r.key);
  }
  map.index(std::move(data));
  return map;
}

std::size_t NdtMap::max_bytes(std::size_t voxels) {
  // The vectors exactly (from_records reserves), the hash at most 4 slots a voxel (a power of two
  // at least twice the count), nanoflann's index (one uint32 a voxel) and its nodes (leaves of at
  // least 5 of the 10 points, each node at most 64 bytes, 2 nodes a leaf).
  const std::size_t vectors = voxels * (sizeof(NdtVoxel) + sizeof(Eigen::Matrix3d) + sizeof(std::uint32_t) + sizeof(std::uint64_t));
  const std::size_t slots = KeyIndex::max_bytes(voxels);
  const std::size_t tree = voxels * sizeof(std::uint32_t) + (2 * voxels / 5 + 2) * 64;
  return vectors + slots + tree + sizeof(detail::NdtMapData) + sizeof(detail::NdtKdTree);
}

NdtVoxelRecord NdtMap::record(std::size_t i) const {
  const auto& d = *data_;
  return {d.keys[i], d.counts[i], d.voxels[i].mean, d.covariances[i], d.voxels[i].inverse_covariance};
}

std::size_t NdtMap::memory_bytes() const {
  if (!data_) return 0;
  const auto& d = *data_;
  std::size_t bytes = d.voxels.capacity() * sizeof(NdtVoxel) + d.covariances.capacity() * sizeof(Eigen::Matrix3d) +
                      d.counts.capacity() * sizeof(std::uint32_t) + d.keys.capacity() * sizeof(std::uint64_t) +
                      d.index.memory_bytes();
  if (kdtree_) bytes += kdtree_->bytes;
  return bytes;
}

void NdtMap::radius_search(const Eigen::Vector3d& p, void (*call)(void*, std::uint32_t), void* context) const {
  if (!kdtree_ && !empty())
    throw std::logic_error("NdtMap: the RADIUS search on a map built without its kd-tree (NdtMapOptions::kdtree)");
  if (!kdtree_ || !p.allFinite()) return;
  detail::CallbackResultSet result{options_.resolution * options_.resolution, call, context};
  const double q[3] = {p.x(), p.y(), p.z()};
  kdtree_->tree.findNeighbors(result, q, nanoflann::SearchParams(32, 0.0, false));
}

}  // namespace ndtloc
