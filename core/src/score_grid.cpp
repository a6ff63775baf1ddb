#include "ndtloc/core/score_grid.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

namespace ndtloc {
namespace {

constexpr float kNone = std::numeric_limits<float>::quiet_NaN();

std::uint64_t column_key(std::int64_t x, std::int64_t y) {
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(x)) << 32) | static_cast<std::uint32_t>(y);
}

// The lowest z per column, and the ground of a place: the lowest over the 3 x 3 columns around it
// (a column of a wall's foot or a car's side has no ground of its own).
class Columns {
 public:
  explicit Columns(double size) : inv_(1.0 / size) {}
  void add(double x, double y, double z) {
    const auto [it, added] = lowest_.try_emplace(key(x, y), static_cast<float>(z));
    if (!added) it->second = std::min(it->second, static_cast<float>(z));
  }
  float ground(double x, double y) const {
    const auto cx = static_cast<std::int64_t>(std::floor(x * inv_)), cy = static_cast<std::int64_t>(std::floor(y * inv_));
    float g = kNone;
    for (std::int64_t dx = -1; dx <= 1; ++dx)
      for (std::int64_t dy = -1; dy <= 1; ++dy)
        if (const auto it = lowest_.find(column_key(cx + dx, cy + dy)); it != lowest_.end())
          g = std::isnan(g) ? it->second : std::min(g, it->second);
    return g;
  }
  const std::unordered_map<std::uint64_t, float>& lowest() const { return lowest_; }
  double center(std::uint64_t key, bool y) const {
    const auto c = static_cast<std::int32_t>(y ? key & 0xffffffffu : key >> 32);
    return (c + 0.5) / inv_;
  }

 private:
  std::uint64_t key(double x, double y) const {
    return column_key(static_cast<std::int64_t>(std::floor(x * inv_)), static_cast<std::int64_t>(std::floor(y * inv_)));
  }
  double inv_;
  std::unordered_map<std::uint64_t, float> lowest_;
};

bool in_band(double z, float ground, const HeightBand& band) {
  return !std::isnan(ground) && z - ground >= band.low && z - ground <= band.high;
}

}  // namespace

ScoreGrid ScoreGrid::build(const NdtMap& map, const ScoreGridOptions& options,
                           const std::optional<Eigen::AlignedBox2d>& window) {
  if (!(options.cell > 0) || options.levels < 1 || options.levels > 12 || !(options.band.column > 0) ||
      !(options.blur >= 0) || !(options.band.high > options.band.low))
    throw std::invalid_argument("score grid: cell and column must be positive, 1..12 levels, band.high above band.low");
  ScoreGrid g;
  g.options_ = options;
  Columns columns(options.band.column);
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3d& m = map.voxel(i).mean;
    columns.add(m.x(), m.y(), m.z());
  }
  std::vector<std::uint32_t> band;
  Eigen::AlignedBox2d extent;
  for (std::size_t i = 0; i < map.size(); ++i) {
    const Eigen::Vector3d& m = map.voxel(i).mean;
    if (!in_band(m.z(), columns.ground(m.x(), m.y()), options.band)) continue;
    if (window && window->exteriorDistance(m.head<2>()) > 3 * map.resolution()) continue;
    band.push_back(static_cast<std::uint32_t>(i));
    extent.extend(m.head<2>());
  }
  g.band_voxels_ = band.size();
  if (band.empty()) return g;
  // The window, a little beyond the structure (a vehicle stands off the walls).
  extent.min().array() -= 2 * map.resolution();
  extent.max().array() += 2 * map.resolution();
  if (window) extent = extent.intersection(*window);
  if (extent.isEmpty()) return g;
  const double cell = options.cell;
  const double w = std::ceil(extent.sizes().x() / cell), h = std::ceil(extent.sizes().y() / cell);
  if (w * h > static_cast<double>(options.max_cells))
    throw std::invalid_argument("score grid: the search area needs " + std::to_string(static_cast<long long>(w * h)) +
                                " cells, more than max_cells; give a smaller area");
  g.origin_ = extent.min();
  g.width_ = static_cast<int>(w), g.height_ = static_cast<int>(h);

  // Level 0: each band voxel's Gaussian marginalised onto the plane, widened by the blur; the
  // field holds the best at each cell.
  std::vector<std::uint8_t> field(static_cast<std::size_t>(g.width_) * g.height_, 0);
  for (const std::uint32_t i : band) {
    const Eigen::Vector2d m = map.voxel(i).mean.head<2>();
    const Eigen::Matrix2d s = map.covariance(i).topLeftCorner<2, 2>() + Eigen::Matrix2d::Identity() * options.blur * options.blur;
    const Eigen::Matrix2d inv = s.inverse();
    const Eigen::Vector2d reach(3 * std::sqrt(s(0, 0)), 3 * std::sqrt(s(1, 1)));
    const Eigen::Vector2d lo = (m - reach - g.origin_) / cell, hi = (m + reach - g.origin_) / cell;
    const int x0 = std::max(0, static_cast<int>(std::floor(lo.x()))), y0 = std::max(0, static_cast<int>(std::floor(lo.y())));
    const int x1 = std::min(g.width_ - 1, static_cast<int>(std::floor(hi.x())));
    const int y1 = std::min(g.height_ - 1, static_cast<int>(std::floor(hi.y())));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d d = g.origin_ + Eigen::Vector2d(x + 0.5, y + 0.5) * cell - m;
        const auto v = static_cast<std::uint8_t>(std::lround(255 * std::exp(-0.5 * d.dot(inv * d))));
        std::uint8_t& f = field[static_cast<std::size_t>(y) * g.width_ + x];
        f = std::max(f, v);
      }
  }
  g.levels_.push_back(std::move(field));
  // Level k: the max over the 2^k x 2^k cells from (x, y) up - four of level k-1's windows.
  for (int k = 1; k < options.levels; ++k) {
    const std::vector<std::uint8_t>& below = g.levels_.back();
    const int step = 1 << (k - 1);
    std::vector<std::uint8_t> level(below.size());
    for (int y = 0; y < g.height_; ++y)
      for (int x = 0; x < g.width_; ++x) {
        const auto at = [&](int xx, int yy) -> std::uint8_t {
          return xx < g.width_ && yy < g.height_ ? below[static_cast<std::size_t>(yy) * g.width_ + xx] : 0;
        };
        level[static_cast<std::size_t>(y) * g.width_ + x] =
            std::max({at(x, y), at(x + step, y), at(x, y + step), at(x + step, y + step)});
      }
    g.levels_.push_back(std::move(level));
  }
  // The ground over the window, for the height a hypothesis starts at.
  const double col = options.band.column;
  g.ground_origin_ = g.origin_;
  g.ground_width_ = static_cast<int>(std::ceil(g.width_ * cell / col));
  g.ground_height_ = static_cast<int>(std::ceil(g.height_ * cell / col));
  g.ground_.resize(static_cast<std::size_t>(g.ground_width_) * g.ground_height_);
  for (int y = 0; y < g.ground_height_; ++y)
    for (int x = 0; x < g.ground_width_; ++x) {
      const Eigen::Vector2d c = g.ground_origin_ + Eigen::Vector2d(x + 0.5, y + 0.5) * col;
      g.ground_[static_cast<std::size_t>(y) * g.ground_width_ + x] = columns.ground(c.x(), c.y());
    }
  return g;
}

