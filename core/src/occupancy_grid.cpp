#include "ndtloc/core/occupancy_grid.hpp"

#include <cmath>

namespace ndtloc {

std::vector<Eigen::Vector2f> occupied_surface_points(const OccupancyGrid& g) {
  std::vector<Eigen::Vector2f> points;
  if (g.width <= 0 || g.height <= 0 || g.cells.size() != static_cast<std::size_t>(g.width) * g.height) return points;
  const double c = std::cos(g.yaw), s = std::sin(g.yaw);
  for (int row = 0; row < g.height; ++row)
    for (int col = 0; col < g.width; ++col) {
      if (g.at(col, row) != 100) continue;
      const bool seen = (col > 0 && g.at(col - 1, row) == 0) || (col + 1 < g.width && g.at(col + 1, row) == 0) ||
                        (row > 0 && g.at(col, row - 1) == 0) || (row + 1 < g.height && g.at(col, row + 1) == 0);
      if (!seen) continue;
      const double x = (col + 0.5) * g.resolution, y = (row + 0.5) * g.resolution;
      points.emplace_back(static_cast<float>(g.origin.x() + c * x - s * y), static_cast<float>(g.origin.y() + s * x + c * y));
    }
  return points;
}

}  // namespace ndtloc
