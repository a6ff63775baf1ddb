// Ray casting against a World through a uniform grid over the ground plane: a ray visits the cells
// its horizontal projection crosses, nearest first, and tests only the primitives listed there.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

#include "ndtloc/sim/world.hpp"

namespace ndtloc::sim {

struct Hit {
  double range = 0;          // metres along the (unit) direction
  enum Surface : std::uint8_t { Ground, Box, Cylinder, Crown } surface = Ground;
  std::uint32_t index = 0;   // into the world's list of that surface
};

class RayCaster {
 public:
  // `include_moving`: whether boxes marked moving are there (drives: yes; maps: no).
  explicit RayCaster(const World& world, bool include_moving = true, double cell = 8.0);

  // Nearest hit within max_range of origin + t * direction (direction of unit length), or none.
  // `ray_id` seeds the crown penetration depth, so the same ray always stops at the same place;
  // `time` (seconds since the trajectory began) places the boxes that move.
  std::optional<Hit> cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_range,
                          std::uint64_t ray_id = 0, double time = 0) const;

  const World& world() const { return world_; }

 private:
  struct Item {
    Hit::Surface surface;
    std::uint32_t index;
  };
  std::optional<double> hit_ground(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range) const;
  std::optional<double> hit_item(const Item& item, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                 std::uint64_t ray_id) const;
  std::optional<double> hit_box(const Box& b, const Eigen::Vector2d& center, double base, const Eigen::Vector3d& o,
                                const Eigen::Vector3d& d) const;

  World world_;
  bool include_moving_;
  double cell_;
  Eigen::Vector2d origin_;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<Item>> cells_;
  std::vector<std::uint32_t> movers_;  // boxes with a velocity: tested by every ray, where they are then
  std::vector<double> box_base_, cylinder_base_, crown_base_;  // ground height under each
};

}  // namespace ndtloc::sim
