// `ndtloc sim occupancy`: a world's footprint at a planar scanner's height as a map_server occupancy
// map (YAML + PGM); `ndtloc sim scan2d`: one planar LiDAR scan of a standing scanner, as a PCD of its
// points (x, y, z = 0 in the scanner's frame), for `ndtloc align2d`; `ndtloc sim drive2d`: a robot
// with a planar scanner driving a route, as the recording its ROS drivers would make (LaserScan).
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "progress.hpp"
#include "number_list.hpp"
#include "ndtloc/core/laser_scan.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/occupancy_map.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/core/stamp.hpp"
#include "ndtloc/sim/inertial.hpp"
#include "ndtloc/sim/planar_lidar.hpp"
#include "ndtloc/sim/route.hpp"
#include "ndtloc/sim/raycast.hpp"
#include "ndtloc/sim/world.hpp"

namespace ndtloc::tools {
namespace {

struct OccupancyArgs {
  std::string world, out;
  double height = 0.3, resolution = 0.05, margin = 1.0;
};

void run_occupancy(const OccupancyArgs& a) {
  io::OccupancyMap m;
  m.grid = sim::world_footprint(sim::read_world(a.world), a.height, a.resolution, a.margin);
  if (m.grid.cells.empty()) throw std::runtime_error(a.world + ": nothing stands in the world");
  io::write_occupancy_map(a.out, m);
  std::printf("%s: %d x %d cells of %.3g m from (%.2f, %.2f)\n", a.out.c_str(), m.grid.width, m.grid.height,
              m.grid.resolution, m.grid.origin.x(), m.grid.origin.y());
}

struct Scan2dArgs {
  std::string world, pose, out;
  double height = 0.3;
  sim::PlanarLidarOptions lidar;
};

void run_scan2d(const Scan2dArgs& a) {
  const sim::World world = sim::read_world(a.world);
  const std::vector<double> p = parse_number_list("--pose", a.pose, 3);
  Vector6d v = Vector6d::Zero();
  v << p[0], p[1], world.ground.height(p[0], p[1]) + a.height, 0, 0, p[2];
  const Eigen::Isometry3d sensor = pose_from_vector(v);
  const LaserScan scan = sim::planar_scan(sim::RayCaster(world), sensor, sensor, 0, 0, a.lidar);
  std::vector<Eigen::Vector2f> xy;
  const LaserScanCounts c = laser_scan_points(scan, xy);
  std::vector<Eigen::Vector3f> points;
  for (const Eigen::Vector2f& q : xy) points.emplace_back(q.x(), q.y(), 0.f);
  io::write_pcd(a.out, xyz_cloud(points), io::PcdData::Binary);
  std::printf("%s: %zu points of %zu beams (%zu without a return, %zu out of range)\n", a.out.c_str(), c.points,
              scan.ranges.size(), c.non_finite, c.out_of_range);
}

struct Drive2dArgs {
  std::string world, route, out;
  double height = 0.3, duration = 0, speed = 0, start_time = 1.7e9, resolution = 0.05, odom_rate = 50;
  sim::PlanarLidarOptions lidar = [] {
    sim::PlanarLidarOptions o;
    o.fov_deg = 270;
    o.beams = 1081;
    return o;
  }();
  sim::OdometryNoise odom;
  std::uint64_t seed = 1;
  bool quiet = false;
};

// The recording: /tf_static (base_link -> laser, the scanner `height` above base_link), /scan
// (sensor_msgs/LaserScan, a sweep each 1 / rate s, the robot moving during it, logged when its last
// beam is in) and /odom (nav_msgs/Odometry: wheel odometry with noise, logged at its stamps); beside
// it the ground truth (100 Hz), the odometry as CSV (odom.csv), the mount (extrinsics.yaml) and the
// world's occupancy map at the scanner's height (map.yaml, map.pgm).
void run_drive2d(const Drive2dArgs& a) {
  const sim::World world = sim::read_world(a.world);
  sim::RouteOptions ro;
  ro.start_time = a.start_time;
  const auto waypoints = sim::read_route(a.route, ro);
  if (a.speed > 0) ro.speed = a.speed;
  const Trajectory base = sim::drive_route(world, waypoints, ro, a.duration > 0 ? a.duration + 1.0 : 0);
  if (base.poses.size() < 2) throw std::runtime_error("the route gives fewer than two poses");
  const double t0 = base.poses.front().t;
  const double t1 = a.duration > 0 ? std::min(base.poses.back().t, t0 + a.duration) : base.poses.back().t;
  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir);
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation().z() = a.height;

