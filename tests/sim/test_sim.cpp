// The simulator's geometry against hand-computed ranges (a plane, a slope, boxes, a pole, foliage),
// the world description's errors, and the map sampler's determinism.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "ndtloc/sim/inertial.hpp"
#include "ndtloc/sim/ouster_encoder.hpp"
#include "ndtloc/sim/map_sampling.hpp"
#include "ndtloc/sim/ouster_sim.hpp"
#include "ndtloc/sim/raycast.hpp"
#include "ndtloc/sim/route.hpp"
#include "ndtloc/sim/velodyne_sim.hpp"

namespace ndtloc {
namespace {

using Eigen::Vector3d;
using sim::RayCaster;

sim::World flat() {
  sim::World w;
  w.ground.min = {-50, -50}, w.ground.max = {50, 50};
  return w;
}

TEST(RayCast, PlaneAndSlope) {
  sim::World w = flat();
  RayCaster flat_caster(w);
  // From 2 m up, 45 degrees down: 2 sqrt 2.
  auto h = flat_caster.cast(Vector3d(0, 0, 2), Vector3d(1, 0, -1).normalized(), 100);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 2 * std::sqrt(2.0), 1e-6);
  EXPECT_EQ(h->surface, sim::Hit::Ground);
  EXPECT_FALSE(flat_caster.cast(Vector3d(0, 0, 2), Vector3d(1, 0, 0), 100));  // level: never meets it
  EXPECT_FALSE(flat_caster.cast(Vector3d(0, 0, 2), Vector3d(0, 0, -1), 1.5));   // beyond max range

  w.ground.slope_x = 0.1;  // z = 0.1 x: a level ray at 1 m meets it at x = 10
  RayCaster slope(w);
  h = slope.cast(Vector3d(0, 0, 1), Vector3d(1, 0, 0), 100);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 10.0, 1e-6);
  w.ground.amplitude = 0.5, w.ground.wavelength = 40;  // undulating: straight down lands on z(x, y)
  RayCaster wavy(w);
  h = wavy.cast(Vector3d(7, 3, 10), Vector3d(0, 0, -1), 100);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 10 - w.ground.height(7, 3), 1e-6);
}

TEST(RayCast, BoxesPolesAndMovingObjects) {
  sim::World w = flat();
  w.boxes.push_back({"building", {10, 0}, {2, 2, 3}, 0, 0, false});
  w.boxes.push_back({"building", {-10, 0}, {2, 2, 3}, M_PI / 4, 0, false});
  w.boxes.push_back({"car", {0, 10}, {4, 2, 1.5}, 0, 0, true});
  w.cylinders.push_back({"pole", {0, -5}, 0.5, 6});
  RayCaster c(w);
  auto h = c.cast(Vector3d(0, 0, 1), Vector3d(1, 0, 0), 100);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 9.0, 1e-9);
  EXPECT_EQ(h->surface, sim::Hit::Box);
  h = c.cast(Vector3d(0, 0, 1), Vector3d(-1, 0, 0), 100);  // the rotated one: its corner first
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 10 - std::sqrt(2.0), 1e-9);
  EXPECT_FALSE(c.cast(Vector3d(0, 0, 3.5), Vector3d(1, 0, 0), 100));  // over the roof
  h = c.cast(Vector3d(10, 0, 10), Vector3d(0, 0, -1), 100);           // onto the roof
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 7.0, 1e-9);
  h = c.cast(Vector3d(0, 0, 1), Vector3d(0, -1, 0), 100);  // the pole's side
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 4.5, 1e-9);
  EXPECT_EQ(h->surface, sim::Hit::Cylinder);
  h = c.cast(Vector3d(0, 0, 1), Vector3d(0, 1, 0), 100);  // the moving car is there in drives...
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 9.0, 1e-9);
  RayCaster static_only(w, false);  // ...and not in maps
  EXPECT_FALSE(static_only.cast(Vector3d(0, 0, 1), Vector3d(0, 1, 0), 100));
  // A car that drives: 5 m/s along x, to and fro over 20 m. Cast along x at y = 10 (its lane) from
  // x = -20: its rear face is at 2 + 5 t - 20 ... until it turns back at t = 4.
  sim::World traffic = flat();
  sim::Box car{"car", {0, 10}, {4, 2, 1.5}, 0, 0, true};
  car.velocity = {5, 0}, car.travel = 20;
  traffic.boxes.push_back(car);
  RayCaster moving(traffic);
  for (const auto& [t, x] : {std::pair{0.0, 0.0}, {1.0, 5.0}, {3.0, 15.0}, {4.0, 20.0}, {6.0, 10.0}, {9.0, 5.0}}) {
    h = moving.cast(Vector3d(-20, 10, 1), Vector3d(1, 0, 0), 100, 0, t);
    ASSERT_TRUE(h) << t;
    EXPECT_NEAR(h->range, 20 + x - 2, 1e-9) << t;
  }
  EXPECT_FALSE(RayCaster(traffic, false).cast(Vector3d(-20, 10, 1), Vector3d(1, 0, 0), 100, 0, 1.0));
  // Through many grid cells: a box 40 m away.
  w.boxes.push_back({"wall", {0, -40}, {10, 1, 4}, 0, 0, false});
  RayCaster far(w);
  h = far.cast(Vector3d(3, 0, 2), Vector3d(0, -1, 0), 100);
  ASSERT_TRUE(h);
  EXPECT_NEAR(h->range, 39.5, 1e-9);
}

