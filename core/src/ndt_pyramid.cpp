#include "ndtloc/core/ndt_pyramid.hpp"

#include <algorithm>
#include <functional>
#include <stdexcept>

#include "coarse_to_fine.hpp"
#include "ndtloc/core/relocalization_search.hpp"

namespace ndtloc {

std::vector<double> pyramid_levels(std::span<const double> resolutions) {
  if (resolutions.empty()) throw std::invalid_argument("a map pyramid needs at least one resolution");
  std::vector<double> sorted(resolutions.begin(), resolutions.end());
  for (const double r : sorted)
    if (!(r > 0)) throw std::invalid_argument("a map resolution must be positive");
  std::sort(sorted.begin(), sorted.end(), std::greater<>());
  sorted.erase(std::unique(sorted.begin(), sorted.end()), sorted.end());
  return sorted;
}

NdtPyramid NdtPyramid::build(PointView points, std::span<const double> resolutions, const NdtMapOptions& options) {
  NdtPyramid out;
  for (const double r : pyramid_levels(resolutions)) {
    NdtMapOptions o = options;
    o.resolution = r;
    out.levels.push_back(NdtMap::build(points, o));
  }
  return out;
}

NdtPyramid NdtPyramid::of(NdtMap map) {
  NdtPyramid out;
  out.levels.push_back(std::move(map));
  return out;
}

std::vector<double> NdtPyramid::resolutions() const {
  std::vector<double> out;
  for (const NdtMap& m : levels) out.push_back(m.resolution());
  return out;
}

NdtResult align_coarse_to_fine(const NdtRegistration& ndt, const NdtPyramid& maps,
                               std::span<const Eigen::Vector3f> source, const Eigen::Isometry3d& guess,
                               std::size_t first_level) {
  if (maps.levels.empty()) return ndt.align(NdtMap(), source, guess);
  return detail::coarse_to_fine(
      maps.levels, [](const NdtMap& m) { return m.resolution(); },
      [&](const NdtMap& level, const Eigen::Isometry3d& start, double scale) { return ndt.align(level, source, start, scale); },
      guess, first_level);
}

}  // namespace ndtloc
