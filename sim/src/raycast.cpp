#include "ndtloc/sim/raycast.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace ndtloc::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kEps = 1e-9;

// SplitMix64: a uniform double in (0, 1] from a key, for deterministic foliage depths.
double uniform01(std::uint64_t key) {
  std::uint64_t z = key + 0x9E3779B97F4A7C15ull;
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  z ^= z >> 31;
  return (static_cast<double>(z >> 11) + 1.0) * (1.0 / 9007199254740992.0);
}

// Entry distance of a ray into an axis-aligned box [lo, hi], or none (also when it starts inside).
std::optional<double> slab(const Eigen::Vector3d& o, const Eigen::Vector3d& d, const Eigen::Vector3d& lo,
                           const Eigen::Vector3d& hi) {
  double t0 = -kInf, t1 = kInf;
  for (int k = 0; k < 3; ++k) {
    if (std::abs(d[k]) < kEps) {
      if (o[k] < lo[k] || o[k] > hi[k]) return std::nullopt;
      continue;
    }
    double a = (lo[k] - o[k]) / d[k], b = (hi[k] - o[k]) / d[k];
    if (a > b) std::swap(a, b);
    t0 = std::max(t0, a), t1 = std::min(t1, b);
  }
  if (t0 > t1 || t0 <= 0) return std::nullopt;
  return t0;
}

// The xy bounds of each primitive, for the grid.
struct Footprint {
  Eigen::Vector2d lo, hi;
};
Footprint footprint(const Box& b) {
  const double c = std::abs(std::cos(b.yaw)), s = std::abs(std::sin(b.yaw));
  const Eigen::Vector2d half(0.5 * (c * b.size.x() + s * b.size.y()), 0.5 * (s * b.size.x() + c * b.size.y()));
  return {b.center - half, b.center + half};
}
Footprint footprint(const Cylinder& y) { return {y.center.array() - y.radius, y.center.array() + y.radius}; }
Footprint footprint(const Crown& t) { return {t.center.array() - t.radius, t.center.array() + t.radius}; }

}  // namespace

RayCaster::RayCaster(const World& world, bool include_moving, double cell)
    : world_(world), include_moving_(include_moving), cell_(cell) {
  const Ground& g = world_.ground;
  origin_ = g.min;
  nx_ = std::max(1, static_cast<int>(std::ceil((g.max.x() - g.min.x()) / cell_)));
  ny_ = std::max(1, static_cast<int>(std::ceil((g.max.y() - g.min.y()) / cell_)));
  cells_.resize(static_cast<std::size_t>(nx_) * ny_);
  auto add = [&](const Footprint& f, Item item) {
    const int x0 = std::clamp(static_cast<int>(std::floor((f.lo.x() - origin_.x()) / cell_)), 0, nx_ - 1);
    const int x1 = std::clamp(static_cast<int>(std::floor((f.hi.x() - origin_.x()) / cell_)), 0, nx_ - 1);
    const int y0 = std::clamp(static_cast<int>(std::floor((f.lo.y() - origin_.y()) / cell_)), 0, ny_ - 1);
    const int y1 = std::clamp(static_cast<int>(std::floor((f.hi.y() - origin_.y()) / cell_)), 0, ny_ - 1);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) cells_[static_cast<std::size_t>(y) * nx_ + x].push_back(item);
  };
  for (std::uint32_t i = 0; i < world_.boxes.size(); ++i) {
    const Box& b = world_.boxes[i];
    box_base_.push_back(g.height(b.center.x(), b.center.y()) + b.lift);
    if (b.moving && !include_moving_) continue;
    if (b.velocity.squaredNorm() > 0) {
      movers_.push_back(i);
      continue;
    }
    add(footprint(b), {Hit::Box, i});
  }
  for (std::uint32_t i = 0; i < world_.cylinders.size(); ++i) {
    const Cylinder& y = world_.cylinders[i];
    cylinder_base_.push_back(g.height(y.center.x(), y.center.y()));
    add(footprint(y), {Hit::Cylinder, i});
  }
  for (std::uint32_t i = 0; i < world_.crowns.size(); ++i) {
    const Crown& t = world_.crowns[i];
    crown_base_.push_back(g.height(t.center.x(), t.center.y()));
    add(footprint(t), {Hit::Crown, i});
  }
}

