// The coarse score of the global search: the map's upright structure seen from above. What stands
// between band.low and band.high over the local ground - walls, poles, trunks, parked cars - is what a
// scan sees the same from any pose, and it pins x, y and yaw; the ground and the roofs do not. Each NDT
// voxel of the band gives its Gaussian, marginalised onto the ground plane and widened by `blur`, to
// a 2-D likelihood field (Olson 2009, "Real-time correlative scan matching", sec. III); max-pooled
// copies of it bound the score of a whole window of translations at once (the precomputation grids
// of Hess et al. 2016, "Real-time loop closure in 2D LIDAR SLAM", sec. V-B).
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/ndt_map.hpp"

namespace ndtloc {

// Heights over the local ground: the lowest point within a few metres (3 x 3 columns of `column`).
struct HeightBand {
  double low = 0.5;     // above kerbs and the ground's own bumps
  double high = 4.0;    // below most roofs and canopies
  double column = 1.0;  // metres: the ground is looked for per column of this size
};

struct ScoreGridOptions {
  double cell = 0.5;    // metres
  int levels = 7;       // level k holds the max over 2^k x 2^k cells (7: windows of 32 m at 0.5 m)
  HeightBand band{};
  double blur = 0.5;    // metres added (as a standard deviation) to each Gaussian's spread
  std::size_t max_cells = std::size_t{1} << 26;  // per level; a larger window is refused
};

class ScoreGrid {
 public:
  ScoreGrid() = default;
  // The field over the map's extent, or over `window` (clipped to it). Throws std::invalid_argument
  // when the window needs more than max_cells cells (give a smaller area) or the options are bad.
  static ScoreGrid build(const NdtMap& map, const ScoreGridOptions& options = {},
                         const std::optional<Eigen::AlignedBox2d>& window = std::nullopt);

  const ScoreGridOptions& options() const { return options_; }
  double cell() const { return options_.cell; }
  int levels() const { return static_cast<int>(levels_.size()); }
  int width() const { return width_; }
  int height() const { return height_; }
  const Eigen::Vector2d& origin() const { return origin_; }  // the corner of cell (0, 0)
  bool empty() const { return levels_.empty(); }
  // The field at a level (0 the finest) for cell (x, y): 0..255, 0 outside.
  std::uint8_t at(int level, std::int64_t x, std::int64_t y) const {
    if (x < 0 || y < 0 || x >= width_ || y >= height_) return 0;
    return levels_[static_cast<std::size_t>(level)][static_cast<std::size_t>(y) * width_ + static_cast<std::size_t>(x)];
  }
  // The map's ground height near (x, y), when the map has ground there.
  std::optional<double> ground(const Eigen::Vector2d& xy) const;
  std::size_t band_voxels() const { return band_voxels_; }  // the voxels the field is made of
  std::size_t memory_bytes() const;

 private:
  ScoreGridOptions options_;
  Eigen::Vector2d origin_ = Eigen::Vector2d::Zero();
  int width_ = 0, height_ = 0;
  std::vector<std::vector<std::uint8_t>> levels_;
  // The ground per column of band.column over the window (NaN: none).
  Eigen::Vector2d ground_origin_ = Eigen::Vector2d::Zero();
  int ground_width_ = 0, ground_height_ = 0;
  std::vector<float> ground_;
  std::size_t band_voxels_ = 0;
};

// The ground per column of a cloud (its lowest z over the 3 x 3 columns around), and the points of
// its band, as ScoreGrid takes the map's. For a scan in its own (levelled) frame.
struct ScanBand {
  std::vector<Eigen::Vector2f> points;  // x, y of the band's points, one per `cell` (a 2-D grid)
  double ground = 0;                    // the ground height near the origin (NaN: none seen)
  double reach = 0;                     // the farthest point kept, metres
};
ScanBand scan_band(std::span<const Eigen::Vector3f> points, const HeightBand& band, double cell, double max_range,
                   std::size_t max_points);

}  // namespace ndtloc