  Trajectory truth;
  for (std::int64_t i = 0; t0 + static_cast<double>(i) * 0.01 <= t1 + 1e-9; ++i)
    if (auto p = pose_at(base, t0 + static_cast<double>(i) * 0.01, 1.0)) truth.poses.push_back({t0 + static_cast<double>(i) * 0.01, *p, {}});
  io::write_tum((dir / "ground_truth.tum").string(), truth);
  {
    std::ofstream odom(dir / "odom.csv");
    odom << "t,speed,yaw_rate\n";
    char line[128];
    for (const auto& m : sim::simulate_odometry(truth, a.odom_rate, a.odom, a.seed)) {
      std::snprintf(line, sizeof line, "%.6f,%.5f,%.6f\n", m.t, m.speed, m.yaw_rate);
      odom << line;
    }
  }

  io::McapWriter w((dir / "scans.mcap").string());
  std::vector<std::byte> bytes;
  using io::msg::Type;
  const auto channel = [&](const char* topic, Type type) {
    return w.add_channel({topic, std::string(io::msg::ros2_name(type)), io::msg::ros2msg_definition(type)});
  };
  {
    io::msg::TFMessage tf;
    io::msg::TransformStamped m;
    m.header = {to_ns(t0), "base_link"};
    m.child_frame_id = "laser";
    m.translation = mount.translation();
    tf.transforms.push_back(m);
    io::msg::encode(tf, io::MessageEncoding::Cdr, bytes);
    w.write(channel("/tf_static", Type::TFMessage), to_ns(t0), to_ns(t0), bytes);
  }
  // /odom (the odometry CSV's samples) interleaved with /scan by time, as a recorder has them.
  const std::uint16_t scan_channel = channel("/scan", Type::LaserScan), odom_channel = channel("/odom", Type::Odometry);
  const std::vector<io::msg::Odometry> odometry = io::read_odometry_messages((dir / "odom.csv").string(), "odom", "base_link");
  std::size_t next_odometry = 0;
  const auto odometry_until = [&](std::int64_t ns) {
    for (; next_odometry < odometry.size() && odometry[next_odometry].header.stamp_ns <= ns; ++next_odometry) {
      const std::int64_t stamp = odometry[next_odometry].header.stamp_ns;
      io::msg::encode(odometry[next_odometry], io::MessageEncoding::Cdr, bytes);
      w.write(odom_channel, stamp, stamp, bytes);
    }
  };
  const sim::RayCaster caster(world);
  Progress progress("sim drive2d " + a.out, a.quiet);
  io::msg::LaserScan message;
  message.header.frame_id = "laser";
  sim::PlanarLidarOptions lidar = a.lidar;
  std::size_t scans = 0;
  const double period = 1 / a.lidar.rate_hz;
  for (double t = t0; t + period <= t1 + 1e-9; t = t0 + static_cast<double>(scans) * period) {
    progress.update(t - t0, t1 - t0, "s");
    const double sweep = a.lidar.fov_deg / 360 * period;
    const auto start = pose_at(base, t, 1.0), end = pose_at(base, t + sweep, 1.0);
    if (!start || !end) break;
    lidar.seed = a.seed * 1'000'003 + scans;
    message.scan = sim::planar_scan(caster, *start * mount, *end * mount, t, t - t0, lidar);
    message.header.stamp_ns = to_ns(t);
    // A driver stamps a sweep at its first beam and sends it after its last.
    const std::int64_t sent = to_ns(t + sweep);
    odometry_until(sent);
    io::msg::encode(message, io::MessageEncoding::Cdr, bytes);
    w.write(scan_channel, sent, message.header.stamp_ns, bytes);
    ++scans;
  }
  odometry_until(std::numeric_limits<std::int64_t>::max());
  w.close();
  std::ofstream(dir / "extrinsics.yaml") << "# base_link -> laser, metres and degrees\nsensor: planar\nparent_frame: base_link\n"
                                         << "child_frame: laser\nx: 0\ny: 0\nz: " << a.height << "\nroll: 0\npitch: 0\nyaw: 0\n";
  io::OccupancyMap map;
  map.grid = sim::world_footprint(world, a.height, a.resolution);
  io::write_occupancy_map((dir / "map.yaml").string(), map);
  std::fprintf(stderr, "ndtloc: planar drive of %.1f s in %s: %zu LaserScans (%d beams over %.0f deg) in %s/scans.mcap, "
               "ground truth, odometry, map.yaml\n", t1 - t0, world.name.c_str(), scans, a.lidar.beams, a.lidar.fov_deg,
               a.out.c_str());
}

}  // namespace