std::optional<double> RayCaster::hit_ground(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range) const {
  const Ground& g = world_.ground;
  // f(t) = ray height - ground height. The ground lies within +-amplitude of the slope plane, so the
  // crossing is inside the t interval where the ray is in that band; march it, then bisect.
  auto f = [&](double t) {
    const Eigen::Vector3d p = o + t * d;
    return p.z() - g.height(p.x(), p.y());
  };
  const double plane0 = o.z() - g.slope_x * o.x() - g.slope_y * o.y();
  const double rate = d.z() - g.slope_x * d.x() - g.slope_y * d.y();  // of the height above the plane
  // (A hair wider than the undulation, so that a flat ground's band is not an empty interval.)
  const double a = std::abs(g.amplitude) + 1e-6;
  double t_lo = 0, t_hi = max_range;
  if (std::abs(rate) > kEps) {
    double ta = (a - plane0) / rate, tb = (-a - plane0) / rate;
    if (ta > tb) std::swap(ta, tb);
    t_lo = std::max(t_lo, ta), t_hi = std::min(t_hi, tb);
  } else if (std::abs(plane0) > a) {
    return std::nullopt;
  }
  if (t_lo > t_hi) return std::nullopt;
  if (f(t_lo) <= 0) return t_lo > 0 ? std::optional<double>(t_lo) : std::nullopt;  // starts below ground
  const double step = std::max(0.05, std::min(0.5, 0.05 * g.wavelength));
  double prev = t_lo;
  for (double t = std::min(t_lo + step, t_hi);; t = std::min(t + step, t_hi)) {
    if (f(t) <= 0) {
      double lo = prev, hi = t;
      for (int k = 0; k < 40 && hi - lo > 1e-7; ++k) {
        const double mid = 0.5 * (lo + hi);
        (f(mid) > 0 ? lo : hi) = mid;
      }
      const Eigen::Vector3d p = o + hi * d;
      if (p.x() < g.min.x() || p.x() > g.max.x() || p.y() < g.min.y() || p.y() > g.max.y()) return std::nullopt;
      return hi;
    }
    if (t >= t_hi) return std::nullopt;
    prev = t;
  }
}

std::optional<double> RayCaster::hit_box(const Box& b, const Eigen::Vector2d& center, double base,
                                         const Eigen::Vector3d& o, const Eigen::Vector3d& d) const {
  // Into the box's frame: rotate by -yaw about its centre.
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  const Eigen::Vector3d rel(o.x() - center.x(), o.y() - center.y(), o.z() - base);
  const Eigen::Vector3d lo(c * rel.x() + s * rel.y(), -s * rel.x() + c * rel.y(), rel.z());
  const Eigen::Vector3d ld(c * d.x() + s * d.y(), -s * d.x() + c * d.y(), d.z());
  const Eigen::Vector3d half = 0.5 * b.size;
  return slab(lo, ld, Eigen::Vector3d(-half.x(), -half.y(), 0), Eigen::Vector3d(half.x(), half.y(), b.size.z()));
}

