// `ndtloc sim map`: a survey-quality map of a simulated world; `ndtloc sim drive`: a drive through
// it in the sensor's own packets, with the ground truth; `ndtloc sim bag`: a drive as a recording.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "progress.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/stamp.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/mcap_writer.hpp"
#include "ndtloc/io/odometry_csv.hpp"
#include "ndtloc/io/pcap.hpp"
#include "ndtloc/io/pcap_writer.hpp"
#include "ndtloc/io/ros_messages.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/io/urdf.hpp"
#include "ndtloc/runtime/map_datum.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "ndtloc/sim/gnss.hpp"
#include "ndtloc/sim/inertial.hpp"
#include "ndtloc/sim/ouster_encoder.hpp"
#include "ndtloc/sim/map_sampling.hpp"
#include "ndtloc/sim/ouster_sim.hpp"
#include "ndtloc/sim/route.hpp"
#include "ndtloc/sim/static_scan.hpp"
#include "ndtloc/sim/velodyne_sim.hpp"

namespace ndtloc::tools {
namespace {

struct SimMapArgs {
  std::string world, out;
  double spacing = 0.1;
  std::uint32_t seed = 1;
  std::string data = "binary_compressed";
};

void run_sim_map(const SimMapArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  const sim::World world = sim::read_world(a.world);
  const PointCloud map = sim::sample_map(world, a.spacing, a.seed);
  const io::PcdData data = a.data == "ascii" ? io::PcdData::Ascii : a.data == "binary" ? io::PcdData::Binary
                                                                                       : io::PcdData::BinaryCompressed;
  if (const auto dir = std::filesystem::path(a.out).parent_path(); !dir.empty()) std::filesystem::create_directories(dir);
  io::write_pcd(a.out, map, data);
  // The world's place on the earth goes with the map (ENU at the datum: yaw 0).
  if (world.datum)
    runtime::write_map_datum(a.out, {{world.datum->latitude, world.datum->longitude, world.datum->altitude}, 0.0});
  std::fprintf(stderr, "ndtloc: %s: %zu boxes, %zu poles and trunks, %zu crowns -> %zu points in %s (%.2f s)\n",
               world.name.c_str(), world.boxes.size(), world.cylinders.size(), world.crowns.size(), map.size(),
               a.out.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

struct SimBagArgs {
  std::string drive, out;
  bool quiet = false;
};

// A drive's files as the recording a car with ROS drivers would have made (MCAP, ROS 2 profile):
// the LiDAR packets (velodyne_msgs/VelodyneScan a rotation period each, or ouster_msgs/PacketMsg a
// packet each), /odom, /imu, /fix (gnss.csv, when there is one) and /tf_static (base_link -> sensor,
// base_link -> gps). Log times are the stamps; covariances the CSVs' defaults (io::CsvStddev).
void run_sim_bag(const SimBagArgs& a) {
  const std::filesystem::path dir = a.drive;
  const std::string out = a.out.empty() ? (dir / "drive.mcap").string() : a.out;
  std::string sensor_frame;
  const Eigen::Isometry3d base_from_sensor = runtime::read_extrinsics((dir / "extrinsics.yaml").string(), &sensor_frame);
  const bool ouster = std::filesystem::exists(dir / "metadata.json");
  io::McapWriter w(out);
  std::vector<std::byte> bytes;
  using io::msg::Type;
  const auto channel = [&](const char* topic, Type type) {
    return w.add_channel({topic, std::string(io::msg::ros2_name(type)), io::msg::ros2msg_definition(type)});
  };
  // The mounts first, as a driver stack latches them.
  {
    const std::uint16_t tf = channel("/tf_static", Type::TFMessage);
    io::msg::TFMessage m;
    const auto add = [&](const std::string& child, const Eigen::Isometry3d& t) {
      io::msg::TransformStamped s;
      s.header.frame_id = "base_link";
      s.child_frame_id = child;
      s.translation = t.translation();
      s.rotation = Eigen::Quaterniond(t.linear());
      m.transforms.push_back(s);
    };
    add(sensor_frame, base_from_sensor);
    add("gps", Eigen::Isometry3d::Identity());  // the simulated antenna is at base_link
    const auto samples = io::read_odometry_samples((dir / "odom.csv").string());
    const std::int64_t t0 = samples.empty() ? 0 : to_ns(samples.front().t);
    for (auto& s : m.transforms) s.header.stamp_ns = t0;
    io::msg::encode(m, io::MessageEncoding::Cdr, bytes);
    w.write(tf, t0, t0, bytes);
  }
  // Interleaved by time as a recorder would have them: each stream is in time order, merged here.
  struct Stamped {
    std::int64_t ns;
    std::uint16_t channel;
    std::vector<std::byte> data;
  };
  std::vector<Stamped> motion;
  const std::uint16_t odom = channel("/odom", Type::Odometry), imu = channel("/imu", Type::Imu);
  for (const auto& m : io::read_odometry_messages((dir / "odom.csv").string(), "odom", "base_link")) {
    io::msg::encode(m, io::MessageEncoding::Cdr, bytes);
    motion.push_back({m.header.stamp_ns, odom, bytes});
  }
  for (const auto& m : io::read_imu_messages((dir / "imu.csv").string(), "base_link")) {
    io::msg::encode(m, io::MessageEncoding::Cdr, bytes);
    motion.push_back({m.header.stamp_ns, imu, bytes});
  }
  if (std::filesystem::exists(dir / "gnss.csv")) {
    const std::uint16_t fix = channel("/fix", Type::NavSatFix);
    for (const auto& m : io::read_gnss_csv((dir / "gnss.csv").string(), "gps")) {
      io::msg::encode(m, io::MessageEncoding::Cdr, bytes);
      motion.push_back({m.header.stamp_ns, fix, bytes});
    }
  }
  std::stable_sort(motion.begin(), motion.end(), [](const Stamped& x, const Stamped& y) { return x.ns < y.ns; });
  std::size_t next = 0;
  const auto write_motion_until = [&](std::int64_t ns) {
    for (; next < motion.size() && motion[next].ns <= ns; ++next) w.write(motion[next].channel, motion[next].ns, motion[next].ns, motion[next].data);
  };
  // The packets, a message per rotation period (10 Hz) for Velodyne, per packet for Ouster.
  io::PcapReader pcap((dir / "packets.pcap").string());
  const std::uint16_t lidar = ouster ? channel("/os_node/lidar_packets", Type::OusterPacket)
                                     : channel("/velodyne_packets", Type::VelodyneScan);
  Progress progress("sim bag " + out, a.quiet);
  io::msg::VelodyneScan scan;
  scan.header.frame_id = sensor_frame;
  std::vector<std::vector<std::byte>> payloads;
  payloads.reserve(512);
  std::int64_t period_start = -1;
  std::size_t packets = 0;
  const auto flush = [&] {
    if (scan.packets.empty()) return;
    scan.header.stamp_ns = scan.packets.back().stamp_ns;
    write_motion_until(scan.header.stamp_ns);
    io::msg::encode(scan, io::MessageEncoding::Cdr, bytes);
    w.write(lidar, scan.header.stamp_ns, scan.header.stamp_ns, bytes);
    scan.packets.clear();
    payloads.clear();
  };
  io::UdpDatagram d;
  while (pcap.next(d)) {
    ++packets;
    progress.update(static_cast<double>(packets), 0, "packets");
    if (ouster) {
      if (d.dst_port != 7502) continue;  // the lidar port; IMU packets are the simulator's CSV
      write_motion_until(d.stamp_ns);
      io::msg::OusterPacket p{d.payload};
      io::msg::encode(p, io::MessageEncoding::Cdr, bytes);
      w.write(lidar, d.stamp_ns, d.stamp_ns, bytes);
      continue;
    }
    if (d.payload.size() != 1206) continue;  // position packets
    if (period_start < 0) period_start = d.stamp_ns;
    if (d.stamp_ns - period_start >= 100'000'000) flush(), period_start = d.stamp_ns;
    payloads.emplace_back(d.payload.begin(), d.payload.end());
    scan.packets.push_back({d.stamp_ns, payloads.back()});
  }
  flush();
  write_motion_until(std::numeric_limits<std::int64_t>::max());
  w.close();
  std::fprintf(stderr, "ndtloc: %s: %llu messages (%zu packets)\n", out.c_str(), static_cast<unsigned long long>(w.messages()),
               packets);
}

struct SimDriveArgs {
  std::string world, sensor = "vlp32c", route, trajectory, out, ouster_mode = "1024x10", ouster_profile = "rng19";
  double duration = 60, noise = 0.01, dropout = 0, max_range = 100, speed = 0, start_time = 1'700'000'000.0;
  double beam_divergence_mrad = 0;
  std::vector<double> mount{0.0, 0.0, 1.9, 0.0, 0.0, 0.0};  // base_link -> sensor: x y z roll pitch yaw
  std::uint64_t seed = 1;
  double imu_rate = 200, odom_rate = 50;
  sim::ImuNoise imu;
  sim::OdometryNoise odom;
  sim::GnssNoise gnss;
};

void run_sim_drive(const SimDriveArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  const bool ouster = a.sensor.rfind("os1-", 0) == 0;
  const auto model = drivers::parse_velodyne_model(a.sensor);
  if (!ouster && !model)
    throw std::invalid_argument("--sensor " + a.sensor + ": simulated are vlp16, vlp32c, hdl32e, os1-64, os1-128");
  const sim::World world = sim::read_world(a.world);
  Trajectory base;
  if (!a.trajectory.empty()) {
    base = io::read_tum(a.trajectory);
  } else {
    sim::RouteOptions ro;
    ro.start_time = a.start_time;
    const auto waypoints = sim::read_route(a.route, ro);
    if (a.speed > 0) ro.speed = a.speed;
    base = sim::drive_route(world, waypoints, ro, a.duration + 1.0);
  }
  if (base.poses.size() < 2) throw std::runtime_error("the trajectory has fewer than two poses");
  const double t0 = base.poses.front().t, t1 = std::min(base.poses.back().t, t0 + a.duration);

  const Eigen::Isometry3d base_from_sensor = pose_from_vector(runtime::pose_vector_from_degrees(a.mount));
  std::filesystem::create_directories(a.out);
  const std::filesystem::path dir(a.out);
  std::size_t packets = 0;
  {
    io::PcapWriter pcap((dir / "packets.pcap").string());
    const sim::RayCaster caster(world);
    if (ouster) {
      sim::OusterSimOptions o;
      const auto x = a.ouster_mode.find('x');
      if (x == std::string::npos) throw std::invalid_argument("--ouster-mode " + a.ouster_mode + " is not WxR (1024x10)");
      o.metadata = sim::simulated_ouster_metadata(a.sensor, std::stoul(a.ouster_mode.substr(0, x)),
                                                      std::stoi(a.ouster_mode.substr(x + 1)),
                                                      a.ouster_profile == "legacy" ? drivers::OusterProfile::Legacy
                                                                                   : drivers::OusterProfile::Rng19Rfl8Sig16Nir16);
      o.base_from_sensor = base_from_sensor;
      o.max_range = a.max_range, o.range_noise = a.noise, o.dropout = a.dropout, o.seed = a.seed;
      o.beam_divergence = a.beam_divergence_mrad * 1e-3;
      std::ofstream(dir / "metadata.json") << drivers::ouster_metadata_json(o.metadata);
      sim::simulate_ouster(caster, base, o, t0, t1, [&](std::span<const std::byte> p, std::int64_t ns) {
        pcap.write(ns, 0xC0A80164, 7502, 0xC0A80101, o.metadata.udp_port_lidar, p);  // 192.168.1.100 -> host
        ++packets;
      });
    } else {
      sim::VelodyneSimOptions o;
      o.model = *model;
      o.base_from_sensor = base_from_sensor;
      o.max_range = a.max_range, o.range_noise = a.noise, o.dropout = a.dropout, o.seed = a.seed;
      o.beam_divergence = a.beam_divergence_mrad * 1e-3;
      sim::simulate_velodyne(caster, base, o, t0, t1, [&](const sim::VelodynePacket& p, std::int64_t ns) {
        pcap.write(ns, 0xC0A801C9, 2368, 0xFFFFFFFF, 2368, p);  // 192.168.1.201 -> broadcast, as the sensor sends
        ++packets;
      });
    }
  }
  // Ground truth at 100 Hz over the drive, and the mount.
  Trajectory truth;
  for (std::int64_t i = 0; t0 + static_cast<double>(i) * 0.01 <= t1 + 1e-9; ++i) {
    const double t = t0 + static_cast<double>(i) * 0.01;
    if (auto p = pose_at(base, t, 1.0)) truth.poses.push_back({t, *p, {}});
  }
  io::write_tum((dir / "ground_truth.tum").string(), truth);
  // IMU (at base_link) and wheel odometry, with noise and wandering biases.
  {
    std::ofstream imu(dir / "imu.csv");
    imu << "t,angular_velocity_x,angular_velocity_y,angular_velocity_z,linear_acceleration_x,linear_acceleration_y,"
           "linear_acceleration_z\n";
    char line[256];
    for (const auto& m : sim::simulate_imu(truth, a.imu_rate, a.imu, a.seed)) {
      std::snprintf(line, sizeof line, "%.6f,%.6f,%.6f,%.6f,%.5f,%.5f,%.5f\n", m.t, m.angular_velocity.x(),
                    m.angular_velocity.y(), m.angular_velocity.z(), m.linear_acceleration.x(), m.linear_acceleration.y(),
                    m.linear_acceleration.z());
      imu << line;
    }
    std::ofstream odom(dir / "odom.csv");
    odom << "t,speed,yaw_rate\n";
    for (const auto& m : sim::simulate_odometry(truth, a.odom_rate, a.odom, a.seed)) {
      std::snprintf(line, sizeof line, "%.6f,%.5f,%.6f\n", m.t, m.speed, m.yaw_rate);
      odom << line;
    }
    // GNSS fixes (sensor_msgs/NavSatFix's fields), when the world says where it is on the earth.
    if (world.datum) {
      const runtime::GeoPoint origin{world.datum->latitude, world.datum->longitude, world.datum->altitude};
      std::ofstream gnss(dir / "gnss.csv");
      gnss << "t,latitude,longitude,altitude,status,variance_east,variance_north,variance_up,multipath\n";
      for (const auto& m : sim::simulate_gnss(truth, a.gnss, a.seed)) {
        const runtime::GeoPoint g = runtime::wgs84_of_enu(origin, m.position);
        const double h = m.sigma_horizontal * m.sigma_horizontal, v = m.sigma_vertical * m.sigma_vertical;
        std::snprintf(line, sizeof line, "%.6f,%.9f,%.9f,%.4f,%d,%.4f,%.4f,%.4f,%d\n", m.t, g.latitude, g.longitude,
                      g.altitude, m.status, h, h, v, m.multipath ? 1 : 0);
        gnss << line;
      }
    }
  }
  std::ofstream ext(dir / "extrinsics.yaml");
  ext << "# base_link -> sensor, metres and degrees (roll, pitch, yaw about x, y, z, applied z y x)\n"
      << "sensor: " << a.sensor << "\nparent_frame: base_link\nchild_frame: " << (ouster ? "os_sensor" : "velodyne") << "\n"
      << "x: " << a.mount[0] << "\ny: " << a.mount[1] << "\nz: " << a.mount[2] << "\nroll: " << a.mount[3]
      << "\npitch: " << a.mount[4] << "\nyaw: " << a.mount[5] << "\n";
  // The same mount as a robot description, for a robot_state_publisher or `frames: {urdf: ...}`.
  io::Urdf robot;
  robot.name = "ndtloc_sim_car";
  robot.links = {"base_link", ouster ? "os_sensor" : "velodyne"};
  robot.joints.push_back({robot.links[1] + "_joint", "fixed", "base_link", robot.links[1], base_from_sensor});
  io::write_urdf((dir / "robot.urdf").string(), robot);
  std::fprintf(stderr, "ndtloc: %s drive of %.1f s in %s: %zu packets, ground truth, IMU and odometry in %s (%.1f s)\n",
               a.sensor.c_str(), t1 - t0, world.name.c_str(), packets, a.out.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

struct SimScansArgs {
  std::string world, route, out;
  int on_road = 100, off_road = 20;
  std::uint64_t seed = 1;
  std::vector<double> mount{0.0, 0.0, 1.9, 0.0, 0.0, 0.0};
  double noise = 0.01;
  bool quiet = false;
};

// Scans of a standing VLP-32C at poses drawn along a route's roads and off them: NNN.pcd (base_link),
// truth.tum (stamp NNN) and off_road.txt (the indices drawn off the roads), for `ndtloc globalize --scans`.
void run_sim_scans(const SimScansArgs& a) {
  const sim::World world = sim::read_world(a.world);
  sim::RouteOptions ro;
  const auto waypoints = sim::read_route(a.route, ro);
  const Trajectory roads = sim::drive_route(world, waypoints, ro);
  const sim::RayCaster caster(world);
  const sim::StandingPoses poses = sim::draw_standing_poses(caster, roads, a.on_road, a.off_road, a.seed);
  sim::StaticScanOptions so;
  so.base_from_sensor = pose_from_vector(runtime::pose_vector_from_degrees(a.mount));
  so.range_noise = a.noise;
  std::filesystem::create_directories(a.out);
  const std::filesystem::path dir(a.out);
  Trajectory truth;
  std::ofstream off((dir / "off_road.txt").string());
  std::vector<Eigen::Isometry3d> all = poses.on_road;
  all.insert(all.end(), poses.off_road.begin(), poses.off_road.end());
  Progress progress("sim scans", a.quiet);
  for (std::size_t k = 0; k < all.size(); ++k) {
    so.seed = a.seed * 1000003 + k;
    const std::vector<Eigen::Vector3f> points = sim::static_scan(caster, all[k], so);
    char name[32];
    std::snprintf(name, sizeof name, "%03zu.pcd", k);
    io::write_pcd((dir / name).string(), xyz_cloud(points), io::PcdData::BinaryCompressed);
    truth.poses.push_back({static_cast<double>(k), all[k], {}});
    if (k >= poses.on_road.size()) off << k << "\n";
    progress.update(static_cast<double>(k + 1), static_cast<double>(all.size()), "scans");
  }
  io::write_tum((dir / "truth.tum").string(), truth);
}

}  // namespace

void add_sim_commands(CLI::App& app) {
  CLI::App* simulate = app.add_subcommand("sim", "Simulated worlds: maps (and, with the simulator, drives)");
  simulate->require_subcommand(1);
  auto a = std::make_shared<SimMapArgs>();
  CLI::App* map = simulate->add_subcommand("map", "A survey-quality map cloud of a world's static surfaces");
  map->add_option("--world", a->world, "World description (YAML, e.g. maps/demo/world.yaml)")
      ->required()
      ->check(CLI::ExistingFile);
  map->add_option("--out", a->out, "Output PCD")->required();
  map->add_option("--spacing", a->spacing, "Metres between neighbouring points")->check(CLI::PositiveNumber);
  map->add_option("--seed", a->seed, "Seed of the sampling jitter (with the world's own seed)");
  map->add_option("--data", a->data, "PCD encoding")->check(CLI::IsMember({"ascii", "binary", "binary_compressed"}));
  map->callback([a] { run_sim_map(*a); });

  auto d = std::make_shared<SimDriveArgs>();
  CLI::App* drive = simulate->add_subcommand("drive", "A drive through a world: the sensor's packets and the ground truth");
  drive->add_option("--world", d->world, "World description (YAML)")->required()->check(CLI::ExistingFile);
  drive->add_option("--sensor", d->sensor, "vlp16 | vlp32c | hdl32e | os1-64 | os1-128")
      ->check(CLI::IsMember({"vlp16", "vlp32c", "hdl32e", "os1-64", "os1-128"}));
  drive->add_option("--ouster-mode", d->ouster_mode, "Ouster columns x rate: 512x10, 512x20, 1024x10, 1024x20, 2048x10");
  drive->add_option("--ouster-profile", d->ouster_profile, "Ouster lidar packets: rng19 (RNG19_RFL8_SIG16_NIR16) or legacy")
      ->check(CLI::IsMember({"rng19", "legacy"}));
  auto* route = drive->add_option("--route", d->route, "Route (YAML: waypoints: [[x, y], ...], speed: m/s)")
                    ->check(CLI::ExistingFile);
  auto* traj = drive->add_option("--trajectory", d->trajectory, "Follow this base_link trajectory (TUM) instead")
                   ->check(CLI::ExistingFile);
  route->excludes(traj);
  drive->add_option("--duration", d->duration, "Seconds to drive")->check(CLI::PositiveNumber);
  drive->add_option("--out", d->out, "Output directory (packets.pcap, ground_truth.tum, extrinsics.yaml, robot.urdf, imu.csv, "
                                     "odom.csv, gnss.csv with the world's datum; metadata.json for Ouster)")
      ->required();
  drive->add_option("--seed", d->seed, "Seed of the noise and dropouts");
  drive->add_option("--noise", d->noise, "Range noise, standard deviation (m)");
  drive->add_option("--dropout", d->dropout, "Probability that a return is lost")->check(CLI::Range(0.0, 1.0));
  drive->add_option("--beam-divergence", d->beam_divergence_mrad,
                    "Beam divergence, full angle (mrad; VLP-32C 3, OS1 3.1): returns at depth edges land between "
                    "the surfaces (mixed pixels); 0: none")
      ->check(CLI::NonNegativeNumber);
  drive->add_option("--max-range", d->max_range, "Metres")->check(CLI::PositiveNumber);
  drive->add_option("--speed", d->speed, "Cruising speed (m/s), overriding the route's");
  drive->add_option("--mount", d->mount, "base_link -> sensor: x y z (m) roll pitch yaw (degrees)")->expected(6);
  drive->add_option("--start-time", d->start_time, "Seconds since the epoch at the start of the drive");
  drive->add_option("--imu-rate", d->imu_rate, "imu.csv samples a second")->check(CLI::PositiveNumber);
  drive->add_option("--odom-rate", d->odom_rate, "odom.csv samples a second")->check(CLI::PositiveNumber);
  drive->add_option("--gyro-noise", d->imu.gyro_noise, "IMU: gyro white noise per sample (rad/s)");
  drive->add_option("--gyro-bias", d->imu.gyro_bias, "IMU: initial gyro bias, up to (rad/s, per axis)");
  drive->add_option("--gyro-bias-walk", d->imu.gyro_bias_walk, "IMU: gyro bias random walk (rad/s per sqrt s)");
  drive->add_option("--accel-noise", d->imu.accel_noise, "IMU: accelerometer white noise per sample (m/s^2)");
  drive->add_option("--accel-bias", d->imu.accel_bias, "IMU: initial accelerometer bias, up to (m/s^2, per axis)");
  drive->add_option("--accel-bias-walk", d->imu.accel_bias_walk, "IMU: accelerometer bias random walk (m/s^2 per sqrt s)");
  drive->add_option("--wheel-scale", d->odom.speed_scale, "Odometry: wheel-radius error (speed x (1 + scale))");
  drive->add_option("--speed-noise", d->odom.speed_noise, "Odometry: speed white noise (m/s)");
  drive->add_option("--yaw-rate-noise", d->odom.yaw_rate_noise, "Odometry: yaw-rate white noise (rad/s)");
  drive->add_option("--gnss-rate", d->gnss.rate, "gnss.csv fixes a second (the world needs a datum)")->check(CLI::PositiveNumber);
  drive->add_option("--gnss-sigma", d->gnss.sigma_horizontal, "GNSS: horizontal white noise (m)");
  drive->add_option("--gnss-sigma-up", d->gnss.sigma_vertical, "GNSS: vertical white noise (m)");
  drive->add_option("--gnss-bias-walk", d->gnss.bias_walk, "GNSS: bias random walk (m per sqrt s)");
  drive->add_option("--gnss-outage-every", d->gnss.outage_every_s, "GNSS: an outage every this many seconds (0: none)");
  drive->add_option("--gnss-outage", d->gnss.outage_s, "GNSS: how long an outage lasts (s)");
  drive->add_option("--gnss-multipath-per-min", d->gnss.multipath_per_minute, "GNSS: multipath jumps a minute");
  drive->add_option("--gnss-multipath", d->gnss.multipath_m, "GNSS: how far a multipath jump is (m)");
  drive->callback([d] {
    if (d->route.empty() && d->trajectory.empty()) throw std::invalid_argument("give --route or --trajectory");
    run_sim_drive(*d);
  });

  auto sc = std::make_shared<SimScansArgs>();
  CLI::App* scans = simulate->add_subcommand("scans", "Scans of a standing vehicle along a route's roads and off them "
                                                      "(for global localization)");
  scans->add_option("--world", sc->world, "World description (YAML)")->required()->check(CLI::ExistingFile);
  scans->add_option("--route", sc->route, "The roads: a route (YAML), its poses drawn from")->required()->check(CLI::ExistingFile);
  scans->add_option("--on-road", sc->on_road, "Poses along the roads")->check(CLI::NonNegativeNumber);
  scans->add_option("--off-road", sc->off_road, "Poses off them (8 m or more from the route)")->check(CLI::NonNegativeNumber);
  scans->add_option("--seed", sc->seed, "Seed of the poses and the noise");
  scans->add_option("--mount", sc->mount, "base_link -> sensor: x y z (m) roll pitch yaw (degrees)")->expected(6);
  scans->add_option("--noise", sc->noise, "Range noise, standard deviation (m)");
  scans->add_option("--out", sc->out, "Output directory (NNN.pcd, truth.tum, off_road.txt)")->required();
  scans->add_flag("--quiet", sc->quiet, "No progress line");
  scans->callback([sc] { run_sim_scans(*sc); });

  auto b = std::make_shared<SimBagArgs>();
  CLI::App* bag = simulate->add_subcommand(
      "bag", "A drive as a recording (MCAP): LiDAR packets, /odom, /imu, /fix and /tf_static, for replays");
  bag->add_option("--drive", b->drive, "A folder `sim drive` wrote")->required()->check(CLI::ExistingDirectory);
  bag->add_option("--out", b->out, "The MCAP file (default: DRIVE/drive.mcap)");
  bag->add_flag("--quiet", b->quiet, "No progress line");
  bag->callback([b] { run_sim_bag(*b); });

  add_sim_sequence_command(simulate);
  add_sim_planar_commands(simulate);
}

}  // namespace ndtloc::tools