std::optional<double> ScoreGrid::ground(const Eigen::Vector2d& xy) const {
  const double col = options_.band.column;
  const auto cx = static_cast<std::int64_t>(std::floor((xy.x() - ground_origin_.x()) / col));
  const auto cy = static_cast<std::int64_t>(std::floor((xy.y() - ground_origin_.y()) / col));
  // The column itself, else the lowest within two columns (under a parked car, at a wall's foot).
  std::optional<double> out;
  for (int r = 0; r <= 2 && !out; ++r)
    for (std::int64_t y = cy - r; y <= cy + r; ++y)
      for (std::int64_t x = cx - r; x <= cx + r; ++x) {
        if (x < 0 || y < 0 || x >= ground_width_ || y >= ground_height_) continue;
        const float g = ground_[static_cast<std::size_t>(y) * ground_width_ + static_cast<std::size_t>(x)];
        if (!std::isnan(g) && (!out || g < *out)) out = g;
      }
  return out;
}

std::size_t ScoreGrid::memory_bytes() const {
  std::size_t bytes = ground_.capacity() * sizeof(float);
  for (const auto& l : levels_) bytes += l.capacity();
  return bytes;
}

ScanBand scan_band(std::span<const Eigen::Vector3f> points, const HeightBand& band, double cell, double max_range,
                   std::size_t max_points) {
  ScanBand out;
  Columns columns(band.column);
  for (const Eigen::Vector3f& p : points)
    if (p.allFinite()) columns.add(p.x(), p.y(), p.z());
  // The ground near the vehicle: the median of the lowest z of the columns within 8 m.
  std::vector<float> near;
  for (const auto& [key, z] : columns.lowest())
    if (std::hypot(columns.center(key, false), columns.center(key, true)) <= 8.0) near.push_back(z);
  if (near.empty()) {
    out.ground = std::numeric_limits<double>::quiet_NaN();
  } else {
    std::nth_element(near.begin(), near.begin() + static_cast<std::ptrdiff_t>(near.size() / 2), near.end());
    out.ground = near[near.size() / 2];
  }
  // The band's points, one per 2-D cell (the first in the scan's order).
  std::unordered_set<std::uint64_t> taken;
  std::vector<Eigen::Vector2f> kept;
  const double inv = 1.0 / cell;
  for (const Eigen::Vector3f& p : points) {
    if (!p.allFinite()) continue;
    const double r = std::hypot(p.x(), p.y());
    if (r > max_range || !in_band(p.z(), columns.ground(p.x(), p.y()), band)) continue;
    const std::uint64_t key = column_key(static_cast<std::int64_t>(std::floor(p.x() * inv)),
                                         static_cast<std::int64_t>(std::floor(p.y() * inv)));
    if (!taken.insert(key).second) continue;
    kept.emplace_back(p.x(), p.y());
  }
  // At most max_points, spread evenly over the scan's order (which sweeps the azimuth).
  if (max_points > 0 && kept.size() > max_points) {
    std::vector<Eigen::Vector2f> thinned;
    thinned.reserve(max_points);
    for (std::size_t k = 0; k < max_points; ++k) thinned.push_back(kept[k * kept.size() / max_points]);
    kept.swap(thinned);
  }
  for (const Eigen::Vector2f& p : kept) out.reach = std::max(out.reach, static_cast<double>(p.norm()));
  out.points = std::move(kept);
  return out;
}

}  // namespace ndtloc
