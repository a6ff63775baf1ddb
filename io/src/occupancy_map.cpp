#include "ndtloc/io/occupancy_map.hpp"

#include <cctype>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/map_tiles.hpp"

namespace ndtloc::io {
namespace fs = std::filesystem;
namespace {

[[noreturn]] void fail(const std::string& file, const std::string& why) { throw std::runtime_error(file + ": " + why); }

// A PGM image: values row by row from the top, and their maxval.
struct Pgm {
  int width = 0, height = 0;
  int maxval = 0;
  std::vector<std::uint16_t> values;
};

Pgm read_pgm(const std::string& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) fail(path, "cannot open the map image (not a file)");
  std::ifstream in(path, std::ios::binary);
  if (!in) fail(path, "cannot open the map image");
  const std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::size_t at = 0;
  if (bytes.size() < 2 || bytes[0] != 'P' || (bytes[1] != '5' && bytes[1] != '2'))
    fail(path, "not a PGM image (P5 or P2); map_server's other image formats are not read");
  const bool binary = bytes[1] == '5';
  at = 2;
  // Header tokens: whitespace and '#' comments between them.
  auto token = [&]() -> long long {
    for (;;) {
      while (at < bytes.size() && std::isspace(static_cast<unsigned char>(bytes[at]))) ++at;
      if (at < bytes.size() && bytes[at] == '#') {
        while (at < bytes.size() && bytes[at] != '\n') ++at;
        continue;
      }
      break;
    }
    if (at >= bytes.size() || !std::isdigit(static_cast<unsigned char>(bytes[at]))) fail(path, "the PGM header is cut short or not numbers");
    long long v = 0;
    while (at < bytes.size() && std::isdigit(static_cast<unsigned char>(bytes[at]))) {
      v = v * 10 + (bytes[at++] - '0');
      if (v > 1'000'000'000) fail(path, "a PGM header number out of range");
    }
    return v;
  };
  Pgm p;
  const long long w = token(), h = token(), maxval = token();
  if (w <= 0 || h <= 0 || w * h > (1LL << 31)) fail(path, "a PGM of " + std::to_string(w) + " x " + std::to_string(h) + " pixels");
  if (maxval <= 0 || maxval > 65535) fail(path, "a PGM maxval of " + std::to_string(maxval) + " (1..65535)");
  p.width = static_cast<int>(w), p.height = static_cast<int>(h), p.maxval = static_cast<int>(maxval);
  const std::size_t n = static_cast<std::size_t>(w * h);
  if (binary) {
    ++at;  // the single whitespace byte after maxval
    const std::size_t bytes_per = maxval > 255 ? 2 : 1;
    if (bytes.size() < at || bytes.size() - at < n * bytes_per)
      fail(path, "the PGM is truncated: " + std::to_string(n) + " pixels of " + std::to_string(bytes_per) +
                     " bytes need " + std::to_string(n * bytes_per) + " bytes after the header, " +
                     std::to_string(bytes.size() < at ? 0 : bytes.size() - at) + " are there");
    p.values.resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      const auto b = [&](std::size_t k) { return static_cast<unsigned char>(bytes[at + k]); };
      p.values[i] = bytes_per == 2 ? static_cast<std::uint16_t>(b(2 * i) << 8 | b(2 * i + 1)) : b(i);  // big-endian
    }
  } else {
    if (n > bytes.size() - at) fail(path, "the PGM is truncated: " + std::to_string(n) + " pixels in " + std::to_string(bytes.size()) + " bytes");
    p.values.reserve(n);
    for (std::size_t i = 0; i < n; ++i) p.values.push_back(static_cast<std::uint16_t>(token()));
  }
  for (const std::uint16_t v : p.values)
    if (v > p.maxval) fail(path, "a pixel value " + std::to_string(v) + " above the maxval " + std::to_string(p.maxval));
  return p;
}

}  // namespace