// Foliage stops a ray after an exponential depth: through a crown's centre (chord 2 r) a ray gets
// across with probability exp(-2 r density). The same ray id always stops at the same place.
TEST(RayCast, CrownsAreNoisyVolumes) {
  sim::World w = flat();
  w.crowns.push_back({{20, 0}, 1.0, 2.0, 4.0, 1.5});  // a sphere of radius 1 centred 3 m up
  RayCaster c(w);
  int through = 0;
  const int n = 4000;
  for (int i = 0; i < n; ++i) {
    const auto h = c.cast(Vector3d(0, 0, 3), Vector3d(1, 0, 0), 100, static_cast<std::uint64_t>(i));
    if (!h) {
      ++through;
      continue;
    }
    EXPECT_GE(h->range, 19.0 - 1e-9);
    EXPECT_LE(h->range, 21.0 + 1e-9);
    EXPECT_EQ(h->range, c.cast(Vector3d(0, 0, 3), Vector3d(1, 0, 0), 100, static_cast<std::uint64_t>(i))->range);
  }
  const double p = std::exp(-3.0);
  EXPECT_NEAR(static_cast<double>(through) / n, p, 4 * std::sqrt(p * (1 - p) / n));
}

TEST(World, YamlWithRepeatsAndErrors) {
  const auto w = sim::parse_world(R"(
name: test street
seed: 3
ground: {slope: [0.01, 0], amplitude: 0.2, wavelength: 50, extent: [-100, -20, 100, 20]}
boxes:
  - {kind: building, center: [-80, 12], size: [12, 8, 10], yaw_deg: 5, repeat: {count: 8, step: [20, 0]}}
  - {kind: car, center: [0, -3], size: [4.5, 1.8, 1.5], moving: true, velocity: [-8, 0], travel: 60}
cylinders:
  - {kind: pole, center: [-90, 6], radius: 0.12, height: 7, repeat: {count: 10, step: [20, 0]}}
crowns:
  - {center: [-85, -8], radius: 2.5, base: 2.5, top: 7.5}
)", "street.yaml");
  EXPECT_EQ(w.name, "test street");
  EXPECT_EQ(w.seed, 3u);
  ASSERT_EQ(w.boxes.size(), 9u);
  EXPECT_EQ(w.boxes[7].center.x(), 60.0);
  EXPECT_NEAR(w.boxes[0].yaw, 5 * M_PI / 180, 1e-12);
  EXPECT_TRUE(w.boxes[8].moving);
  EXPECT_EQ(w.boxes[8].velocity, Eigen::Vector2d(-8, 0));
  EXPECT_EQ(w.boxes[8].travel, 60.0);
  EXPECT_EQ(w.cylinders.size(), 10u);
  EXPECT_EQ(w.crowns[0].density, 1.5);
  struct Case {
    const char* yaml;
    const char* error;
  };
  for (const Case& c : {Case{"boxes:\n  - {center: [0, 0]}\n", "boxes[0]: missing 'size'"},
                        Case{"boxes:\n  - {center: [0], size: [1, 1, 1]}\n", "boxes[0]: 'center' must be a list of 2"},
                        Case{"cylinders:\n  - {center: [0, 0], radius: -1, height: 2}\n", "cylinders[0]: radius and height"},
                        Case{"ground: {extent: [1, 1, 0, 0]}\n", "ground: extent is [xmin, ymin, xmax, ymax]"},
                        Case{"- a list\n", "a world is a mapping"},
                        Case{"boxes:\n  - {center: [0, 0], size: [1, 1, 1], moving: maybe}\n",
                             "boxes[0]: 'moving' is not true or false"},
                        Case{"boxes:\n  - {center: [0, 0], size: [1, 1, 1], velocity: [1, 0]}\n",
                             "boxes[0]: a box with a velocity must be 'moving: true'"},
                        Case{"name: [1, 2]\n", "top level: 'name' is not a string"}}) {
    try {
      sim::parse_world(c.yaml, "bad.yaml");
      ADD_FAILURE() << c.yaml;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(c.error), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("bad.yaml"), std::string::npos) << e.what();
    }
  }
}

