#include "ndtloc/sim/world.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

namespace ndtloc::sim {

double Ground::height(double x, double y) const {
  const double k = 2 * M_PI / wavelength;
  return slope_x * x + slope_y * y + amplitude * std::sin(k * x) * std::sin(k * y);
}

namespace {

struct Context {
  std::string file;
  std::string where;
  [[noreturn]] void fail(const std::string& why) const { throw std::runtime_error(file + ": " + where + ": " + why); }
};

double number(const YAML::Node& n, const char* key, double fallback, const Context& c, bool required = false) {
  const YAML::Node v = n[key];
  if (!v) {
    if (required) c.fail(std::string("missing '") + key + "'");
    return fallback;
  }
  try {
    return v.as<double>();
  } catch (const YAML::Exception&) {
    c.fail(std::string("'") + key + "' is not a number");
  }
}

std::string text(const YAML::Node& n, const char* key, const std::string& fallback, const Context& c) {
  const YAML::Node v = n[key];
  if (!v) return fallback;
  if (!v.IsScalar()) c.fail(std::string("'") + key + "' is not a string");
  return v.as<std::string>();
}

bool flag(const YAML::Node& n, const char* key, const Context& c) {
  const YAML::Node v = n[key];
  if (!v) return false;
  try {
    return v.as<bool>();
  } catch (const YAML::Exception&) {
    c.fail(std::string("'") + key + "' is not true or false");
  }
}

std::vector<double> numbers(const YAML::Node& n, const char* key, std::size_t count, const Context& c) {
  const YAML::Node v = n[key];
  if (!v) c.fail(std::string("missing '") + key + "'");
  if (!v.IsSequence() || v.size() != count)
    c.fail(std::string("'") + key + "' must be a list of " + std::to_string(count) + " numbers");
  std::vector<double> out;
  try {
    for (const auto& x : v) out.push_back(x.as<double>());
  } catch (const YAML::Exception&) {
    c.fail(std::string("'") + key + "' must be a list of " + std::to_string(count) + " numbers");
  }
  return out;
}

// `repeat: {count: N, step: [dx, dy]}` on an entry makes N copies, each `step` further on.
template <class T, class Parse>
void read_list(const YAML::Node& root, const char* key, std::vector<T>& out, Context c, Parse parse) {
  const YAML::Node list = root[key];
  if (!list) return;
  if (!list.IsSequence()) c.fail(std::string("'") + key + "' must be a list");
  for (std::size_t i = 0; i < list.size(); ++i) {
    c.where = std::string(key) + "[" + std::to_string(i) + "]";
    const YAML::Node n = list[i];
    T item = parse(n, c);
    int count = 1;
    Eigen::Vector2d step(0, 0);
    if (const YAML::Node r = n["repeat"]) {
      count = static_cast<int>(number(r, "count", 1, c, true));
      if (count < 1 || count > 100000) c.fail("repeat count must be in 1..100000");
      const auto s = numbers(r, "step", 2, c);
      step = Eigen::Vector2d(s[0], s[1]);
    }
    for (int k = 0; k < count; ++k) {
      out.push_back(item);
      out.back().center += static_cast<double>(k) * step;
    }
  }
}

}  // namespace

Eigen::Vector2d Box::offset(double t) const {
  const double speed = velocity.norm();
  if (speed == 0) return {0, 0};
  double s = speed * t;  // distance driven
  if (travel > 0) {      // to and fro: a triangle wave of period 2 travel
    s = std::fmod(s, 2 * travel);
    if (s < 0) s += 2 * travel;
    if (s > travel) s = 2 * travel - s;
  }
  return velocity / speed * s;
}

World parse_world(const std::string& yaml, const std::string& name) {
  Context c{name, "top level"};
  YAML::Node root;
  try {
    root = YAML::Load(yaml);
  } catch (const YAML::Exception& e) {
    c.fail(std::string("not YAML: ") + e.what());
  }
  if (!root.IsMap()) c.fail("a world is a mapping (name, seed, ground, boxes, cylinders, crowns)");
  World w;
  w.name = text(root, "name", name, c);
  w.seed = static_cast<std::uint32_t>(number(root, "seed", 1, c));
  if (const YAML::Node d = root["datum"]) {
    c.where = "datum";
    GeoDatum g;
    g.latitude = number(d, "latitude", 0, c);
    g.longitude = number(d, "longitude", 0, c);
    g.altitude = number(d, "altitude", 0, c);
    if (!d["latitude"] || !d["longitude"]) c.fail("needs latitude and longitude (degrees)");
    if (std::abs(g.latitude) > 90 || std::abs(g.longitude) > 180) c.fail("latitude is within +-90 degrees, longitude +-180");
    w.datum = g;
  }
  if (const YAML::Node g = root["ground"]) {
    c.where = "ground";
    if (g["slope"]) {
      const auto s = numbers(g, "slope", 2, c);
      w.ground.slope_x = s[0], w.ground.slope_y = s[1];
    }
    w.ground.amplitude = number(g, "amplitude", 0, c);
    w.ground.wavelength = number(g, "wavelength", 100, c);
    if (w.ground.wavelength <= 0) c.fail("wavelength must be positive");
    if (g["extent"]) {
      const auto e = numbers(g, "extent", 4, c);
      w.ground.min = Eigen::Vector2d(e[0], e[1]);
      w.ground.max = Eigen::Vector2d(e[2], e[3]);
      if (!(w.ground.min.array() < w.ground.max.array()).all()) c.fail("extent is [xmin, ymin, xmax, ymax]");
    }
  }
  read_list(root, "boxes", w.boxes, c, [](const YAML::Node& n, const Context& c) {
    Box b;
    b.kind = text(n, "kind", "box", c);
    const auto p = numbers(n, "center", 2, c), s = numbers(n, "size", 3, c);
    b.center = Eigen::Vector2d(p[0], p[1]);
    b.size = Eigen::Vector3d(s[0], s[1], s[2]);
    if (!(b.size.array() > 0).all()) c.fail("size must be positive");
    b.yaw = number(n, "yaw_deg", 0, c) * M_PI / 180;
    b.lift = number(n, "lift", 0, c);
    b.moving = flag(n, "moving", c);
    if (n["velocity"]) {
      const auto v = numbers(n, "velocity", 2, c);
      b.velocity = Eigen::Vector2d(v[0], v[1]);
      if (!b.moving) c.fail("a box with a velocity must be 'moving: true' (the map cannot hold it)");
    }
    b.travel = number(n, "travel", 0, c);
    if (b.travel < 0) c.fail("travel must not be negative");
    return b;
  });
  read_list(root, "cylinders", w.cylinders, c, [](const YAML::Node& n, const Context& c) {
    Cylinder y;
    y.kind = text(n, "kind", "pole", c);
    const auto p = numbers(n, "center", 2, c);
    y.center = Eigen::Vector2d(p[0], p[1]);
    y.radius = number(n, "radius", 0, c, true);
    y.height = number(n, "height", 0, c, true);
    if (y.radius <= 0 || y.height <= 0) c.fail("radius and height must be positive");
    return y;
  });
  read_list(root, "crowns", w.crowns, c, [](const YAML::Node& n, const Context& c) {
    Crown t;
    const auto p = numbers(n, "center", 2, c);
    t.center = Eigen::Vector2d(p[0], p[1]);
    t.radius = number(n, "radius", 0, c, true);
    t.base = number(n, "base", 0, c, true);
    t.top = number(n, "top", 0, c, true);
    t.density = number(n, "density", 1.5, c);
    if (t.radius <= 0 || t.top <= t.base || t.density <= 0) c.fail("radius > 0, top > base and density > 0 needed");
    return t;
  });
  return w;
}

World read_world(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  std::stringstream s;
  s << in.rdbuf();
  return parse_world(s.str(), path);
}

}  // namespace ndtloc::sim
