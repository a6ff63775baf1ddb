#include "ndtloc/core/data_scale.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

#include "voxel_sort.hpp"

namespace ndtloc {
namespace {

constexpr double kReachPercentile = 0.99;
constexpr double kVoxelsPerReach = 100;  // KISS-ICP's voxel: max_range / 100
constexpr double kGaussianShare = 2.0 / 3.0;

}  // namespace

double share_in_gaussians(PointView map, double resolution, std::size_t min_points) {
  // The voxels NdtMap::build would make of these points, grouped as it groups them.
  detail::VoxelRuns runs;
  detail::group_by_voxel(
      map.size(),
      [&](std::size_t i, Eigen::Vector3d& p) {
        p = map[i].cast<double>();
        return map.finite(i);
      },
      Eigen::Vector3d::Constant(1.0 / resolution), runs);
  const std::size_t grouped = runs.order.size();
  if (grouped == 0) return 0;
  std::size_t in = 0;
  for (std::size_t v = 0; v < runs.runs(); ++v)
    if (const std::size_t n = runs.starts[v + 1] - runs.starts[v]; n >= min_points) in += n;
  return static_cast<double>(in) / static_cast<double>(grouped);
}

DataScale data_scale(std::span<const Eigen::Vector3f> scan, PointView map, std::size_t min_points) {
  DataScale s;
  std::vector<float> ranges;
  ranges.reserve(scan.size());
  for (const Eigen::Vector3f& p : scan)
    if (p.allFinite()) ranges.push_back(p.head<2>().norm());
  if (ranges.empty() || map.empty()) return s;
  const auto at = ranges.begin() + static_cast<std::ptrdiff_t>(kReachPercentile * static_cast<double>(ranges.size() - 1));
  std::nth_element(ranges.begin(), at, ranges.end());
  s.scan_reach = *at;
  // Rounded in logarithms: 0.7 m and 1.4 m both round to 1 m.
  const double wanted = s.scan_reach / kVoxelsPerReach;
  s.from_reach = wanted > 0 ? std::clamp(std::exp2(std::round(std::log2(wanted))), kMinDataScale, kMaxDataScale) : kMaxDataScale;
  // Coarser, a level at a time, until the map's density carries it.
  for (s.resolution = s.from_reach;; s.resolution *= 2) {
    s.map_share = share_in_gaussians(map, s.resolution, min_points);
    if (s.map_share >= kGaussianShare || s.resolution >= kMaxDataScale) break;
  }
  return s;
}

}  // namespace ndtloc