TEST(SimMap, DeterministicAndOnTheSurfaces) {
  sim::World w = flat();
  w.ground.min = {-20, -20}, w.ground.max = {20, 20};
  w.boxes.push_back({"building", {5, 5}, {4, 6, 8}, 0.3, 0, false});
  w.boxes.push_back({"car", {-5, -5}, {4, 2, 1.5}, 0, 0, true});
  w.cylinders.push_back({"pole", {-8, 8}, 0.15, 5});
  w.crowns.push_back({{10, -10}, 2, 2, 6, 1.5});
  const PointCloud a = sim::sample_map(w, 0.25, 9), b = sim::sample_map(w, 0.25, 9), c = sim::sample_map(w, 0.25, 10);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < 3; ++i)
    EXPECT_EQ(0, std::memcmp(a.column_bytes(i).data(), b.column_bytes(i).data(), a.column_bytes(i).size()));
  EXPECT_NE(0, std::memcmp(a.column_bytes(0).data(), c.column_bytes(0).data(), std::min(a.column_bytes(0).size(), c.column_bytes(0).size())));
  // About (40 / 0.25)^2 ground points, less the building's footprint, plus the surfaces.
  EXPECT_GT(a.size(), 25000u);
  EXPECT_LT(a.size(), 40000u);
  // Every point lies on a surface: a ray cast down from just above it (static world) lands on it.
  RayCaster caster(w, false);
  const auto x = a.column<float>("x"), y = a.column<float>("y"), z = a.column<float>("z");
  std::size_t on = 0, moving_car = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (std::abs(x[i] + 5) < 2 && std::abs(y[i] + 5) < 1 && z[i] > 0.05) ++moving_car;
    const auto h = caster.cast(Vector3d(x[i], y[i], z[i] + 0.01), Vector3d(0, 0, -1), 0.05);
    on += h.has_value();
  }
  EXPECT_EQ(moving_car, 0u);  // not in the map
  // Points on vertical faces and foliage are not "below" a ray; ground and roofs are most points.
  EXPECT_GT(static_cast<double>(on) / static_cast<double>(a.size()), 0.8);
  EXPECT_THROW(sim::sample_map(w, 0, 1), std::invalid_argument);
}