OccupancyMap read_occupancy_map(const std::string& yaml_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    fail(yaml_path, "cannot open the occupancy map");
  } catch (const YAML::Exception& e) {
    fail(yaml_path, e.what());
  }
  if (!root.IsMap()) fail(yaml_path, "an occupancy map is a mapping (image, resolution, origin, ...)");
  OccupancyMap m;
  OccupancyGrid& g = m.grid;
  auto number = [&](const char* key, bool required, double fallback) {
    const YAML::Node n = root[key];
    if (!n) {
      if (required) fail(yaml_path, std::string(key) + " is missing");
      return fallback;
    }
    double v = 0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(yaml_path, std::string(key) + " is not a number");
    }
    if (!std::isfinite(v)) fail(yaml_path, std::string(key) + " is not finite");
    return v;
  };
  try {
    if (!root["image"]) fail(yaml_path, "image is missing");
    m.image = root["image"].as<std::string>();
    const YAML::Node origin = root["origin"];
    if (!origin) fail(yaml_path, "origin is missing");
    if (!origin.IsSequence() || origin.size() != 3) fail(yaml_path, "origin is not [x, y, yaw]");
    g.origin = {origin[0].as<double>(), origin[1].as<double>()};
    g.yaw = origin[2].as<double>();
    if (!g.origin.allFinite() || !std::isfinite(g.yaw)) fail(yaml_path, "origin is not finite");
    if (const YAML::Node n = root["negate"]) {
      const std::string v = n.as<std::string>();
      if (v == "0" || v == "false") m.negate = false;
      else if (v == "1" || v == "true") m.negate = true;
      else fail(yaml_path, "negate is " + v + " (0 or 1)");
    }
    if (const YAML::Node n = root["mode"]) m.mode = n.as<std::string>();
  } catch (const YAML::Exception& e) {
    fail(yaml_path, std::string("image, origin, negate or mode: ") + e.what());
  }
  g.resolution = number("resolution", true, 0);
  if (!(g.resolution > 0)) fail(yaml_path, "resolution must be positive");
  m.occupied_thresh = number("occupied_thresh", false, m.occupied_thresh);
  m.free_thresh = number("free_thresh", false, m.free_thresh);
  if (m.occupied_thresh < 0 || m.occupied_thresh > 1 || m.free_thresh < 0 || m.free_thresh > 1)
    fail(yaml_path, "occupied_thresh and free_thresh are fractions (0..1)");
  if (m.mode != "trinary" && m.mode != "scale" && m.mode != "raw")
    fail(yaml_path, "mode " + m.mode + " is none of trinary, scale, raw");

  fs::path image = m.image;
  if (image.is_relative()) image = fs::path(yaml_path).parent_path() / image;
  const Pgm pgm = read_pgm(image.string());
  g.width = pgm.width, g.height = pgm.height;
  g.cells.resize(pgm.values.size());
  for (int row = 0; row < g.height; ++row)
    for (int col = 0; col < g.width; ++col) {
      // The image's top row is the map's last.
      const std::uint16_t v = pgm.values[static_cast<std::size_t>(g.height - 1 - row) * g.width + col];
      std::int8_t& cell = g.cells[static_cast<std::size_t>(row) * g.width + col];
      if (m.mode == "raw") {
        cell = v <= 100 ? static_cast<std::int8_t>(v) : std::int8_t{-1};
        continue;
      }
      const double shade = static_cast<double>(v) / pgm.maxval;
      const double occupancy = m.negate ? shade : 1.0 - shade;
      if (occupancy > m.occupied_thresh) cell = 100;
      else if (occupancy < m.free_thresh) cell = 0;
      else if (m.mode == "scale")
        cell = static_cast<std::int8_t>(1 + 98 * (occupancy - m.free_thresh) / (m.occupied_thresh - m.free_thresh));
      else cell = -1;
    }
  return m;
}

void write_occupancy_map(const std::string& yaml_path, const OccupancyMap& m) {
  const OccupancyGrid& g = m.grid;
  if (g.width <= 0 || g.height <= 0 || g.cells.size() != static_cast<std::size_t>(g.width) * g.height)
    throw std::invalid_argument(yaml_path + ": an occupancy map of " + std::to_string(g.cells.size()) + " cells for " +
                                std::to_string(g.width) + " x " + std::to_string(g.height));
  const fs::path yaml(yaml_path);
  const std::string image = m.image.empty() ? yaml.stem().string() + ".pgm" : m.image;
  const fs::path image_path = fs::path(image).is_relative() ? yaml.parent_path() / image : fs::path(image);
  {
    std::ofstream out(image_path, std::ios::binary);
    out << "P5\n# ndtloc occupancy map\n" << g.width << ' ' << g.height << "\n255\n";
    std::string row(static_cast<std::size_t>(g.width), '\0');
    for (int r = g.height - 1; r >= 0; --r) {
      for (int c = 0; c < g.width; ++c) {
        const std::int8_t v = g.at(c, r);
        const int shade = v == 100 ? 0 : v == 0 ? 254 : 205;
        row[static_cast<std::size_t>(c)] = static_cast<char>(m.negate ? 255 - shade : shade);
      }
      out.write(row.data(), static_cast<std::streamsize>(row.size()));
    }
    if (!out) throw std::runtime_error(image_path.string() + ": cannot write the map image");
  }
  std::ofstream out(yaml_path);
  out.precision(17);
  out << "image: " << image << "\nmode: trinary\nresolution: " << g.resolution << "\norigin: [" << g.origin.x() << ", "
      << g.origin.y() << ", " << g.yaw << "]\nnegate: " << (m.negate ? 1 : 0)
      << "\noccupied_thresh: " << m.occupied_thresh << "\nfree_thresh: " << m.free_thresh << "\n";
  if (!out) throw std::runtime_error(yaml_path + ": cannot write the occupancy map");
}

std::vector<Eigen::Vector2f> read_planar_map_points(const std::string& path, double z_min, double z_max) {
  const std::string ext = fs::path(path).extension().string();
  if (ext == ".yaml" || ext == ".yml") {
    const OccupancyMap m = read_occupancy_map(path);
    std::vector<Eigen::Vector2f> points = occupied_surface_points(m.grid);
    if (points.empty()) fail(path, "no occupied cell in the occupancy map");
    return points;
  }
  if (!(z_min <= z_max)) fail(path, "the slice z_min " + std::to_string(z_min) + " .. z_max " + std::to_string(z_max) + " is empty");
  std::vector<Eigen::Vector2f> points;
  for (const Eigen::Vector3f& p : finite_points(read_map_cloud(path)))
    if (p.z() >= z_min && p.z() <= z_max) points.emplace_back(p.x(), p.y());
  if (points.empty())
    fail(path, "no point with " + std::to_string(z_min) + " <= z <= " + std::to_string(z_max) + " (the slice for the 2-D map)");
  return points;
}

}  // namespace ndtloc::io
