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
  std::span<const float> x, y, z, intensity;  // intensity may be empty
  std::size_t size() const { return x.size(); }
};

struct Grid {
  std::vector<float> x, y, z, intensity;
};

Grid downsample(const Columns& in, const VoxelGridOptions& o) {
  if (!(o.leaf.minCoeff() > 0) || !o.leaf.allFinite())
    throw std::invalid_argument("voxel_grid: leaf sizes must be positive");
  if (in.size() >= std::numeric_limits<std::uint32_t>::max())
    throw std::invalid_argument("voxel_grid: more than 2^32 points");
  const Eigen::Vector3d inv = o.leaf.cwiseInverse();
  const double min2 = o.min_range * o.min_range, max2 = o.max_range * o.max_range;
  std::vector<std::uint64_t> keys(in.size());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, in.size(), 4096), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Eigen::Vector3d p(in.x[i], in.y[i], in.z[i]);
      const double d2 = p.squaredNorm();
      keys[i] = (d2 >= min2 && d2 <= max2) ? voxel_key_of(p, inv) : kNoVoxelKey;  // NaN fails the range test
    }
  });
  const detail::VoxelRuns runs = detail::group_by_voxel(keys);

  // Centroids in parallel over voxels; voxels below min_points are marked and compacted after.
  const bool with_intensity = !in.intensity.empty();
  Grid g;
  g.x.resize(runs.runs());
  g.y.resize(runs.runs());
  g.z.resize(runs.runs());
  if (with_intensity) g.intensity.resize(runs.runs());
  std::vector<unsigned char> keep(runs.runs());
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, runs.runs(), 1024), [&](const auto& r) {
    for (std::size_t v = r.begin(); v != r.end(); ++v) {
      const std::uint32_t b = runs.starts[v], e = runs.starts[v + 1];
      keep[v] = e - b >= o.min_points;
      double sx = 0, sy = 0, sz = 0, si = 0;
      for (std::uint32_t k = b; k < e; ++k) {
        const std::uint32_t i = runs.order[k];
        sx += in.x[i];
        sy += in.y[i];
        sz += in.z[i];
        if (with_intensity) si += in.intensity[i];
      }
      const double n = e - b;
      g.x[v] = static_cast<float>(sx / n);
      g.y[v] = static_cast<float>(sy / n);
      g.z[v] = static_cast<float>(sz / n);
      if (with_intensity) g.intensity[v] = static_cast<float>(si / n);
    }
  });
  if (o.min_points > 1) {
    std::size_t w = 0;
    for (std::size_t v = 0; v < runs.runs(); ++v) {
      if (!keep[v]) continue;
      g.x[w] = g.x[v], g.y[w] = g.y[v], g.z[w] = g.z[v];
      if (with_intensity) g.intensity[w] = g.intensity[v];
      ++w;
    }
    g.x.resize(w), g.y.resize(w), g.z.resize(w);
    if (with_intensity) g.intensity.resize(w);
  }
  return g;
}

}  // namespace

PointCloud voxel_grid(const PointCloud& cloud, const VoxelGridOptions& options) {
  for (const char* axis : {"x", "y", "z"}) {
    const int i = cloud.field_index(axis);
    if (i < 0 || cloud.fields()[i].type != ScalarType::Float32 || cloud.fields()[i].count != 1)
      throw std::invalid_argument(std::string("voxel_grid: the cloud needs a float32 field '") + axis + "'");
  }
  Columns in{cloud.column<float>("x"), cloud.column<float>("y"), cloud.column<float>("z"), {}};
  const int ii = cloud.field_index("intensity");
  const bool intensity = options.intensity && ii >= 0 && cloud.fields()[ii].type == ScalarType::Float32 &&
                         cloud.fields()[ii].count == 1;
  if (intensity) in.intensity = cloud.column<float>("intensity");
  const Grid g = downsample(in, options);

  std::vector<Field> fields = {{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1}};
  if (intensity) fields.push_back({"intensity", ScalarType::Float32, 1});
  PointCloud out(fields, g.x.size());
  out.viewpoint = cloud.viewpoint;
  std::copy(g.x.begin(), g.x.end(), out.column<float>("x").begin());
  std::copy(g.y.begin(), g.y.end(), out.column<float>("y").begin());
  std::copy(g.z.begin(), g.z.end(), out.column<float>("z").begin());
  if (intensity) std::copy(g.intensity.begin(), g.intensity.end(), out.column<float>("intensity").begin());
  return out;
}

std::vector<Eigen::Vector3f> voxel_grid(std::span<const Eigen::Vector3f> points, const VoxelGridOptions& options) {
  // Points are x, y, z interleaved; view them as strided columns through a copy into SoA.
  std::vector<float> x(points.size()), y(points.size()), z(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) x[i] = points[i].x(), y[i] = points[i].y(), z[i] = points[i].z();
  VoxelGridOptions o = options;
  const Grid g = downsample(Columns{x, y, z, {}}, o);
  std::vector<Eigen::Vector3f> out(g.x.size());
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = {g.x[i], g.y[i], g.z[i]};
  return out;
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

}  // namespace ndtloc