TEST(Route, AcceleratesTurnsWithinLimitsAndStaysOnTheGround) {
  sim::World w = flat();
  w.ground.slope_x = 0.02;
  sim::RouteOptions o;
  o.speed = 10, o.acceleration = 1.5, o.lateral_acceleration = 2.0;
  const auto t = sim::drive_route(w, {{-40, -40}, {30, -40}, {30, 30}}, o);
  ASSERT_GT(t.poses.size(), 100u);
  // Speed and acceleration by differences over 0.1 s (20 poses): the path is a polyline of 0.1 m
  // pieces, whose vertices would dominate differences over single samples.
  double vmax = 0, amax = 0;
  const std::size_t k = 20;
  for (std::size_t i = k; i + k < t.poses.size(); ++i) {
    const double dt = t.poses[i + k].t - t.poses[i].t;
    const Eigen::Vector3d v0 = (t.poses[i].pose.translation() - t.poses[i - k].pose.translation()) / dt;
    const Eigen::Vector3d v1 = (t.poses[i + k].pose.translation() - t.poses[i].pose.translation()) / dt;
    vmax = std::max(vmax, v1.norm());
    amax = std::max(amax, (v1 - v0).norm() / dt);
    const Eigen::Vector3d p = t.poses[i].pose.translation();
    EXPECT_NEAR(p.z(), w.ground.height(p.x(), p.y()), 1e-9);
  }
  EXPECT_NEAR(vmax, 10.0, 0.3);
  EXPECT_LT(amax, 3.0);  // within the longitudinal and lateral limits (with sampling jitter)
  // Uphill along +x: the nose points up (negative pitch about y in REP-103).
  const Eigen::Vector3d forward = t.poses[t.poses.size() / 4].pose.linear() * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(forward.z(), std::sin(std::atan(0.02)), 1e-3);
  EXPECT_NEAR(t.poses.back().pose.translation().y(), 30, 0.1);
  EXPECT_THROW(sim::drive_route(w, {{0, 0}}, o), std::invalid_argument);
}

// A simulated drive decodes, through the real decoder, to points that lie on the world's surfaces
// when placed with the ground truth pose at each point's own firing time; the same seed gives the
// same packets on any number of threads.
// The points of a VLP-32C's packets, as the driver decodes them.
std::vector<drivers::LidarPoint> decode_vlp32c(const std::vector<std::pair<sim::VelodynePacket, std::int64_t>>& packets) {
  const auto model = drivers::VelodyneModel::VLP32C;
  drivers::VelodyneDecoder dec(model, *drivers::default_velodyne_calibration(model), drivers::ReturnSelection::Strongest);
  std::vector<drivers::LidarPoint> points;
  for (const auto& [p, ns] : packets) {
    const auto info = drivers::VelodyneDecoder::info(p);
    EXPECT_EQ(info->product_id, 0x28);
    EXPECT_EQ(dec.decode(p, drivers::velodyne_hour_base(ns * 1e-9, info->top_of_hour_us), points), drivers::PacketError::kNone);
  }
  return points;
}

