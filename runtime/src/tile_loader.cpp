#include "ndtloc/runtime/tile_loader.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <malloc.h>

#include "ndtloc/core/thread_priority.hpp"

namespace ndtloc::runtime {
namespace {

// How far (x, y) is from a tile's square.
double distance_to_tile(const io::CompiledMap& map, const io::CompiledTile& t, const Eigen::Vector2d& p) {
  const double x0 = static_cast<double>(t.ix) * map.settings().tile_x, y0 = static_cast<double>(t.iy) * map.settings().tile_y;
  const double dx = std::max({x0 - p.x(), 0.0, p.x() - (x0 + map.settings().tile_x)});
  const double dy = std::max({y0 - p.y(), 0.0, p.y() - (y0 + map.settings().tile_y)});
  return std::hypot(dx, dy);
}

}  // namespace

std::size_t tile_cost_bytes(const io::CompiledTile& tile, std::size_t levels) {
  std::size_t bytes = tile.bytes(levels);  // its pages, mapped in while it is held
  for (std::size_t l = 0; l < levels; ++l)
    bytes += 2 * NdtMap::max_bytes(tile.voxels[l]) + tile.voxels[l] * sizeof(NdtVoxelRecord);
  return bytes;
}

TilePlan plan_tiles(const io::CompiledMap& map, const Eigen::Vector2d& here, const Eigen::Vector2d& ahead,
                    const TileLoadOptions& options) {
  std::vector<std::pair<double, std::size_t>> reach;
  const auto& tiles = map.tiles();
  for (std::size_t i = 0; i < tiles.size(); ++i) {
    const double d = distance_to_tile(map, tiles[i], here);
    if (d <= options.radius_m || distance_to_tile(map, tiles[i], ahead) <= options.radius_m) reach.push_back({d, i});
  }
  std::sort(reach.begin(), reach.end());
  TilePlan plan;
  plan.in_reach = reach.size();
  const std::size_t budget = options.max_memory_mb * std::size_t{1024 * 1024};
  const std::size_t levels = map.settings().resolutions.size();
  for (const auto& [d, i] : reach) {
    const std::size_t cost = tile_cost_bytes(tiles[i], levels);
    if (budget > 0 && plan.bytes + cost > budget) break;  // the farthest go first
    plan.tiles.push_back(i);
    plan.bytes += cost;
  }
  return plan;
}

struct TileLoader::Impl {
  std::shared_ptr<const io::CompiledMap> map;
  TileLoadOptions options;
  std::function<void(TileSet)> deliver;

  mutable std::mutex mutex;
  std::condition_variable wake;
  mutable std::condition_variable idle;
  std::optional<std::pair<Eigen::Vector2d, Eigen::Vector2d>> wanted;  // here, velocity
  std::optional<Eigen::Vector2d> center;                              // of the last set asked for
  bool stopping = false;
  std::atomic<bool> loading{false};
  std::atomic<bool> matcher_busy{false};
  TileLoaderStatistics stats;
  std::thread thread;

  // The loader's own: the tiles whose checksum passed, those refused, the sets handed over (freed
  // here, not on the matcher's thread).
  std::set<std::size_t> verified, refused;
  std::set<std::size_t> held;  // the last set's tiles: their pages stay mapped in
  std::deque<NdtPyramid> handed;

  // Waits while a scan is matched (at most kMaxYield): the loader's next step goes in a gap.
  void yield() const {
    const auto until = std::chrono::steady_clock::now() + kMaxYield;
    while (matcher_busy.load(std::memory_order_acquire) && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::microseconds(250));
  }

