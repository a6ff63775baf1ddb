// MAP.ndt: an NDT map compiled per tile, so that a tile becomes usable by an index insert, not a
// fit of its points. Version 1, little-endian, every part checksummed (CRC-32, IEEE):
//
//   header, 160 bytes at 0
//     0  char[8]  magic "NDTLOCMP"
//     8  u32      version (1)
//    12  u32      header bytes (160)
//    16  f64      tile size in x, m      24  f64  tile size in y, m
//    32  u32      levels (1..8)          36  u32  min_points
//    40  f64      eigenvalue_ratio
//    48  f64[8]   the levels' resolutions, coarsest first (unused ones 0)
//   112  u64      tiles                 120  u64  index offset
//   128  u32      index CRC-32         132  u32  reserved (0)
//   136  u64      points compiled      144  u64  file bytes
//   152  u32      reserved (0)         156  u32  CRC-32 of bytes 0..155
//   tile blocks: a tile's voxels, level after level, sorted by key within a level; a voxel is 180
//     bytes: u64 key (ndtloc::voxel_key), u32 points, f64[3] mean, f64[9] covariance and f64[9]
//     its inverse, column-major (as Eigen holds them: the bits of the fit, not a symmetrised copy)
//   index at its offset, 64 bytes a tile, sorted by (ix, iy):
//     i64 ix, i64 iy (the tile holds x in [ix, ix + 1) * tile size, so for y), u64 block offset,
//     u32[8] voxels per level, u32 block CRC-32, u32 points
//
// A tile's size is a whole multiple of every level's resolution, so voxels never straddle tiles and
// the tiles' voxels together are exactly the voxels of the whole map built at once.
#pragma once

#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "ndtloc/core/ndt_map.hpp"

namespace ndtloc::io {

inline constexpr std::uint32_t kCompiledMapVersion = 1;
inline constexpr std::size_t kCompiledMapMaxLevels = 8;
inline constexpr std::size_t kCompiledVoxelBytes = 180;

struct CompiledMapSettings {
  double tile_x = 20, tile_y = 20;
  std::vector<double> resolutions;  // coarsest first
  std::uint32_t min_points = 6;
  double eigenvalue_ratio = 0.01;
  NdtMapOptions level_options(std::size_t level) const;
  friend bool operator==(const CompiledMapSettings&, const CompiledMapSettings&) = default;
};

struct CompiledTile {
  std::int64_t ix = 0, iy = 0;
  std::uint64_t offset = 0;
  std::array<std::uint32_t, kCompiledMapMaxLevels> voxels{};
  std::uint32_t crc = 0, points = 0;
  std::uint64_t bytes(std::size_t levels) const;
};

// Writes a compiled map tile by tile (each tile's voxels are in memory only while it is added).
class CompiledMapWriter {
 public:
  // Throws std::runtime_error when the file cannot be created, std::invalid_argument for settings
  // that cannot be compiled (no level, more than 8, a tile size that is not a multiple of each).
  CompiledMapWriter(const std::string& path, CompiledMapSettings settings);
  ~CompiledMapWriter();
  CompiledMapWriter(const CompiledMapWriter&) = delete;
  CompiledMapWriter& operator=(const CompiledMapWriter&) = delete;
  // One tile's voxels per level (any order) and the points they came from. A tile twice throws.
  void add(std::int64_t ix, std::int64_t iy, std::span<const std::vector<NdtVoxelRecord>> levels, std::uint32_t points);
  // A tile's block as another compiled map of the same settings has it (map merge: no decoding).
  void add_block(const CompiledTile& tile, std::span<const std::byte> block);
  // Writes the index and the header. Without it the file is refused when read.
  void finish();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A compiled map, memory-mapped: the index is read and checked at open, a tile's voxels when asked.
class CompiledMap {
 public:
  // Throws std::runtime_error naming the file and what is wrong: not a compiled map, another
  // version, a damaged header or index, blocks outside the file.
  explicit CompiledMap(const std::string& path);
  ~CompiledMap();
  CompiledMap(CompiledMap&&) noexcept;
  CompiledMap& operator=(CompiledMap&&) noexcept;

  const std::string& path() const;
  const CompiledMapSettings& settings() const;
  const std::vector<CompiledTile>& tiles() const;
  std::uint64_t points() const;
  // The tile holding (x, y), or -1.
  std::int64_t find(std::int64_t ix, std::int64_t iy) const;
  // A tile's voxels, level by level. Throws std::runtime_error naming the file and the tile when
  // its block's checksum is wrong.
  std::vector<std::vector<NdtVoxelRecord>> read(std::size_t tile) const;
  // The same, appended to `levels` (one vector a level); `verify` false skips the checksum of a
  // tile that passed it before (the bytes of a read-only mapping do not change).
  void append(std::size_t tile, std::vector<std::vector<NdtVoxelRecord>>& levels, bool verify = true) const;
  // Lets go of a tile's pages (a tile no longer held): the bytes stay in the file and the page
  // cache, the process's resident memory does not keep them.
  void release(std::size_t tile) const;
  // The raw block (for map merge), checked.
  std::span<const std::byte> block(std::size_t tile) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// True when the file starts with the compiled map's magic.
bool is_compiled_map(const std::string& path);

// Compiles a map: a PCD file (cut into tiles of the settings' size) or a tiled map's directory (its
// own tile size; a point in a tile file that lies in a neighbouring tile is compiled there). Every
// tile is fitted on its own, the voxels of a level from the points in that tile, so a tile's voxels
// are the whole map's. `part`/`parts`: only that share of the tile columns (for parallel
// processes, joined by merge_compiled_maps). Returns the points compiled. Throws std::runtime_error
// naming the file for what does not read or write.
struct CompileProgress {
  std::size_t tiles_done = 0, tiles = 0;
};
std::uint64_t compile_map(const std::string& map, CompiledMapSettings settings, const std::string& out,
                          std::size_t part = 0, std::size_t parts = 1,
                          const std::function<void(const CompileProgress&)>& progress = {});
// Joins compiled maps of the same settings (the parts of one compile) into one, copying their blocks
// unchanged. Throws std::runtime_error for other settings, or a tile in two of them.
void merge_compiled_maps(std::span<const std::string> parts, const std::string& out);

// The whole map at each level, from every tile (all levels, coarsest first).
std::vector<NdtMap> read_compiled_levels(const CompiledMap& map);

}  // namespace ndtloc::io