TEST(VelodyneSim, DecodedPointsLieOnTheWorld) {
  sim::World w = flat();
  w.boxes.push_back({"building", {15, 8}, {10, 6, 8}, 0.2, 0, false});
  w.boxes.push_back({"building", {-5, -10}, {8, 8, 5}, 0, 0, false});
  w.cylinders.push_back({"pole", {5, -3}, 0.2, 6});
  sim::RouteOptions ro;
  ro.speed = 6, ro.start_time = 1'700'000'000.0;
  const auto base = sim::drive_route(w, {{-20, 0}, {30, 0}}, ro);
  sim::VelodyneSimOptions o;
  o.model = drivers::VelodyneModel::VLP32C;
  o.base_from_sensor.translation() = Eigen::Vector3d(0.5, 0, 1.8);
  const sim::RayCaster caster(w);
  std::vector<std::pair<sim::VelodynePacket, std::int64_t>> packets, again;
  const double t0 = ro.start_time + 3.0, t1 = t0 + 0.3;
  sim::simulate_velodyne(caster, base, o, t0, t1, [&](const auto& p, std::int64_t ns) { packets.emplace_back(p, ns); });
  sim::simulate_velodyne(caster, base, o, t0, t1, [&](const auto& p, std::int64_t ns) { again.emplace_back(p, ns); });
  ASSERT_GT(packets.size(), 400u);  // 0.3 s of 1,507 packets a second
  EXPECT_TRUE(packets == again);

  const std::vector<drivers::LidarPoint> points = decode_vlp32c(packets);
  ASSERT_GT(points.size(), 80000u);  // three rotations at 10 Hz, 32 lasers, ~1800 firings each
  // The stamps are the ground truth's clock: the first firing at t0, the last before t1.
  const auto [first, last] = std::minmax_element(points.begin(), points.end(),
                                                 [](const auto& a, const auto& b) { return a.stamp < b.stamp; });
  EXPECT_NEAR(first->stamp, t0, 60e-6);
  EXPECT_LT(last->stamp, t1);
  EXPECT_GT(last->stamp, t1 - 0.001);
  std::size_t close = 0;
  for (const auto& q : points) {
    const auto pose = ndtloc::pose_at(base, q.stamp, 1.0);
    ASSERT_TRUE(pose);
    const Eigen::Isometry3d sensor = *pose * o.base_from_sensor;
    const Eigen::Vector3d dir = sensor.linear() * Eigen::Vector3d(q.x, q.y, q.z).normalized();
    const auto h = caster.cast(sensor.translation(), dir, o.max_range + 1);
    close += h && std::abs(h->range - q.distance) < 0.03;
  }
  EXPECT_GT(static_cast<double>(close) / static_cast<double>(points.size()), 0.995) << close << " of " << points.size();
}

// A beam of 3 mrad straddling a building's edge returns between the building and what is behind it:
// those points lie on no surface, each between the ranges its footprint's rim sees; a thin ray's
// never do (nor a wide one's on the ground far off, one surface however grazing). Most beams see one surface, and the same seed gives the same packets.
TEST(VelodyneSim, WideBeamsGiveMixedPixelsAtDepthEdgesOnly) {
  sim::World w = flat();
  w.boxes.push_back({"building", {15, 8}, {10, 6, 8}, 0.2, 0, false});
  w.boxes.push_back({"building", {-5, -10}, {8, 8, 5}, 0, 0, false});
  w.boxes.push_back({"wall", {0, 30}, {60, 1, 6}, 0, 0, false});  // behind the first: an edge with depth
  sim::RouteOptions ro;
  ro.speed = 0.5, ro.start_time = 1'700'000'000.0;
  const auto base = sim::drive_route(w, {{-20, 0}, {30, 0}}, ro);
  const sim::RayCaster caster(w);
  const double t0 = ro.start_time + 3.0, t1 = t0 + 0.3;
  const auto off_surfaces = [&](double divergence, std::size_t& total, std::size_t& between) {
    sim::VelodyneSimOptions o;
    o.base_from_sensor.translation() = Eigen::Vector3d(0.5, 0, 1.8);
    o.beam_divergence = divergence;
    std::vector<std::pair<sim::VelodynePacket, std::int64_t>> packets, again;
    sim::simulate_velodyne(caster, base, o, t0, t1, [&](const auto& p, std::int64_t ns) { packets.emplace_back(p, ns); });
    sim::simulate_velodyne(caster, base, o, t0, t1, [&](const auto& p, std::int64_t ns) { again.emplace_back(p, ns); });
    EXPECT_TRUE(packets == again);
    const std::vector<drivers::LidarPoint> points = decode_vlp32c(packets);
    total = points.size();
    std::size_t off = 0;
    between = 0;
    for (const auto& q : points) {
      const Eigen::Isometry3d sensor = *ndtloc::pose_at(base, q.stamp, 1.0) * o.base_from_sensor;
      const Eigen::Vector3d dir = sensor.linear() * Eigen::Vector3d(q.x, q.y, q.z).normalized();
      const auto h = caster.cast(sensor.translation(), dir, o.max_range + 1);
      if (h && std::abs(h->range - q.distance) < 0.03) continue;
      ++off;
      // The footprint's rim, all around: the point lies within the ranges it sees.
      const Eigen::Vector3d u = dir.cross(Eigen::Vector3d::UnitZ()).normalized(), v = dir.cross(u);
      double lo = h ? h->range : INFINITY, hi = h ? h->range : 0;
      for (int k = 0; k < 64; ++k) {
        const double a = 2 * M_PI * k / 64;
        const Eigen::Vector3d rim = (dir + 0.5 * divergence * (std::cos(a) * u + std::sin(a) * v)).normalized();
        if (const auto r = caster.cast(sensor.translation(), rim, o.max_range + 1)) lo = std::min(lo, r->range), hi = std::max(hi, r->range);
      }
      between += q.distance >= lo - 0.03 && q.distance <= hi + 0.03;
    }
    return off;
  };
  std::size_t total = 0, between = 0;
  const std::size_t thin = off_surfaces(0.0, total, between);
  EXPECT_LT(thin, total / 1000);
  const std::size_t mixed = off_surfaces(3e-3, total, between);
  EXPECT_GT(mixed, 50u);
  EXPECT_LT(mixed, total / 50);
  EXPECT_GE(between, mixed * 99 / 100) << between << " of " << mixed << " between the surfaces their beam saw";
}

