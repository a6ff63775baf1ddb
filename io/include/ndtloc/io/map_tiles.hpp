// Tiled point-cloud maps as Autoware keeps them: a directory of PCD tiles and
// pointcloud_map_metadata.yaml, one line a tile giving the lower corner of its square,
//   x_resolution: 20.0
//   y_resolution: 20.0
//   tile_0_0.pcd: [0.0, 0.0]
// A tile holds the points with x_min <= x < x_min + x_resolution (and so for y).
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "ndtloc/core/point_cloud.hpp"

namespace ndtloc::io {

inline constexpr const char* kMapMetadataFile = "pointcloud_map_metadata.yaml";

struct MapTileFile {
  std::string path;             // the PCD, as found (the directory joined to the metadata's name)
  std::int64_t ix = 0, iy = 0;  // its cell: x_min / x_resolution, y_min / y_resolution
};

struct TiledMapMetadata {
  std::string directory;
  double x_resolution = 20, y_resolution = 20;
  std::vector<MapTileFile> tiles;  // in the metadata's order
};

// True for a directory holding pointcloud_map_metadata.yaml.
bool is_tiled_map(const std::string& path);

// DIR/pointcloud_map_metadata.yaml (or the metadata file itself). Throws std::runtime_error naming
// the file and the reason: a resolution missing or not positive, a tile file that does not exist, a
// corner off the resolution grid, two tiles on one cell (overlapping).
TiledMapMetadata read_map_metadata(const std::string& path);
void write_map_metadata(const TiledMapMetadata& metadata);

// Splits a map into square tiles of `size` m (by floor(x / size), floor(y / size); every field
// kept, the points of a tile in their order in the map) written as binary PCDs into `directory`
// with the metadata. Points with a non-finite x or y (or beyond 10^15 tiles) are left out and
// counted in `dropped`.
// `progress(done, total)` is called as tiles are written.
TiledMapMetadata write_map_tiles(const PointCloud& map, double size, const std::string& directory,
                                 std::size_t* dropped = nullptr,
                                 const std::function<void(std::size_t, std::size_t)>& progress = {});

// A map as one cloud of float x, y, z: a PCD file, or every tile of a tiled map's directory in
// metadata order. Throws std::runtime_error naming the file for what does not read.
PointCloud read_map_cloud(const std::string& path);

}  // namespace ndtloc::io
