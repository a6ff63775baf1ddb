// map compile: tiles fitted one by one, written as they are done.
#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

#include <tbb/parallel_for.h>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/compiled_map.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/pcd.hpp"

namespace ndtloc::io {
namespace {

using Cell = std::pair<std::int64_t, std::int64_t>;

std::int64_t floor_div(std::int64_t a, std::int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }

// The tile of a point at one level: the tile of its voxel, computed as NdtMap::build computes the
// voxel (floor of x times the inverse resolution), so no voxel is cut by a tile's edge.
struct LevelGrid {
  double inv_resolution;
  std::int64_t per_tile_x, per_tile_y;  // voxels along a tile
  // As NdtMap::build: a point outside the voxel keys' range is in no voxel.
  bool in_range(const Eigen::Vector3f& p) const {
    constexpr double limit = static_cast<double>(kVoxelAxisLimit - 1);
    return std::abs(p.x() * inv_resolution) < limit && std::abs(p.y() * inv_resolution) < limit &&
           std::abs(p.z() * inv_resolution) < limit;
  }
  Cell cell(const Eigen::Vector3f& p) const {
    const auto vx = static_cast<std::int64_t>(std::floor(static_cast<double>(p.x()) * inv_resolution));
    const auto vy = static_cast<std::int64_t>(std::floor(static_cast<double>(p.y()) * inv_resolution));
    return {floor_div(vx, per_tile_x), floor_div(vy, per_tile_y)};
  }
};

std::vector<LevelGrid> grids_of(const CompiledMapSettings& s) {
  std::vector<LevelGrid> g;
  for (const double r : s.resolutions)
    g.push_back({1.0 / r, std::llround(s.tile_x / r), std::llround(s.tile_y / r)});
  return g;
}

// Every voxel of one tile at every level, from the points that fall in it.
std::vector<std::vector<NdtVoxelRecord>> fit_tile(const Cell& cell, std::span<const std::vector<Eigen::Vector3f>* const> sources,
                                                  const std::vector<LevelGrid>& grids, const CompiledMapSettings& s,
                                                  std::uint32_t& points) {
  std::vector<std::vector<NdtVoxelRecord>> levels(grids.size());
  std::vector<Eigen::Vector3f> mine;
  for (std::size_t l = 0; l < grids.size(); ++l) {
    mine.clear();
    for (const auto* src : sources)
      for (const Eigen::Vector3f& p : *src)
        if (grids[l].in_range(p) && grids[l].cell(p) == cell) mine.push_back(p);
    if (l + 1 == grids.size()) points = static_cast<std::uint32_t>(mine.size());
    const NdtMap map = NdtMap::build(PointView(mine), s.level_options(l));
    levels[l].reserve(map.size());
    for (std::size_t v = 0; v < map.size(); ++v) levels[l].push_back(map.record(v));
  }
  return levels;
}

// Which columns a part compiles: a contiguous share of them, in order.
std::pair<std::int64_t, std::int64_t> column_share(std::vector<std::int64_t> columns, std::size_t part, std::size_t parts) {
  std::sort(columns.begin(), columns.end());
  columns.erase(std::unique(columns.begin(), columns.end()), columns.end());
  const std::size_t n = columns.size(), b = part * n / parts, e = (part + 1) * n / parts;
  if (b >= e) return {1, 0};  // nothing
  return {columns[b], columns[e - 1]};
}

}  // namespace

std::uint64_t compile_map(const std::string& map, CompiledMapSettings settings, const std::string& out, std::size_t part,
                          std::size_t parts, const std::function<void(const CompileProgress&)>& progress) {
  if (parts < 1 || part >= parts) throw std::invalid_argument("part " + std::to_string(part + 1) + " of " + std::to_string(parts));
  const bool tiled = is_tiled_map(map);
  TiledMapMetadata meta;
  if (tiled) {
    meta = read_map_metadata(map);
    settings.tile_x = meta.x_resolution, settings.tile_y = meta.y_resolution;
  }
  CompiledMapWriter writer(out, settings);  // checks the settings
  const std::vector<LevelGrid> grids = grids_of(settings);
  CompileProgress said;
  std::uint64_t points = 0;
  // Tiles of one column are fitted in parallel and written in order.
  auto column = [&](const std::vector<Cell>& cells, const std::function<std::vector<const std::vector<Eigen::Vector3f>*>(const Cell&)>& sources) {
    std::vector<std::vector<std::vector<NdtVoxelRecord>>> fitted(cells.size());
    std::vector<std::uint32_t> counts(cells.size());
    std::vector<std::vector<const std::vector<Eigen::Vector3f>*>> src(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) src[i] = sources(cells[i]);
    tbb::parallel_for(std::size_t{0}, cells.size(), [&](std::size_t i) { fitted[i] = fit_tile(cells[i], src[i], grids, settings, counts[i]); });
    for (std::size_t i = 0; i < cells.size(); ++i) {
      bool any = false;
      for (const auto& l : fitted[i]) any = any || !l.empty();
      if (any) writer.add(cells[i].first, cells[i].second, fitted[i], counts[i]);
      points += counts[i];  // a tile too sparse for any Gaussian is compiled to nothing
      ++said.tiles_done;
    }
    if (progress) progress(said);
  };

  if (!tiled) {
    // One file: cut into tiles here. Every tile any level puts a point in, column by column.
    const std::vector<Eigen::Vector3f> all = finite_points(read_pcd(map));
    std::map<std::int64_t, std::map<std::int64_t, std::vector<Eigen::Vector3f>>> columns;  // x, y: points (map order)
    for (const Eigen::Vector3f& p : all) {
      if (!grids.back().in_range(p)) continue;
      const Cell c = grids.back().cell(p);
      columns[c.first][c.second].push_back(p);
    }
    // Coarser levels may put a point in a neighbouring tile: their points reach the next tiles too.
    std::vector<std::int64_t> xs;
    for (const auto& [x, col] : columns) xs.push_back(x);
    const auto [lo, hi] = column_share(xs, part, parts);
    for (const auto& [x, col] : columns) said.tiles += (x >= lo && x <= hi) ? col.size() : 0;
    static const std::vector<Eigen::Vector3f> none;
    auto at = [&](std::int64_t x, std::int64_t y) -> const std::vector<Eigen::Vector3f>* {
      const auto c = columns.find(x);
      if (c == columns.end()) return &none;
      const auto t = c->second.find(y);
      return t == c->second.end() ? &none : &t->second;
    };
    for (const auto& [x, col] : columns) {
      if (x < lo || x > hi) continue;
      std::vector<Cell> cells;
      for (const auto& [y, pts] : col) cells.push_back({x, y});
      column(cells, [&](const Cell& c) {
        std::vector<const std::vector<Eigen::Vector3f>*> s;
        for (std::int64_t dx = -1; dx <= 1; ++dx)
          for (std::int64_t dy = -1; dy <= 1; ++dy) s.push_back(at(c.first + dx, c.second + dy));
        return s;
      });
    }
  } else {
    // A directory: files decoded as their column comes near, let go of once it has passed.
    std::map<Cell, std::size_t> file_of;
    std::vector<std::int64_t> xs;
    for (std::size_t i = 0; i < meta.tiles.size(); ++i) file_of[{meta.tiles[i].ix, meta.tiles[i].iy}] = i, xs.push_back(meta.tiles[i].ix);
    const auto [lo, hi] = column_share(xs, part, parts);
    std::map<std::int64_t, std::vector<Cell>> columns;
    for (const auto& [c, i] : file_of)
      if (c.first >= lo && c.first <= hi) columns[c.first].push_back(c);
    for (const auto& [x, cells] : columns) said.tiles += cells.size();
    std::map<Cell, std::vector<Eigen::Vector3f>> decoded;
    for (const auto& [x, cells] : columns) {
      for (auto it = decoded.begin(); it != decoded.end();) it = it->first.first < x - 1 ? decoded.erase(it) : std::next(it);
      auto load = [&](const Cell& c) -> const std::vector<Eigen::Vector3f>* {
        const auto f = file_of.find(c);
        if (f == file_of.end()) return nullptr;
        auto d = decoded.find(c);
        if (d == decoded.end()) d = decoded.emplace(c, finite_points(read_pcd(meta.tiles[f->second].path))).first;
        return &d->second;
      };
      column(cells, [&](const Cell& c) {
        // In the metadata's order, as the directory read as one map has them.
        std::vector<std::pair<std::size_t, const std::vector<Eigen::Vector3f>*>> s;
        for (std::int64_t dx = -1; dx <= 1; ++dx)
          for (std::int64_t dy = -1; dy <= 1; ++dy)
            if (const auto* p = load({c.first + dx, c.second + dy})) s.push_back({file_of[{c.first + dx, c.second + dy}], p});
        std::sort(s.begin(), s.end());
        std::vector<const std::vector<Eigen::Vector3f>*> r;
        for (const auto& e : s) r.push_back(e.second);
        return r;
      });
    }
  }
  writer.finish();
  return points;
}

void merge_compiled_maps(std::span<const std::string> parts, const std::string& out) {
  if (parts.empty()) throw std::invalid_argument("nothing to merge");
  std::vector<CompiledMap> maps;
  for (const auto& p : parts) maps.emplace_back(p);
  for (const auto& m : maps)
    if (!(m.settings() == maps.front().settings()))
      throw std::runtime_error(m.path() + ": compiled with other settings than " + maps.front().path());
  CompiledMapWriter writer(out, maps.front().settings());
  for (const auto& m : maps)
    for (std::size_t i = 0; i < m.tiles().size(); ++i) {
      try {
        writer.add_block(m.tiles()[i], m.block(i));
      } catch (const std::invalid_argument& e) {
        throw std::runtime_error(m.path() + ": " + e.what());
      }
    }
  writer.finish();
}

}  // namespace ndtloc::io
