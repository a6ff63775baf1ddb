// `ndtloc map build`: a map from a trajectory - a folder of scans (a SLAM run's keyframes, a dataset's
// sequence) moved by their poses and voxel-merged into one PCD.
#include <cstdio>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "ndtloc/core/map_accumulator.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/scan_folder.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "progress.hpp"

namespace ndtloc::tools {
namespace {

struct BuildArgs {
  std::string scans, poses, format = "kitti", times, out;
  double leaf = 0.2, max_gap = 0.2;
  std::size_t every = 1;
  bool json = false;
};

void run_build(const BuildArgs& a) {
  const io::ScanFolder folder = io::read_scan_folder(a.scans, a.times);
  const io::PoseFormat format = io::parse_pose_format(a.format);
  const Trajectory poses = io::read_poses(a.poses, format, format == io::PoseFormat::Kitti ? (a.times.empty() ? "" : a.times) : "");
  // KITTI poses are one per scan, in order; TUM poses are looked up at the scans' times.
  if (format == io::PoseFormat::Kitti && poses.poses.size() != folder.files.size())
    throw std::runtime_error(a.poses + ": " + std::to_string(poses.poses.size()) + " poses for " +
                             std::to_string(folder.files.size()) + " scans in " + a.scans);
  MapAccumulator map(a.leaf);
  Progress progress("building " + a.out, a.json);
  std::size_t without_pose = 0, points_in = 0;
  for (std::size_t i = 0; i < folder.files.size(); i += a.every) {
    progress.update(static_cast<double>(i), static_cast<double>(folder.files.size()), "scans");
    std::optional<Eigen::Isometry3d> pose;
    if (format == io::PoseFormat::Kitti) pose = poses.poses[i].pose;
    else pose = pose_at(poses, folder.times[i], a.max_gap);
    if (!pose) {
      ++without_pose;
      continue;
    }
    const PointCloud cloud = with_float_xyz(io::read_scan(folder.files[i]));
    points_in += cloud.size();
    map.add(*PointView::of(cloud), *pose);
  }
  const auto points = map.points();
  io::write_pcd(a.out, xyz_cloud(points), io::PcdData::Binary);
  if (a.json) {
    std::printf("{\"out\": \"%s\", \"scans\": %zu, \"without_pose\": %zu, \"points_in\": %zu, \"points\": %zu}\n", a.out.c_str(),
                map.scans(), without_pose, points_in, points.size());
    return;
  }
  std::fprintf(stderr, "%s: %zu points (leaf %.2f m) from %zu scans (%zu points)%s\n", a.out.c_str(), points.size(), a.leaf,
               map.scans(), points_in, without_pose ? (", " + std::to_string(without_pose) + " scans without a pose").c_str() : "");
}

}  // namespace

void add_map_commands(CLI::App& app) {
  CLI::App* map = app.add_subcommand("map", "Maps: build one from scans and their poses");
  map->require_subcommand(1);
  auto a = std::make_shared<BuildArgs>();
  CLI::App* cmd = map->add_subcommand("build", "A map from a folder of scans moved by their poses, voxel-merged");
  cmd->add_option("--scans", a->scans, "folder of .pcd or KITTI .bin scans, in name order")->required();
  cmd->add_option("--poses", a->poses, "world <- body poses (KITTI: one per scan; TUM: at the scans' times)")->required();
  cmd->add_option("--format", a->format, "pose format")->check(CLI::IsMember({"kitti", "tum"}));
  cmd->add_option("--times", a->times, "the scans' times (default: times.txt in or beside the folder)");
  cmd->add_option("--leaf", a->leaf, "voxel size of the map, metres")->check(CLI::PositiveNumber);
  cmd->add_option("--every", a->every, "use every N-th scan")->check(CLI::PositiveNumber);
  cmd->add_option("--max-gap", a->max_gap, "TUM: seconds between poses a scan's time may fall into");
  cmd->add_option("--out", a->out, "the map (binary PCD)")->required();
  cmd->add_flag("--json", a->json, "machine-readable summary, no progress line");
  cmd->callback([a] { run_build(*a); });
}

}  // namespace ndtloc::tools