  // A set is read afresh from the mapping every time (decoding a held tile's mapped pages again is
  // cheaper than keeping its records), so the loader holds no records between sets: its memory is
  // two sets' maps, the records of the one being put together and the held tiles' mapped pages.
  TileSet assemble(const Eigen::Vector2d& here, const Eigen::Vector2d& ahead) {
    const auto t0 = std::chrono::steady_clock::now();
    const TilePlan plan = plan_tiles(*map, here, ahead, options);
    TileSet set;
    set.center = here, set.bytes = plan.bytes, set.in_reach = plan.in_reach;
    const std::size_t levels = map->settings().resolutions.size();
    std::vector<std::vector<NdtVoxelRecord>> records(levels);
    for (std::size_t l = 0; l < levels; ++l) {
      std::size_t n = 0;
      for (const std::size_t i : plan.tiles) n += map->tiles()[i].voxels[l];
      records[l].reserve(n);
    }
    std::size_t read = 0;
    std::vector<std::string> errors;
    for (const std::size_t i : plan.tiles) {
      if (refused.count(i)) continue;
      yield();
      try {
        const bool fresh = verified.insert(i).second;
        map->append(i, records, fresh);
        read += fresh;
      } catch (const std::runtime_error& e) {
        // A damaged tile: refused once, said once; the rest of the map is used. What it appended
        // before the checksum failed is nothing (the check comes first).
        verified.erase(i);
        refused.insert(i);
        errors.emplace_back(e.what());
        std::fprintf(stderr, "ndtloc: %s; the tile is left out\n", e.what());
        continue;
      }
      set.tiles.push_back(i);
    }
    // Tiles that left the set let go of their pages; those kept are read again without a fault.
    std::set<std::size_t> now(set.tiles.begin(), set.tiles.end());
    yield();
    for (const std::size_t i : held)
      if (!now.count(i)) map->release(i);
    held = std::move(now);
    for (std::size_t l = 0; l < levels; ++l) {
      NdtMapOptions o = map->settings().level_options(l);
      o.kdtree = options.kdtree;
      yield();
      set.maps.levels.push_back(NdtMap::from_records(std::move(records[l]), o));
    }
    set.build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    std::lock_guard lock(mutex);
    ++stats.sets;
    stats.tiles_read += read;
    stats.tiles_held = set.tiles.size();
    stats.tiles_in_reach = plan.in_reach;
    stats.refused = refused.size();
    stats.peak_bytes = std::max(stats.peak_bytes, plan.bytes);
    stats.max_build_ms = std::max(stats.max_build_ms, set.build_ms);
    for (auto& e : errors) stats.errors.push_back(std::move(e));
    return set;
  }

  void loop() {
    lower_this_thread_priority();  // a set is wanted seconds before it is needed
    for (;;) {
      std::unique_lock lock(mutex);
      wake.wait(lock, [&] { return stopping || wanted.has_value(); });
      if (stopping) return;
      const auto [here, velocity] = *wanted;
      wanted.reset();
      lock.unlock();
      // The set before the one in use is freed here, before the next is put together, and not on
      // the matcher's thread: two sets at most, the one in use and the one being built.
      yield();
      while (handed.size() > 1) handed.pop_front();
      TileSet set = assemble(here, here + velocity * options.prefetch_s);
      handed.push_back(set.maps);
      yield();
      deliver(std::move(set));
      // The sets let go of were freed into this thread's malloc arena: back to the system, or the
      // process keeps the high-water mark of every set it ever assembled.
      yield();
      ::malloc_trim(0);
      lock.lock();
      if (!wanted) loading = false;
      idle.notify_all();
    }
  }
};

TileLoader::TileLoader(std::shared_ptr<const io::CompiledMap> map, TileLoadOptions options, std::function<void(TileSet)> deliver)
    : impl_(std::make_unique<Impl>()) {
  if (!(options.radius_m > 0)) throw std::invalid_argument("map.tiles.radius_m must be positive");
  if (!(options.update_distance_m > 0)) throw std::invalid_argument("map.tiles.update_distance_m must be positive");
  if (!(options.prefetch_s >= 0)) throw std::invalid_argument("map.tiles.prefetch_s must not be negative");
  impl_->map = std::move(map);
  impl_->options = options;
  impl_->deliver = std::move(deliver);
  impl_->thread = std::thread([this] { impl_->loop(); });
}

TileLoader::~TileLoader() {
  {
    std::lock_guard lock(impl_->mutex);
    impl_->stopping = true;
  }
  impl_->wake.notify_all();
  impl_->thread.join();
}

TileSet TileLoader::load_now(const Eigen::Vector2d& here) {
  // Before the loader's thread is asked for anything: the records are the caller's to touch now.
  {
    std::lock_guard lock(impl_->mutex);
    impl_->center = here;
  }
  TileSet set = impl_->assemble(here, here);
  impl_->handed.push_back(set.maps);
  return set;
}

void TileLoader::update(const Eigen::Vector2d& here, const Eigen::Vector2d& velocity) {
  Impl& s = *impl_;
  {
    std::lock_guard lock(s.mutex);
    if (s.center && (here - *s.center).norm() < s.options.update_distance_m) return;
    s.center = here;
    s.wanted = {here, velocity};
    s.loading = true;
  }
  s.wake.notify_one();
}

TileLoaderStatistics TileLoader::statistics() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->stats;
}

bool TileLoader::loading() const { return impl_->loading; }

void TileLoader::matching(bool busy) { impl_->matcher_busy.store(busy, std::memory_order_release); }

void TileLoader::wait() const {
  std::unique_lock lock(impl_->mutex);
  impl_->idle.wait(lock, [&] { return !impl_->loading || impl_->stopping; });
}

const io::CompiledMap& TileLoader::map() const { return *impl_->map; }

}  // namespace ndtloc::runtime
