// An occupancy grid as nav_msgs/OccupancyGrid holds it: cells of `resolution` metres, row 0 at the
// bottom (y), 0 free .. 100 occupied, -1 unknown, the grid's corner at (origin, yaw) in the map. What
// a 2-D NDT map is built from when the map is a map_server image (io/occupancy_map) or a simulated
// world's footprint.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace ndtloc {

struct OccupancyGrid {
  Eigen::Vector2d origin = Eigen::Vector2d::Zero();  // the lower-left corner of cell (0, 0)
  double yaw = 0;                                     // radians, the grid turned about its corner
  double resolution = 0.05;                           // metres per cell
  int width = 0, height = 0;
  std::vector<std::int8_t> cells;  // width * height, row by row from the bottom

  std::int8_t at(int col, int row) const { return cells[static_cast<std::size_t>(row) * width + col]; }
};

// The centre of every occupied cell (100) that a scanner can see - one with a free 4-neighbour - in
// the map frame. A wall drawn thick gives its faces, as a SLAM map draws them: its inside is never
// measured, and points there would pull the distributions behind the surface.
std::vector<Eigen::Vector2f> occupied_surface_points(const OccupancyGrid& grid);

}  // namespace ndtloc
