// `ndtloc sim sequence`: the keyframes of a drive through a simulated world, written as the real
// sequences of a LiDAR SLAM run are shared (scans/NNNNNN.pcd in base_link, poses_kitti.txt,
// times.txt), so the simulator's sensors - spinning, or a narrow-field solid-state rosette - go
// through `ndtloc map build` and `ndtloc localize --scans` exactly as recorded ones do.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "progress.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/runtime/run_config.hpp"
#include "ndtloc/sim/raycast.hpp"
#include "ndtloc/sim/route.hpp"
#include "ndtloc/sim/static_scan.hpp"

namespace ndtloc::tools {
namespace {

struct SimSequenceArgs {
  std::string world, route, out, sensor = "vlp32c";
  double every = 2.0, every_deg = 15.0, speed = 0, duration = 0, start_time = 1'700'000'000.0;
  double noise = 0.02, dropout = 0, beam_divergence_mrad = 0;
  std::vector<double> mount{0.0, 0.0, 1.9, 0.0, 0.0, 0.0};
  std::uint64_t seed = 1;
  bool quiet = false;
};

// The drive's poses a keyframe apart: the first, then each once base_link has moved `every` metres
// or turned `every_deg` since the last (as a SLAM front end keeps them).
Trajectory keyframes_of(const Trajectory& drive, double every, double every_deg) {
  Trajectory keys;
  for (const StampedPose& p : drive.poses) {
    if (!keys.poses.empty()) {
      const Eigen::Isometry3d d = keys.poses.back().pose.inverse() * p.pose;
      if (d.translation().norm() < every && Eigen::AngleAxisd(d.linear()).angle() < every_deg * M_PI / 180) continue;
    }
    keys.poses.push_back({p.t, p.pose, {}});
  }
  return keys;
}

void run_sim_sequence(const SimSequenceArgs& a) {
  const auto start = std::chrono::steady_clock::now();
  sim::StaticScanOptions so;
  if (a.sensor == "avia") {
    so.rosette = sim::RosettePattern{};
  } else if (const auto model = drivers::parse_velodyne_model(a.sensor)) {
    so.model = *model;
  } else {
    throw std::invalid_argument("--sensor " + a.sensor + ": simulated are vlp16, vlp32c, hdl32e (spinning) and avia (a "
                                "70 deg solid-state rosette)");
  }
  so.base_from_sensor = pose_from_vector(runtime::pose_vector_from_degrees(a.mount));
  so.range_noise = a.noise, so.dropout = a.dropout, so.beam_divergence = a.beam_divergence_mrad * 1e-3;

  const sim::World world = sim::read_world(a.world);
  sim::RouteOptions ro;
  ro.start_time = a.start_time;
  const auto waypoints = sim::read_route(a.route, ro);
  if (a.speed > 0) ro.speed = a.speed;
  const Trajectory drive = sim::drive_route(world, waypoints, ro, a.duration);
  const Trajectory keys = keyframes_of(drive, a.every, a.every_deg);
  if (keys.poses.size() < 2) throw std::runtime_error("the drive gives fewer than two keyframes: a longer route, or a smaller --every");

  const std::filesystem::path dir(a.out);
  std::filesystem::create_directories(dir / "scans");
  const sim::RayCaster caster(world);
  Progress progress("sim sequence", a.quiet);
  std::size_t points = 0;
  for (std::size_t k = 0; k < keys.poses.size(); ++k) {
    so.seed = a.seed * 1000003 + k;
    so.time = keys.poses[k].t - drive.poses.front().t;
    const std::vector<Eigen::Vector3f> scan = sim::static_scan(caster, keys.poses[k].pose, so);
    points += scan.size();
    char name[32];
    std::snprintf(name, sizeof name, "%06zu.pcd", k);
    io::write_pcd((dir / "scans" / name).string(), xyz_cloud(scan), io::PcdData::BinaryCompressed);
    progress.update(static_cast<double>(k + 1), static_cast<double>(keys.poses.size()), "keyframes");
  }
  io::write_kitti_poses((dir / "poses_kitti.txt").string(), (dir / "times.txt").string(), keys);
  std::fprintf(stderr, "ndtloc: %s sequence in %s: %zu keyframes over %.1f s, %zu points a keyframe on average, in %s (%.1f s)\n",
               a.sensor.c_str(), world.name.c_str(), keys.poses.size(), keys.poses.back().t - keys.poses.front().t,
               points / keys.poses.size(), a.out.c_str(),
               std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
}

}  // namespace

void add_sim_sequence_command(CLI::App* sim) {
  auto a = std::make_shared<SimSequenceArgs>();
  CLI::App* c = sim->add_subcommand("sequence", "Keyframes of a drive as a SLAM run shares them: scans/NNNNNN.pcd, "
                                                "poses_kitti.txt, times.txt (for `map build` and `localize --scans`)");
  c->add_option("--world", a->world, "World description (YAML)")->required()->check(CLI::ExistingFile);
  c->add_option("--route", a->route, "Route (YAML: waypoints: [[x, y], ...], speed: m/s)")->required()->check(CLI::ExistingFile);
  c->add_option("--sensor", a->sensor, "vlp16 | vlp32c | hdl32e (spinning) | avia (70 deg solid-state rosette)");
  c->add_option("--every", a->every, "A keyframe each time base_link moved this far (m) ...")->check(CLI::PositiveNumber);
  c->add_option("--every-deg", a->every_deg, "... or turned this much (degrees)")->check(CLI::PositiveNumber);
  c->add_option("--speed", a->speed, "Cruising speed (m/s), overriding the route's");
  c->add_option("--duration", a->duration, "Seconds of the route (0: all of it)")->check(CLI::NonNegativeNumber);
  c->add_option("--start-time", a->start_time, "Seconds since the epoch at the start of the drive");
  c->add_option("--mount", a->mount, "base_link -> sensor: x y z (m) roll pitch yaw (degrees)")->expected(6);
  c->add_option("--noise", a->noise, "Range noise, standard deviation (m)")->check(CLI::NonNegativeNumber);
  c->add_option("--dropout", a->dropout, "Probability that a return is lost")->check(CLI::Range(0.0, 1.0));
  c->add_option("--beam-divergence", a->beam_divergence_mrad,
                "Beam divergence, full angle (mrad): mixed pixels at depth edges; 0: none")
      ->check(CLI::NonNegativeNumber);
  c->add_option("--seed", a->seed, "Seed of the noise, dropouts and mixed pixels");
  c->add_option("--out", a->out, "Output directory")->required();
  c->add_flag("--quiet", a->quiet, "No progress line");
  c->callback([a] { run_sim_sequence(*a); });
}

}  // namespace ndtloc::tools