// The same for an OS1-64: whole frames, each column stamped at its own time, every pixel's range on
// the world along the decoder's own ray from the pose of its column's time.
TEST(OusterSim, DecodedFramesLieOnTheWorld) {
  sim::World w = flat();
  w.boxes.push_back({"building", {15, 8}, {10, 6, 8}, 0.2, 0, false});
  w.cylinders.push_back({"pole", {5, -3}, 0.2, 6});
  sim::RouteOptions ro;
  ro.speed = 6, ro.start_time = 1'700'000'000.0;
  const auto base = sim::drive_route(w, {{-20, 0}, {30, 0}}, ro);
  sim::OusterSimOptions o;
  o.metadata = sim::simulated_ouster_metadata("os1-64", 512, 10);
  o.base_from_sensor.translation() = Eigen::Vector3d(0.3, 0, 1.9);
  o.range_noise = 0.005;
  const sim::RayCaster caster(w);
  using Packets = std::vector<std::pair<std::vector<std::byte>, std::int64_t>>;
  Packets packets, again;
  const double t0 = ro.start_time + 3.0, t1 = t0 + 0.25;  // two whole frames and a part one, dropped
  for (Packets* out : {&packets, &again})
    sim::simulate_ouster(caster, base, o, t0, t1, [&](std::span<const std::byte> p, std::int64_t ns) {
      out->emplace_back(std::vector<std::byte>(p.begin(), p.end()), ns);
    });
  ASSERT_EQ(packets.size(), 2u * 512 / 16);
  EXPECT_TRUE(packets == again);

  drivers::OusterDecoder dec(drivers::parse_ouster_metadata(drivers::ouster_metadata_json(o.metadata), "sim.json"));
  std::vector<drivers::OusterFrame> frames;
  for (const auto& [p, ns] : packets) {
    ASSERT_EQ(dec.add(p, frames), drivers::OusterPacketError::kNone);
    ASSERT_GE(ns * 1e-9, t0);
  }
  if (auto f = dec.flush()) frames.push_back(std::move(*f));
  ASSERT_EQ(frames.size(), 2u);
  EXPECT_NEAR(frames[0].timestamp.front() * 1e-9, t0, 1e-6);
  EXPECT_NEAR(frames[1].timestamp.back() * 1e-9, t0 + 0.2 - 0.1 / 512, 1e-6);
  std::size_t returns = 0, close = 0;
  for (const auto& f : frames)
    for (std::size_t u = 0; u < f.height; ++u)
      for (std::size_t v = 0; v < f.width; ++v) {
        const std::uint32_t r = f.range[u * f.width + v];
        if (r == 0) continue;
        ++returns;
        const auto pose = ndtloc::pose_at(base, f.timestamp[v] * 1e-9, 1.0);
        ASSERT_TRUE(pose);
        const Eigen::Isometry3d sensor = *pose * o.base_from_sensor;
        const auto b = dec.beam(u, v);
        const auto x = dec.xyz(u, v, r);
        const Eigen::Vector3d origin = sensor * Eigen::Vector3d(b.origin[0], b.origin[1], b.origin[2]);
        const Eigen::Vector3d point = sensor * Eigen::Vector3d(x[0], x[1], x[2]);
        const auto h = caster.cast(origin, (point - origin).normalized(), o.max_range + 1);
        close += h && std::abs(h->range - (point - origin).norm()) < 0.03;
      }
  EXPECT_GT(returns, 2u * 512 * 64 / 3);  // the lower half of the beams sees the ground
  EXPECT_GT(static_cast<double>(close) / static_cast<double>(returns), 0.995) << close << " of " << returns;
}

