// Occupancy maps in the map_server format (ROS 1 map_server, nav2_map_server): a YAML file naming an
// image and saying how to read it,
//   image: room.pgm          # relative to the YAML's folder
//   resolution: 0.05         # metres per pixel
//   origin: [-10.0, -5.0, 0.0]  # x, y, yaw of the image's lower-left corner in the map
//   occupied_thresh: 0.65    # occupancy above this: occupied
//   free_thresh: 0.196       # below this: free
//   negate: 0                # 0: black is occupied
//   mode: trinary            # or scale, raw
// Occupancy of a pixel of value v (of maxval) is 1 - v / maxval (v / maxval with negate), as
// nav2's map_io reads it. Images are PGM (P5 binary, 8 or 16 bits, or P2 text); other formats are
// refused naming the file. Also the 2-D map's points from a slice of a 3-D PCD map.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/occupancy_grid.hpp"

namespace ndtloc::io {

struct OccupancyMap {
  std::string image;             // as the YAML names it
  double occupied_thresh = 0.65;
  double free_thresh = 0.196;
  bool negate = false;
  std::string mode = "trinary";  // trinary, scale or raw
  OccupancyGrid grid;            // resolution, origin (x, y and yaw) and the cells as read
};

// Reads the YAML and the image it names. Throws std::runtime_error naming the file and what is wrong
// (a missing key, a threshold outside 0..1, an unknown mode, an image that is not PGM, truncated, or
// of a size that does not add up).
OccupancyMap read_occupancy_map(const std::string& yaml_path);

// Writes the YAML and beside it the PGM (P5, 8 bits) it names, in map_saver's shades: occupied 0,
// free 254, unknown 205 (trinary: read back, every cell is what it was).
void write_occupancy_map(const std::string& yaml_path, const OccupancyMap& map);


// The points a 2-D NDT map is built from: an occupancy map's (a .yaml: occupied_surface_points), or the points of a 3-D map (a
// PCD or a tile directory) with z_min <= z <= z_max, projected on the plane. Throws std::runtime_error
// naming the file, and when the slice holds no point.
std::vector<Eigen::Vector2f> read_planar_map_points(const std::string& path, double z_min, double z_max);

}  // namespace ndtloc::io
