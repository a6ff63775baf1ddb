// The tiles of a compiled map (MAP.ndt) around the vehicle: planned within a radius of where it is
// and of where it will be, nearest first, within a memory budget; read and indexed on a thread of
// its own at a low priority (nice 10), and handed over as a whole new map between scans (the matcher never
// waits for it and never frees a map).
#pragma once

#include <chrono>
#include <cstddef>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/io/compiled_map.hpp"

namespace ndtloc::runtime {

struct TileLoadOptions {
  double radius_m = 150;            // map.tiles.radius_m: tiles whose square comes this close
  double update_distance_m = 20;    // map.tiles.update_distance_m: a new set once the car has moved this far
  double prefetch_s = 3;            // map.tiles.prefetch_s: also the tiles around where it will be in this time
  std::size_t max_memory_mb = 0;    // map.max_memory_mb: the loader's maps (two sets and the one read) stay below (0: no limit)
  bool kdtree = true;               // the sets' kd-trees (only the RADIUS search needs them; the session says)
};

// What a held tile costs: its maps at every level (twice: the set in use and the next one), its
// records while a set is put together (the loader keeps none between sets) and its mapped pages.
std::size_t tile_cost_bytes(const io::CompiledTile& tile, std::size_t levels);

struct TilePlan {
  std::vector<std::size_t> tiles;   // indices into the map's tiles, nearest first
  std::size_t bytes = 0;            // their cost
  std::size_t in_reach = 0;         // tiles within reach, held or not (the budget leaves the farthest out)
};
// The tiles within reach of `here` or of `ahead`, nearest to `here` first, as many as the budget
// holds.
TilePlan plan_tiles(const io::CompiledMap& map, const Eigen::Vector2d& here, const Eigen::Vector2d& ahead,
                    const TileLoadOptions& options);

// A set of tiles as one map.
struct TileSet {
  NdtPyramid maps;
  std::vector<std::size_t> tiles;
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  std::size_t bytes = 0;            // planned cost
  std::size_t in_reach = 0;
  double build_ms = 0;              // reading the new tiles and indexing the set
};

struct TileLoaderStatistics {
  std::size_t sets = 0, tiles_read = 0 /* first reads, checksum checked */, tiles_held = 0, tiles_in_reach = 0, refused = 0;
  std::size_t peak_bytes = 0;       // the largest planned cost
  double max_build_ms = 0;
  std::vector<std::string> errors;  // tiles refused (a wrong checksum), each once
};

class TileLoader {
 public:
  // `deliver` is called on the loader's thread with each new set. Throws std::invalid_argument for
  // options that cannot be planned (a radius that is not positive).
  TileLoader(std::shared_ptr<const io::CompiledMap> map, TileLoadOptions options, std::function<void(TileSet)> deliver);
  ~TileLoader();
  TileLoader(const TileLoader&) = delete;
  TileLoader& operator=(const TileLoader&) = delete;

  // The set around a position, put together on the caller's thread (the start, before any scan).
  TileSet load_now(const Eigen::Vector2d& here);
  // Where the car is and how fast it goes (map frame), from any thread: never waits. A new set is
  // put together when it has moved update_distance_m from the last set's centre.
  void update(const Eigen::Vector2d& here, const Eigen::Vector2d& velocity);
  TileLoaderStatistics statistics() const;
  // The matcher says when it is matching a scan (any thread, never waits): the loader's work
  // (reading tiles, indexing, freeing the set before) waits for the gaps between scans, up to
  // kMaxYield at a time, so the two do not compete for the cores, caches and TLB.
  void matching(bool busy);
  static constexpr std::chrono::milliseconds kMaxYield{30};
  // A set asked for and not yet handed over.
  bool loading() const;
  // Until the set asked for is handed over (a replay as fast as possible: the same sets at the same
  // scans on any machine).
  void wait() const;
  const io::CompiledMap& map() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ndtloc::runtime
