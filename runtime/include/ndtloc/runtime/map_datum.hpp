// Where a map is on the earth: MAP.datum.yaml beside MAP.pcd, so that GNSS fixes come into the map
// frame without a compass or a first fix to anchor them:
//   latitude: 48.137154    # degrees, WGS84, of the map frame's origin
//   longitude: 11.576124
//   altitude: 519.0        # m, ellipsoidal
//   yaw: 0.0               # rad: the ENU heading of the map's x axis (0: x east, y north)
// And the conversions between a local ENU frame and WGS84 (GeographicLib).
#pragma once

#include <optional>
#include <string>

#include <Eigen/Geometry>

namespace ndtloc::runtime {

struct GeoPoint {
  double latitude = 0, longitude = 0, altitude = 0;  // degrees, degrees, m
};

// ENU at `origin` to WGS84, and back.
GeoPoint wgs84_of_enu(const GeoPoint& origin, const Eigen::Vector3d& enu);
Eigen::Vector3d enu_of_wgs84(const GeoPoint& origin, const GeoPoint& p);

struct MapDatum {
  GeoPoint origin;
  double yaw = 0;
  // map <- ENU at the origin.
  Eigen::Isometry3d map_from_enu() const;
};

std::string map_datum_path(const std::string& map_path);  // MAP.pcd -> MAP.datum.yaml
// Empty when the map has no datum file; throws std::runtime_error naming the file and the key when
// it is malformed.
std::optional<MapDatum> read_map_datum(const std::string& map_path);
// The datum file itself; throws std::runtime_error naming it when it is missing or malformed.
MapDatum read_map_datum_file(const std::string& file);
void write_map_datum(const std::string& map_path, const MapDatum& datum);

}  // namespace ndtloc::runtime