// Without noise the IMU and odometry are the trajectory's own motion: gravity at rest and cruising
// straight, the heading change integrated from the gyro, the speed profile from the odometry.
TEST(Inertial, NoiseFreeStreamsAreTheTrajectorysMotion) {
  sim::World w = flat();
  sim::RouteOptions o;
  o.speed = 8;
  const auto base = sim::drive_route(w, {{-40, -40}, {30, -40}, {30, 30}}, o);
  const auto imu = sim::simulate_imu(base, 200, {0, 0, 0, 0, 0, 0}, 1);
  const auto odom = sim::simulate_odometry(base, 50, {0, 0, 0}, 1);
  ASSERT_GT(imu.size(), 1000u);
  double heading = 0, max_speed = 0;
  for (std::size_t i = 1; i < imu.size(); ++i) heading += imu[i].angular_velocity.z() * (imu[i].t - imu[i - 1].t);
  EXPECT_NEAR(heading * 180 / M_PI, 90.0, 1.0);  // one left turn
  for (const auto& s : imu) {
    EXPECT_NEAR(s.linear_acceleration.z(), 9.80665, 0.2);
    EXPECT_LT(std::abs(s.linear_acceleration.x()), 2.5);  // within the acceleration limits (+ sampling)
  }
  for (const auto& s : odom) max_speed = std::max(max_speed, s.speed);
  EXPECT_NEAR(max_speed, 8.0, 0.1);
  // From a trajectory sampled coarser than the IMU (sim drive's 100 Hz ground truth, 200 Hz IMU),
  // every sample of the first, accelerating second reads the route's 1.5 m/s^2, not 0 and 3 in turn.
  Trajectory coarse;
  for (std::size_t i = 0; i < base.poses.size(); i += 2) coarse.poses.push_back(base.poses[i]);
  for (const auto& s : sim::simulate_imu(coarse, 200, {0, 0, 0, 0, 0, 0}, 1))
    if (s.t > base.poses.front().t + 0.2 && s.t < base.poses.front().t + 1.0) {
      EXPECT_NEAR(s.linear_acceleration.x(), o.acceleration, 0.1) << s.t;
    }
  // With noise: deterministic for a seed, and close to the truth on average.
  const auto noisy = sim::simulate_imu(base, 200, {}, 7), again = sim::simulate_imu(base, 200, {}, 7);
  ASSERT_EQ(noisy.size(), imu.size());
  double mean_dz = 0;
  for (std::size_t i = 0; i < imu.size(); ++i) {
    EXPECT_EQ(noisy[i].linear_acceleration, again[i].linear_acceleration);
    mean_dz += (noisy[i].linear_acceleration.z() - imu[i].linear_acceleration.z()) / static_cast<double>(imu.size());
  }
  EXPECT_LT(std::abs(mean_dz), 0.1);  // the bias: +-0.05 m/s^2 and a slow walk
}

}  // namespace
}  // namespace ndtloc
