#include "ndtloc/runtime/map_datum.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include <GeographicLib/LocalCartesian.hpp>
#include <yaml-cpp/yaml.h>

namespace ndtloc::runtime {

GeoPoint wgs84_of_enu(const GeoPoint& origin, const Eigen::Vector3d& enu) {
  const GeographicLib::LocalCartesian frame(origin.latitude, origin.longitude, origin.altitude);
  GeoPoint p;
  frame.Reverse(enu.x(), enu.y(), enu.z(), p.latitude, p.longitude, p.altitude);
  return p;
}

Eigen::Vector3d enu_of_wgs84(const GeoPoint& origin, const GeoPoint& p) {
  const GeographicLib::LocalCartesian frame(origin.latitude, origin.longitude, origin.altitude);
  Eigen::Vector3d enu;
  frame.Forward(p.latitude, p.longitude, p.altitude, enu.x(), enu.y(), enu.z());
  return enu;
}

Eigen::Isometry3d MapDatum::map_from_enu() const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(-yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return t;
}

std::string map_datum_path(const std::string& map_path) {
  std::filesystem::path p(map_path);
  if (std::filesystem::is_directory(p)) return (p / "map.datum.yaml").string();
  return p.replace_extension(".datum.yaml").string();
}

std::optional<MapDatum> read_map_datum(const std::string& map_path) {
  const std::string file = map_datum_path(map_path);
  if (!std::filesystem::exists(file)) return std::nullopt;
  return read_map_datum_file(file);
}

MapDatum read_map_datum_file(const std::string& file) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(file);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  MapDatum d;
  const auto number = [&](const char* key, bool required, double fallback) {
    const YAML::Node v = root[key];
    if (!v) {
      if (required) throw std::runtime_error(file + ": " + key + " is missing");
      return fallback;
    }
    try {
      const double x = v.as<double>();
      if (!std::isfinite(x)) throw std::runtime_error(file + ": " + key + " is not finite");
      return x;
    } catch (const YAML::Exception&) {
      throw std::runtime_error(file + ": " + key + ": '" + YAML::Dump(v) + "' is not a number");
    }
  };
  d.origin.latitude = number("latitude", true, 0);
  d.origin.longitude = number("longitude", true, 0);
  d.origin.altitude = number("altitude", false, 0);
  d.yaw = number("yaw", false, 0);
  if (std::abs(d.origin.latitude) > 90 || std::abs(d.origin.longitude) > 180)
    throw std::runtime_error(file + ": latitude is within +-90 degrees, longitude +-180");
  return d;
}

void write_map_datum(const std::string& map_path, const MapDatum& d) {
  const std::string file = map_datum_path(map_path);
  std::ofstream f(file);
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "# Where this map is on the earth (WGS84): its frame's origin; yaw is the ENU heading of the map's x axis.\n"
                "latitude: %.9f\nlongitude: %.9f\naltitude: %.3f\nyaw: %.9f\n",
                d.origin.latitude, d.origin.longitude, d.origin.altitude, d.yaw);
  f << buf;
  if (!f) throw std::runtime_error(file + ": cannot write");
}

}  // namespace ndtloc::runtime
