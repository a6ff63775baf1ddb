#include "ndtloc/io/map_tiles.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <stdexcept>
#include <utility>

#include <yaml-cpp/yaml.h>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"

namespace ndtloc::io {
namespace {

namespace fs = std::filesystem;

std::string metadata_path(const std::string& path) {
  return fs::is_directory(path) ? (fs::path(path) / kMapMetadataFile).string() : path;
}

// The cell of a corner, which must lie on the grid (to a micrometre: the YAML holds decimals).
std::int64_t cell_of(double corner, double resolution, const std::string& file, const std::string& tile, char axis) {
  const double c = corner / resolution;
  const double r = std::round(c);
  if (!std::isfinite(c) || std::abs(c - r) * resolution > 1e-6 || std::abs(r) > 1e12)
    throw std::runtime_error(file + ": " + tile + ": " + axis + "_min " + std::to_string(corner) + " is not a multiple of " +
                             axis + "_resolution " + std::to_string(resolution));
  return static_cast<std::int64_t>(r);
}

}  // namespace

bool is_tiled_map(const std::string& path) {
  std::error_code ec;
  return fs::is_directory(path, ec) && fs::exists(fs::path(path) / kMapMetadataFile, ec);
}

TiledMapMetadata read_map_metadata(const std::string& path) {
  const std::string file = metadata_path(path);
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::BadFile&) {
    throw std::runtime_error(file + ": cannot open the tiled map's metadata");
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  if (!root.IsMap()) throw std::runtime_error(file + ": not a map of x_resolution, y_resolution and tiles");
  TiledMapMetadata m;
  m.directory = fs::path(file).parent_path().string();
  if (m.directory.empty()) m.directory = ".";
  auto resolution = [&](const char* key) {
    const YAML::Node n = root[key];
    double v = 0;
    try {
      if (!n) throw std::runtime_error("missing");
      v = n.as<double>();
    } catch (const std::exception&) {
      throw std::runtime_error(file + ": " + key + " is missing or not a number");
    }
    if (!(v > 0) || !std::isfinite(v)) throw std::runtime_error(file + ": " + key + " must be positive");
    return v;
  };
  m.x_resolution = resolution("x_resolution");
  m.y_resolution = resolution("y_resolution");
  std::map<std::pair<std::int64_t, std::int64_t>, std::string> cells;
  for (const auto& kv : root) {
    const std::string name = kv.first.as<std::string>();
    if (name == "x_resolution" || name == "y_resolution") continue;
    const YAML::Node corner = kv.second;
    double x = 0, y = 0;
    try {
      if (!corner.IsSequence() || corner.size() != 2) throw std::runtime_error("shape");
      x = corner[0].as<double>(), y = corner[1].as<double>();
    } catch (const std::exception&) {
      throw std::runtime_error(file + ": " + name + ": want [x_min, y_min]");
    }
    MapTileFile t;
    t.path = (fs::path(m.directory) / name).string();
    t.ix = cell_of(x, m.x_resolution, file, name, 'x');
    t.iy = cell_of(y, m.y_resolution, file, name, 'y');
    if (!fs::is_regular_file(t.path)) throw std::runtime_error(file + ": names " + name + ", which does not exist (" + t.path + ")");
    const auto [it, fresh] = cells.emplace(std::pair{t.ix, t.iy}, name);
    if (!fresh) throw std::runtime_error(file + ": " + name + " and " + it->second + " overlap (both at [" + std::to_string(x) + ", " +
                                         std::to_string(y) + "])");
    m.tiles.push_back(std::move(t));
  }
  if (m.tiles.empty()) throw std::runtime_error(file + ": no tiles");
  return m;
}

void write_map_metadata(const TiledMapMetadata& m) {
  const std::string file = (fs::path(m.directory) / kMapMetadataFile).string();
  std::ofstream out(file);
  if (!out) throw std::runtime_error(file + ": cannot write");
  char line[512];
  std::snprintf(line, sizeof line, "x_resolution: %.17g\ny_resolution: %.17g\n", m.x_resolution, m.y_resolution);
  out << line;
  for (const MapTileFile& t : m.tiles) {
    std::snprintf(line, sizeof line, "%s: [%.17g, %.17g]\n", fs::path(t.path).filename().string().c_str(),
                  static_cast<double>(t.ix) * m.x_resolution, static_cast<double>(t.iy) * m.y_resolution);
    out << line;
  }
  if (!out.flush()) throw std::runtime_error(file + ": write failed");
}

TiledMapMetadata write_map_tiles(const PointCloud& map, double size, const std::string& directory, std::size_t* dropped,
                                 const std::function<void(std::size_t, std::size_t)>& progress) {
  if (!(size > 0) || !std::isfinite(size)) throw std::invalid_argument("tile size must be positive");
  const std::vector<double> x = column_as_double(map, "x"), y = column_as_double(map, "y");
  if (x.size() != map.size() || y.size() != map.size()) throw std::invalid_argument("the map has no x and y fields");
  std::map<std::pair<std::int64_t, std::int64_t>, std::vector<std::size_t>> cells;  // ordered: row by row
  std::size_t left_out = 0;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const double cx = std::floor(x[i] / size), cy = std::floor(y[i] / size);
    if (!(std::abs(cx) < 1e15) || !(std::abs(cy) < 1e15)) {  // NaN, infinite, or beyond any map
      ++left_out;
      continue;
    }
    cells[{static_cast<std::int64_t>(cx), static_cast<std::int64_t>(cy)}].push_back(i);
  }
  if (dropped) *dropped = left_out;
  std::error_code ec;
  fs::create_directories(directory, ec);
  if (ec) throw std::runtime_error(directory + ": cannot create (" + ec.message() + ")");
  TiledMapMetadata m;
  m.directory = directory;
  m.x_resolution = m.y_resolution = size;
  std::size_t done = 0;
  for (const auto& [cell, indices] : cells) {
    MapTileFile t;
    t.ix = cell.first, t.iy = cell.second;
    t.path = (fs::path(directory) / ("tile_" + std::to_string(t.ix) + "_" + std::to_string(t.iy) + ".pcd")).string();
    write_pcd(t.path, map.select(indices), PcdData::Binary);
    m.tiles.push_back(std::move(t));
    if (progress) progress(++done, cells.size());
  }
  write_map_metadata(m);
  return m;
}

PointCloud read_map_cloud(const std::string& path) {
  if (!is_tiled_map(path)) return with_float_xyz(read_pcd(path));
  const TiledMapMetadata m = read_map_metadata(path);
  std::vector<Eigen::Vector3f> points;
  for (const MapTileFile& t : m.tiles) {
    const auto tile = finite_points(read_pcd(t.path));
    points.insert(points.end(), tile.begin(), tile.end());
  }
  return xyz_cloud(points);
}

}  // namespace ndtloc::io