void add_sim_planar_commands(CLI::App* simulate) {
  auto o = std::make_shared<OccupancyArgs>();
  CLI::App* occ = simulate->add_subcommand("occupancy", "A world's footprint at a planar scanner's height as an "
                                                        "occupancy map (map_server YAML + PGM)");
  occ->add_option("--world", o->world, "World description (YAML)")->required()->check(CLI::ExistingFile);
  occ->add_option("--out", o->out, "The map's YAML (the PGM is written beside it)")->required();
  occ->add_option("--height", o->height, "Metres above the ground")->check(CLI::NonNegativeNumber);
  occ->add_option("--resolution", o->resolution, "Metres per pixel")->check(CLI::PositiveNumber);
  occ->add_option("--margin", o->margin, "Free metres around what stands in the world")->check(CLI::NonNegativeNumber);
  occ->callback([o] { run_occupancy(*o); });

  auto s = std::make_shared<Scan2dArgs>();
  CLI::App* scan = simulate->add_subcommand("scan2d", "One planar LiDAR scan of a standing scanner, as a PCD");
  scan->add_option("--world", s->world, "World description (YAML)")->required()->check(CLI::ExistingFile);
  scan->add_option("--pose", s->pose, "The scanner's x,y,yaw in the world (metres, radians)")->required();
  scan->add_option("--out", s->out, "Output PCD")->required();
  scan->add_option("--height", s->height, "Metres above the ground")->check(CLI::NonNegativeNumber);
  scan->add_option("--fov", s->lidar.fov_deg, "Field of view, degrees")->check(CLI::Range(1.0, 360.0));
  scan->add_option("--beams", s->lidar.beams, "Readings over the field of view")->check(CLI::Range(2, 100000));
  scan->add_option("--range-max", s->lidar.range_max, "Metres")->check(CLI::PositiveNumber);
  scan->add_option("--noise", s->lidar.range_noise, "Range noise, standard deviation (m)")->check(CLI::NonNegativeNumber);
  scan->add_option("--seed", s->lidar.seed, "Seed of the noise");
  scan->callback([s] { run_scan2d(*s); });

  auto d = std::make_shared<Drive2dArgs>();
  CLI::App* drive = simulate->add_subcommand("drive2d", "A robot with a planar LiDAR driving a route: a LaserScan "
                                                        "recording, the ground truth, odometry and the occupancy map");
  drive->add_option("--world", d->world, "World description (YAML, e.g. maps/indoor/world.yaml)")->required()->check(CLI::ExistingFile);
  drive->add_option("--route", d->route, "Route (YAML: waypoints, speed, corner_radius, ...)")->required()->check(CLI::ExistingFile);
  drive->add_option("--out", d->out, "Output directory (scans.mcap: /scan, /odom, /tf_static; ground_truth.tum, odom.csv, "
                                     "extrinsics.yaml, map.yaml, map.pgm)")
      ->required();
  drive->add_option("--duration", d->duration, "Seconds to drive (0: the whole route)")->check(CLI::NonNegativeNumber);
  drive->add_option("--speed", d->speed, "Cruising speed (m/s), overriding the route's");
  drive->add_option("--height", d->height, "The scanner above base_link, metres")->check(CLI::NonNegativeNumber);
  drive->add_option("--fov", d->lidar.fov_deg, "Field of view, degrees (270, 360, ...)")->check(CLI::Range(1.0, 360.0));
  drive->add_option("--beams", d->lidar.beams, "Readings a sweep")->check(CLI::Range(2, 100000));
  drive->add_option("--rate", d->lidar.rate_hz, "Sweeps a second")->check(CLI::PositiveNumber);
  drive->add_option("--range-max", d->lidar.range_max, "Metres")->check(CLI::PositiveNumber);
  drive->add_option("--noise", d->lidar.range_noise, "Range noise, standard deviation (m)")->check(CLI::NonNegativeNumber);
  drive->add_option("--dropout", d->lidar.dropout, "Probability that a reading is lost")->check(CLI::Range(0.0, 1.0));
  drive->add_option("--resolution", d->resolution, "The occupancy map's metres per pixel")->check(CLI::PositiveNumber);
  drive->add_option("--start-time", d->start_time, "Seconds since the epoch at the start");
  drive->add_option("--seed", d->seed, "Seed of the noise");
  drive->add_flag("--quiet", d->quiet, "No progress line");
  drive->callback([d] { run_drive2d(*d); });
}

}  // namespace ndtloc::tools
