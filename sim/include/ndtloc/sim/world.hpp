// A static world to simulate LiDAR in: gently sloped ground and solid primitives standing on it
// (boxes for buildings, walls, kerbs, parked cars and signs; cylinders for poles and trunks) and tree
// crowns, volumes a ray enters and stops in at a random depth. Read from a YAML description.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace ndtloc::sim {

// z = slope_x x + slope_y y + amplitude sin(2 pi x / wavelength) sin(2 pi y / wavelength).
struct Ground {
  double slope_x = 0, slope_y = 0, amplitude = 0, wavelength = 100;
  Eigen::Vector2d min{-150, -150}, max{150, 150};  // extent (nothing is hit outside)
  double height(double x, double y) const;
};

// A box standing on the ground (its base at the ground height under its centre, plus `lift`).
struct Box {
  std::string kind;  // building, wall, kerb, car, sign, ... (for people reading the world)
  Eigen::Vector2d center{0, 0};
  Eigen::Vector3d size{1, 1, 1};  // along its own x, y, and height
  double yaw = 0;                 // radians
  double lift = 0;                // metres above the ground (a sign's panel on its pole)
  bool moving = false;            // not in the map (another car): drives see it, sim map does not
  // A moving box with a velocity drives to and fro: from its centre along the velocity for `travel`
  // metres and back, forever (travel 0: straight on). Its position at time t (seconds since the
  // trajectory of the drive began) is offset(t) from the centre.
  Eigen::Vector2d velocity{0, 0};  // m/s
  double travel = 0;               // metres
  Eigen::Vector2d offset(double t) const;
};

struct Cylinder {
  std::string kind;  // pole, trunk
  Eigen::Vector2d center{0, 0};
  double radius = 0.1, height = 5;
};

// A tree crown: an ellipsoid of foliage a ray penetrates by an exponential depth (mean 1 / density).
struct Crown {
  Eigen::Vector2d center{0, 0};
  double radius = 2, base = 2, top = 6;  // horizontal radius; bottom and top above the ground
  double density = 1.5;                  // 1/m
};

// Where the world's frame is on the earth: its origin's WGS84 latitude and longitude (degrees) and
// ellipsoidal height (m); x east, y north, z up there (a local ENU frame).
struct GeoDatum {
  double latitude = 0, longitude = 0, altitude = 0;
};

struct World {
  std::string name;
  std::uint32_t seed = 1;
  std::optional<GeoDatum> datum;  // GNSS in simulated drives needs it
  Ground ground;
  std::vector<Box> boxes;
  std::vector<Cylinder> cylinders;
  std::vector<Crown> crowns;
};

// Throws std::runtime_error naming the file and the entry that is wrong.
World read_world(const std::string& path);
World parse_world(const std::string& yaml, const std::string& name);

}  // namespace ndtloc::sim
