#include "ndtloc/sim/map_sampling.hpp"

#include <cmath>
#include <random>
#include <stdexcept>

namespace ndtloc::sim {
namespace {

struct Sampler {
  std::mt19937_64 rng;
  double spacing;
  std::vector<float> xyz;
  double jitter() { return std::uniform_real_distribution<double>(-0.25, 0.25)(rng) * spacing; }
  void add(const Eigen::Vector3d& p) {
    xyz.push_back(static_cast<float>(p.x())), xyz.push_back(static_cast<float>(p.y()));
    xyz.push_back(static_cast<float>(p.z()));
  }
  // A grid over the parallelogram origin + u a + v b, u, v in [0, 1].
  template <class Keep>
  void face(const Eigen::Vector3d& origin, const Eigen::Vector3d& a, const Eigen::Vector3d& b, Keep keep) {
    const int nu = std::max(1, static_cast<int>(std::ceil(a.norm() / spacing)));
    const int nv = std::max(1, static_cast<int>(std::ceil(b.norm() / spacing)));
    for (int i = 0; i <= nu; ++i)
      for (int j = 0; j <= nv; ++j) {
        const double u = std::clamp((i + jitter() / spacing) / nu, 0.0, 1.0);
        const double v = std::clamp((j + jitter() / spacing) / nv, 0.0, 1.0);
        Eigen::Vector3d p = origin + u * a + v * b;
        if (keep(p)) add(p);  // keep may move the point (onto the ground)
      }
  }
};

bool inside_box(const Box& b, double x, double y) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw), dx = x - b.center.x(), dy = y - b.center.y();
  return std::abs(c * dx + s * dy) <= 0.5 * b.size.x() && std::abs(-s * dx + c * dy) <= 0.5 * b.size.y();
}

}  // namespace

PointCloud sample_map(const World& world, double spacing, std::uint32_t seed) {
  if (!(spacing > 0)) throw std::invalid_argument("map spacing must be positive");
  Sampler s{std::mt19937_64((std::uint64_t{world.seed} << 32) ^ seed), spacing, {}};
  const Ground& g = world.ground;
  std::vector<const Box*> standing;  // boxes on the ground (not lifted signs), for the ground's holes
  for (const Box& b : world.boxes)
    if (!b.moving && b.lift <= 0) standing.push_back(&b);

  // Ground, except under buildings and other boxes standing on it. A coarse grid of boxes per 10 m.
  const double cell = 10;
  const int nx = static_cast<int>(std::ceil((g.max.x() - g.min.x()) / cell)), ny = static_cast<int>(std::ceil((g.max.y() - g.min.y()) / cell));
  std::vector<std::vector<const Box*>> grid(static_cast<std::size_t>(nx) * ny);
  for (const Box* b : standing) {
    const double r = 0.5 * b->size.head<2>().norm();
    for (int y = std::max(0, int((b->center.y() - r - g.min.y()) / cell)); y <= std::min(ny - 1, int((b->center.y() + r - g.min.y()) / cell)); ++y)
      for (int x = std::max(0, int((b->center.x() - r - g.min.x()) / cell)); x <= std::min(nx - 1, int((b->center.x() + r - g.min.x()) / cell)); ++x)
        grid[static_cast<std::size_t>(y) * nx + x].push_back(b);
  }
  const Eigen::Vector3d corner(g.min.x(), g.min.y(), 0);
  s.face(corner, Eigen::Vector3d(g.max.x() - g.min.x(), 0, 0), Eigen::Vector3d(0, g.max.y() - g.min.y(), 0),
         [&](Eigen::Vector3d& p) {
           const int x = std::min(nx - 1, int((p.x() - g.min.x()) / cell)), y = std::min(ny - 1, int((p.y() - g.min.y()) / cell));
           for (const Box* b : grid[static_cast<std::size_t>(y) * nx + x])
             if (inside_box(*b, p.x(), p.y())) return false;
           p.z() = g.height(p.x(), p.y());
           return true;
         });

  // Boxes: four sides (above the ground) and the top.
  for (const Box& b : world.boxes) {
    if (b.moving) continue;
    const double base = g.height(b.center.x(), b.center.y()) + b.lift;
    const Eigen::Vector3d ex(std::cos(b.yaw) * b.size.x(), std::sin(b.yaw) * b.size.x(), 0);
    const Eigen::Vector3d ey(-std::sin(b.yaw) * b.size.y(), std::cos(b.yaw) * b.size.y(), 0);
    const Eigen::Vector3d up(0, 0, b.size.z());
    const Eigen::Vector3d o = Eigen::Vector3d(b.center.x(), b.center.y(), base) - 0.5 * ex - 0.5 * ey;
    auto above_ground = [&](const Eigen::Vector3d& p) { return p.z() >= g.height(p.x(), p.y()) - 1e-6; };
    s.face(o, ex, up, above_ground);
    s.face(o + ey, ex, up, above_ground);
    s.face(o, ey, up, above_ground);
    s.face(o + ex, ey, up, above_ground);
    s.face(o + up, ex, ey, [](const Eigen::Vector3d&) { return true; });
  }

  // Poles and trunks: the side, and the top.
  for (const Cylinder& y : world.cylinders) {
    const double base = g.height(y.center.x(), y.center.y());
    const int around = std::max(6, static_cast<int>(std::ceil(2 * M_PI * y.radius / spacing)));
    const int up = std::max(1, static_cast<int>(std::ceil(y.height / spacing)));
    for (int i = 0; i < around; ++i)
      for (int j = 0; j <= up; ++j) {
        const double a = (i + s.jitter() / spacing) * 2 * M_PI / around;
        const double z = std::clamp((j + s.jitter() / spacing) / up, 0.0, 1.0) * y.height;
        s.add(Eigen::Vector3d(y.center.x() + y.radius * std::cos(a), y.center.y() + y.radius * std::sin(a), base + z));
      }
  }

  // Tree crowns: a shell of foliage, up to 30 % deep, with the ellipsoid's area in points.
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0, 1);
  for (const Crown& t : world.crowns) {
    const double half_h = 0.5 * (t.top - t.base);
    const Eigen::Vector3d centre(t.center.x(), t.center.y(), g.height(t.center.x(), t.center.y()) + t.base + half_h);
    // Knud Thomsen's approximation of an ellipsoid's area (p = 1.6075).
    const double p = 1.6075, a = t.radius, c = half_h;
    const double area = 4 * M_PI * std::pow((2 * std::pow(a * a, p) + 2 * std::pow(a * c, p)) / 3, 1 / p);
    const auto n = static_cast<std::size_t>(area / (spacing * spacing));
    for (std::size_t k = 0; k < n; ++k) {
      Eigen::Vector3d d(normal(s.rng), normal(s.rng), normal(s.rng));
      d.normalize();
      const double depth = 1 - 0.3 * unit(s.rng);
      s.add(centre + depth * Eigen::Vector3d(a * d.x(), a * d.y(), c * d.z()));
    }
  }

  PointCloud cloud({{"x", ScalarType::Float32, 1}, {"y", ScalarType::Float32, 1}, {"z", ScalarType::Float32, 1}},
                   s.xyz.size() / 3);
  auto x = cloud.column<float>("x"), y = cloud.column<float>("y"), z = cloud.column<float>("z");
  for (std::size_t i = 0; i < cloud.size(); ++i) x[i] = s.xyz[3 * i], y[i] = s.xyz[3 * i + 1], z[i] = s.xyz[3 * i + 2];
  return cloud;
}

}  // namespace ndtloc::sim
