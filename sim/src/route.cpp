#include "ndtloc/sim/route.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

namespace ndtloc::sim {
namespace {

// The path as a dense polyline (about every 0.1 m), corners replaced by tangent arcs.
std::vector<Eigen::Vector2d> rounded_path(const std::vector<Eigen::Vector2d>& w, double radius) {
  std::vector<Eigen::Vector2d> out{w.front()};
  auto line_to = [&](const Eigen::Vector2d& to) {
    const Eigen::Vector2d from = out.back();
    const int n = std::max(1, static_cast<int>(std::ceil((to - from).norm() / 0.1)));
    for (int k = 1; k <= n; ++k) out.push_back(from + (to - from) * (static_cast<double>(k) / n));
  };
  for (std::size_t i = 1; i + 1 < w.size(); ++i) {
    const Eigen::Vector2d a = (w[i - 1] - w[i]).normalized(), b = (w[i + 1] - w[i]).normalized();
    const double turn = std::acos(std::clamp(-a.dot(b), -1.0, 1.0));  // heading change
    if (turn < 1e-6) {
      line_to(w[i]);
      continue;
    }
    // Tangent length for the radius, no more than half of either segment.
    const double half = 0.5 * std::min((w[i - 1] - w[i]).norm(), (w[i + 1] - w[i]).norm());
    const double r = std::min(radius, half / std::tan(0.5 * turn));
    const double tangent = r * std::tan(0.5 * turn);
    const Eigen::Vector2d p0 = w[i] + a * tangent, p1 = w[i] + b * tangent;
    line_to(p0);
    const Eigen::Vector2d bisector = (a + b).normalized();
    const Eigen::Vector2d centre = w[i] + bisector * (r / std::cos(0.5 * turn));
    const double s0 = std::atan2(p0.y() - centre.y(), p0.x() - centre.x());
    double s1 = std::atan2(p1.y() - centre.y(), p1.x() - centre.x());
    double sweep = std::remainder(s1 - s0, 2 * M_PI);
    const int n = std::max(2, static_cast<int>(std::ceil(std::abs(sweep) * r / 0.1)));
    for (int k = 1; k <= n; ++k) {
      const double s = s0 + sweep * k / n;
      out.push_back(centre + r * Eigen::Vector2d(std::cos(s), std::sin(s)));
    }
  }
  line_to(w.back());
  return out;
}

}  // namespace

Trajectory drive_route(const World& world, const std::vector<Eigen::Vector2d>& waypoints, const RouteOptions& o,
                       double duration) {
  std::vector<Eigen::Vector2d> w;
  for (const auto& p : waypoints)
    if (w.empty() || (p - w.back()).norm() > 1e-6) w.push_back(p);
  if (w.size() < 2) throw std::invalid_argument("a route needs at least two distinct waypoints");
  if (!(o.speed > 0 && o.acceleration > 0 && o.lateral_acceleration > 0 && o.rate > 0 && o.corner_radius > 0))
    throw std::invalid_argument("route speed, accelerations, corner radius and rate must be positive");
  const auto path = rounded_path(w, o.corner_radius);
  const std::size_t n = path.size();
  std::vector<double> s(n, 0.0), vmax(n, o.speed);
  for (std::size_t i = 1; i < n; ++i) s[i] = s[i - 1] + (path[i] - path[i - 1]).norm();
  // Curvature from the heading change over +-1 m; the speed that keeps the lateral acceleration.
  for (std::size_t i = 1; i + 1 < n; ++i) {
    std::size_t a = i, b = i;
    while (a > 0 && s[i] - s[a] < 1.0) --a;
    while (b + 1 < n && s[b] - s[i] < 1.0) ++b;
    const Eigen::Vector2d d0 = path[i] - path[a], d1 = path[b] - path[i];
    if (d0.norm() < 1e-9 || d1.norm() < 1e-9) continue;
    const double dheading = std::abs(std::remainder(std::atan2(d1.y(), d1.x()) - std::atan2(d0.y(), d0.x()), 2 * M_PI));
    const double curvature = dheading / (0.5 * (s[b] - s[a]));
    if (curvature > 1e-6) vmax[i] = std::min(vmax[i], std::sqrt(o.lateral_acceleration / curvature));
  }
  // Start and stop at rest; forward and backward passes limit the acceleration (v^2 = v0^2 + 2 a ds).
  vmax.front() = 0, vmax.back() = 0;
  for (std::size_t i = 1; i < n; ++i) vmax[i] = std::min(vmax[i], std::sqrt(vmax[i - 1] * vmax[i - 1] + 2 * o.acceleration * (s[i] - s[i - 1])));
  for (std::size_t i = n - 1; i-- > 0;) vmax[i] = std::min(vmax[i], std::sqrt(vmax[i + 1] * vmax[i + 1] + 2 * o.acceleration * (s[i + 1] - s[i])));
  // Time along the path: constant acceleration over each piece, dt = 2 ds / (v0 + v1).
  std::vector<double> t(n, 0.0);
  for (std::size_t i = 1; i < n; ++i) t[i] = t[i - 1] + 2 * (s[i] - s[i - 1]) / std::max(vmax[i] + vmax[i - 1], 1e-3);
  const double end = duration > 0 ? std::min(duration, t.back()) : t.back();

  // Tangent at each vertex: the direction from its neighbour behind to its neighbour ahead.
  std::vector<double> heading(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d d = path[std::min(i + 1, n - 1)] - path[i > 0 ? i - 1 : 0];
    heading[i] = std::atan2(d.y(), d.x());
  }
  Trajectory out;
  const Ground& g = world.ground;
  std::size_t k = 0;
  for (double tt = 0; tt <= end + 1e-9; tt += 1.0 / o.rate) {
    while (k + 2 < n && t[k + 1] < tt) ++k;
    // Distance into the piece under constant acceleration: v0 tau + a tau^2 / 2.
    const double span = std::max(t[k + 1] - t[k], 1e-12), tau = std::clamp(tt - t[k], 0.0, span);
    const double a = (vmax[k + 1] - vmax[k]) / span, ds = std::max(s[k + 1] - s[k], 1e-12);
    const double f = std::clamp((vmax[k] * tau + 0.5 * a * tau * tau) / ds, 0.0, 1.0);
    const Eigen::Vector2d p = path[k] + f * (path[k + 1] - path[k]);
    // The heading turns smoothly along the piece, from one vertex's tangent to the next (the
    // pieces' own directions step by up to half a degree on an arc).
    const double yaw = heading[k] + f * std::remainder(heading[k + 1] - heading[k], 2 * M_PI);
    const Eigen::Vector2d dir(std::cos(yaw), std::sin(yaw));
    // The ground's slope along and across the heading: pitch (nose up is negative about y) and roll.
    const double h = 0.5;
    const Eigen::Vector2d left(-dir.y(), dir.x());
    const double along = (g.height(p.x() + h * dir.x(), p.y() + h * dir.y()) - g.height(p.x() - h * dir.x(), p.y() - h * dir.y())) / (2 * h);
    const double across = (g.height(p.x() + h * left.x(), p.y() + h * left.y()) - g.height(p.x() - h * left.x(), p.y() - h * left.y())) / (2 * h);
    StampedPose sp;
    sp.t = o.start_time + tt;
    sp.pose.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(-std::atan(along), Eigen::Vector3d::UnitY()) *
                        Eigen::AngleAxisd(std::atan(across), Eigen::Vector3d::UnitX()))
                           .toRotationMatrix();
    sp.pose.translation() = Eigen::Vector3d(p.x(), p.y(), g.height(p.x(), p.y()));
    out.poses.push_back(std::move(sp));
  }
  return out;
}

