#include "ndtloc/core/voxel_grid.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "ndtloc/core/voxel_key.hpp"
#include "voxel_sort.hpp"

namespace ndtloc {
namespace {

struct Columns {
  PointView xyz;
  std::span<const float> intensity;  // may be empty
  std::size_t size() const { return xyz.size(); }
};

// Where the centroids go: x, y, z (and intensity) arrays of the output, one slot per kept voxel.
struct Output {
  float *x, *y, *z, *intensity;  // intensity may be null
};

struct Buffers {
  detail::VoxelRuns runs;
  std::vector<std::uint32_t> slot;  // output index of each voxel (kept ones)
  std::vector<float> cx, cy, cz;    // SoA centroids, before they go out as points
};

// Groups the points by voxel and returns the number of voxels kept; `slot` maps voxels to outputs.
std::size_t group(const Columns& in, const VoxelGridOptions& o, Buffers& scratch) {
  if (!(o.leaf.minCoeff() > 0) || !o.leaf.allFinite())
    throw std::invalid_argument("voxel_grid: leaf sizes must be positive");
  if (in.size() >= std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("voxel_grid: more than 2^32 points");
  const double min2 = o.min_range * o.min_range, max2 = o.max_range * o.max_range;
  detail::group_by_voxel(
      in.size(),
      [&](std::size_t i, Eigen::Vector3d& p) {
        const double x = in.xyz.x(i), y = in.xyz.y(i), z = in.xyz.z(i);
        p = Eigen::Vector3d(x, y, z) - o.origin;
        const double d2 = x * x + y * y + z * z;
        return d2 >= min2 && d2 <= max2;  // false for NaN too
      },
      o.leaf.cwiseInverse(), scratch.runs);
  const detail::VoxelRuns& runs = scratch.runs;
  scratch.slot.resize(runs.runs());
  std::uint32_t kept = 0;
  for (std::size_t v = 0; v < runs.runs(); ++v) {
    scratch.slot[v] = kept;
    kept += runs.starts[v + 1] - runs.starts[v] >= o.min_points;
  }
  return kept;
}

// Centroids of the kept voxels, summed in point order, in parallel over voxels.
void centroids(const Columns& in, const VoxelGridOptions& o, const Buffers& scratch, const Output& out) {
  const detail::VoxelRuns& runs = scratch.runs;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, runs.runs(), 1024), [&](const auto& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      const std::uint32_t b = runs.starts[v], e = runs.starts[v + 1];
      if (e - b < o.min_points) continue;
      double sx = 0, sy = 0, sz = 0, si = 0;
      for (std::uint32_t k = b; k < e; ++k) {
        const std::uint32_t i = runs.order[k];
        sx += in.xyz.x(i);
        sy += in.xyz.y(i);
        sz += in.xyz.z(i);
        if (out.intensity) si += in.intensity[i];
      }
      const double n = e - b;
      const std::uint32_t w = scratch.slot[v];
      out.x[w] = static_cast<float>(sx / n);
      out.y[w] = static_cast<float>(sy / n);
      out.z[w] = static_cast<float>(sz / n);
      if (out.intensity) out.intensity[w] = static_cast<float>(si / n);
    }
  });
}

}  // namespace

struct VoxelGrid::Scratch : Buffers {};

VoxelGrid::VoxelGrid(VoxelGridOptions options) : options_(options), scratch_(std::make_unique<Scratch>()) {}
VoxelGrid::~VoxelGrid() = default;
VoxelGrid::VoxelGrid(VoxelGrid&&) noexcept = default;
VoxelGrid& VoxelGrid::operator=(VoxelGrid&&) noexcept = default;

PointCloud voxel_grid(const PointCloud& cloud, const VoxelGridOptions& options) { return VoxelGrid(options).filter(cloud); }

std::vector<Eigen::Vector3f> voxel_grid(PointView points, const VoxelGridOptions& options) {
  return VoxelGrid(options).filter(points);
}

PointCloud VoxelGrid::filter(const PointCloud& cloud) {
  const VoxelGridOptions& options = options_;
  for (const char* axis : {"x", "y", "z"}) {
    const int i = cloud.field_index(axis);
    if (i < 0 || cloud.fields()[i].type != ScalarType::Float32 || cloud.fields()[i].count != 1)
      throw std::invalid_argument(std::string("voxel_grid: the cloud needs a float32 field '") + axis + "'");
  }
  Columns in{*PointView::of(cloud), {}};
  const int ii = cloud.field_index("intensity");
  const bool intensity = options.intensity && ii >= 0 && cloud.fields()[ii].type == ScalarType::Float32 &&
                         cloud.fields()[ii].count == 1;
  if (intensity) in.intensity = cloud.column<float>("intensity");
  const std::size_t n = group(in, options, *scratch_);
  std::vector<Field> fields = {{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1}};
  if (intensity) fields.push_back({"intensity", ScalarType::Float32, 1});
  PointCloud out(fields, n);
  out.viewpoint = cloud.viewpoint;
  centroids(in, options, *scratch_,
            Output{out.column<float>("x").data(), out.column<float>("y").data(), out.column<float>("z").data(),
                   intensity ? out.column<float>("intensity").data() : nullptr});
  return out;
}

std::vector<Eigen::Vector3f> VoxelGrid::filter(PointView points) {
  std::vector<Eigen::Vector3f> out;
  filter(points, out);
  return out;
}

void VoxelGrid::filter(PointView points, std::vector<Eigen::Vector3f>& out) {
  Scratch& s = *scratch_;
  const Columns in{points, {}};
  const std::size_t n = group(in, options_, s);
  s.cx.resize(n), s.cy.resize(n), s.cz.resize(n);
  centroids(in, options_, s, Output{s.cx.data(), s.cy.data(), s.cz.data(), nullptr});
  out.resize(n);
  for (std::size_t i = 0; i < n; ++i) out[i] = {s.cx[i], s.cy[i], s.cz[i]};
}

std::vector<Eigen::Vector3f> finite_points(const PointCloud& cloud) {
  const auto x = column_as_double(cloud, "x"), y = column_as_double(cloud, "y"), z = column_as_double(cloud, "z");
  std::vector<Eigen::Vector3f> out;
  if (x.empty() || y.empty() || z.empty()) return out;
  out.reserve(x.size());
  for (std::size_t i = 0; i < x.size(); ++i)
    if (std::isfinite(x[i]) && std::isfinite(y[i]) && std::isfinite(z[i]))
      out.emplace_back(static_cast<float>(x[i]), static_cast<float>(y[i]), static_cast<float>(z[i]));
  return out;
}

bool has_finite_point(const PointCloud& cloud) {
  if (const auto view = PointView::of(cloud)) {
    for (std::size_t i = 0; i < view->size(); ++i)
      if (view->finite(i)) return true;
    return false;
  }
  return !finite_points(cloud).empty();
}

PointCloud with_float_xyz(PointCloud cloud) {
  if (PointView::of(cloud)) return cloud;
  return xyz_cloud(finite_points(cloud));
}

PointCloud xyz_cloud(std::span<const Eigen::Vector3f> points) {
  PointCloud c({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1}}, points.size());
  auto x = c.column<float>("x"), y = c.column<float>("y"), z = c.column<float>("z");
  for (std::size_t i = 0; i < points.size(); ++i) x[i] = points[i].x(), y[i] = points[i].y(), z[i] = points[i].z();
  return c;
}

}  // namespace ndtloc