std::optional<double> RayCaster::hit_item(const Item& item, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                                          std::uint64_t ray_id) const {
  switch (item.surface) {
    case Hit::Box: {
      const Box& b = world_.boxes[item.index];
      return hit_box(b, b.center, box_base_[item.index], o, d);
    }
    case Hit::Cylinder: {
      const Cylinder& y = world_.cylinders[item.index];
      const double base = cylinder_base_[item.index];
      const double ox = o.x() - y.center.x(), oy = o.y() - y.center.y();
      const double A = d.x() * d.x() + d.y() * d.y(), B = ox * d.x() + oy * d.y(), C = ox * ox + oy * oy - y.radius * y.radius;
      double best = kInf;
      if (A > kEps) {
        const double disc = B * B - A * C;
        if (disc >= 0) {
          const double t = (-B - std::sqrt(disc)) / A;  // entry into the side
          const double z = o.z() + t * d.z();
          if (t > 0 && z >= base && z <= base + y.height) best = t;
        }
      }
      if (std::abs(d.z()) > kEps) {  // the top cap
        const double t = (base + y.height - o.z()) / d.z();
        const double px = ox + t * d.x(), py = oy + t * d.y();
        if (t > 0 && px * px + py * py <= y.radius * y.radius) best = std::min(best, t);
      }
      if (best == kInf) return std::nullopt;
      return best;
    }
    case Hit::Crown: {
      const Crown& t = world_.crowns[item.index];
      const double half_h = 0.5 * (t.top - t.base);
      const Eigen::Vector3d centre(t.center.x(), t.center.y(), crown_base_[item.index] + t.base + half_h);
      // Scale to the unit sphere.
      const Eigen::Vector3d scale(1 / t.radius, 1 / t.radius, 1 / half_h);
      const Eigen::Vector3d so = (o - centre).cwiseProduct(scale), sd = d.cwiseProduct(scale);
      const double A = sd.squaredNorm(), B = so.dot(sd), C = so.squaredNorm() - 1;
      const double disc = B * B - A * C;
      if (disc < 0) return std::nullopt;
      const double root = std::sqrt(disc);
      const double t0 = std::max(0.0, (-B - root) / A), t1 = (-B + root) / A;
      if (t1 <= 0) return std::nullopt;
      const double depth = -std::log(uniform01(ray_id * 0x100000001B3ull + item.index)) / t.density;
      if (t0 + depth >= t1) return std::nullopt;  // through the gaps in the foliage
      return t0 + depth;
    }
    case Hit::Ground: break;
  }
  return std::nullopt;
}

std::optional<Hit> RayCaster::cast(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range,
                                   std::uint64_t ray_id, double time) const {
  std::optional<Hit> best;
  double best_t = max_range;
  if (auto t = hit_ground(o, d, max_range)) best = Hit{*t, Hit::Ground, 0}, best_t = *t;
  for (const std::uint32_t i : movers_) {  // a few cars: each where it is at `time`, on the ground there
    const Box& b = world_.boxes[i];
    const Eigen::Vector2d at = b.center + b.offset(time);
    if (auto t = hit_box(b, at, world_.ground.height(at.x(), at.y()) + b.lift, o, d); t && *t < best_t)
      best = Hit{*t, Hit::Box, i}, best_t = *t;
  }
  // 2D DDA through the grid, nearest cell first; stop once the next cell starts beyond the best hit.
  const double gx = (o.x() - origin_.x()) / cell_, gy = (o.y() - origin_.y()) / cell_;
  int cx = static_cast<int>(std::floor(gx)), cy = static_cast<int>(std::floor(gy));
  const int sx = d.x() > 0 ? 1 : -1, sy = d.y() > 0 ? 1 : -1;
  const double dx = std::abs(d.x()) > kEps ? cell_ / std::abs(d.x()) : kInf;
  const double dy = std::abs(d.y()) > kEps ? cell_ / std::abs(d.y()) : kInf;
  double next_x = std::abs(d.x()) > kEps ? ((sx > 0 ? std::floor(gx) + 1 - gx : gx - std::floor(gx)) * dx) : kInf;
  double next_y = std::abs(d.y()) > kEps ? ((sy > 0 ? std::floor(gy) + 1 - gy : gy - std::floor(gy)) * dy) : kInf;
  double cell_start = 0;
  while (cell_start <= best_t) {
    if (cx >= 0 && cy >= 0 && cx < nx_ && cy < ny_)
      for (const Item& item : cells_[static_cast<std::size_t>(cy) * nx_ + cx])
        if (auto t = hit_item(item, o, d, ray_id); t && *t < best_t) best = Hit{*t, item.surface, item.index}, best_t = *t;
    if (next_x == kInf && next_y == kInf) break;
    if (next_x < next_y) {
      cell_start = next_x, next_x += dx, cx += sx;
    } else {
      cell_start = next_y, next_y += dy, cy += sy;
    }
    // Left the grid for good: nothing more to find.
    if ((cx < 0 && sx < 0) || (cx >= nx_ && sx > 0) || (cy < 0 && sy < 0) || (cy >= ny_ && sy > 0)) break;
  }
  return best;
}

}  // namespace ndtloc::sim