std::vector<Eigen::Vector2d> read_route(const std::string& path, RouteOptions& o) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(path);
  } catch (const YAML::Exception& e) {
    throw std::runtime_error(path + ": " + e.what());
  }
  const YAML::Node w = root["waypoints"];
  if (!w || !w.IsSequence()) throw std::runtime_error(path + ": a route has 'waypoints: [[x, y], ...]'");
  std::vector<Eigen::Vector2d> points;
  std::string where;
  try {
    for (std::size_t i = 0; i < w.size(); ++i) {
      where = "waypoints[" + std::to_string(i) + "]";
      if (!w[i].IsSequence() || w[i].size() != 2) throw std::runtime_error(path + ": " + where + " is not [x, y]");
      points.emplace_back(w[i][0].as<double>(), w[i][1].as<double>());
    }
    for (auto [key, value] : {std::pair{"speed", &o.speed}, std::pair{"acceleration", &o.acceleration},
                              std::pair{"lateral_acceleration", &o.lateral_acceleration},
                              std::pair{"corner_radius", &o.corner_radius}}) {
      where = key;
      if (root[key]) *value = root[key].as<double>();
    }
  } catch (const YAML::Exception&) {
    throw std::runtime_error(path + ": " + where + " is not a number");
  }
  return points;
}

}  // namespace ndtloc::sim
