// `ndtloc map build`: a map from a trajectory - a folder of scans (a SLAM run's keyframes, a dataset's
// sequence) moved by their poses and voxel-merged into one PCD. `map tile`, `map compile`, `map merge`:
// large maps as Autoware-style tiles, and compiled per tile into MAP.ndt.
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "ndtloc/core/map_accumulator.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/io/compiled_map.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/scan_folder.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/runtime/map_datum.hpp"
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

// The datum travels with the map: MAP.datum.yaml beside the input is copied beside the output.
void copy_datum(const std::string& from, const std::string& to) {
  const std::string source = runtime::map_datum_path(from);
  std::error_code ec;
  if (std::filesystem::exists(source))
    std::filesystem::copy_file(source, runtime::map_datum_path(to), std::filesystem::copy_options::overwrite_existing, ec);
  if (ec) throw std::runtime_error(runtime::map_datum_path(to) + ": " + ec.message());
}

struct TileArgs {
  std::string in, out;
  double size = 20;
  bool json = false;
};

void run_tile(const TileArgs& a) {
  const PointCloud map = io::read_pcd(a.in);
  Progress progress("tiling " + a.in, a.json);
  std::size_t dropped = 0;
  const io::TiledMapMetadata m = io::write_map_tiles(map, a.size, a.out, &dropped, [&](std::size_t done, std::size_t total) {
    progress.update(static_cast<double>(done), static_cast<double>(total), "tiles");
  });
  std::filesystem::create_directories(a.out);
  copy_datum(a.in, a.out);
  if (a.json) {
    std::printf("{\"out\": \"%s\", \"tiles\": %zu, \"size\": %g, \"points\": %zu, \"dropped\": %zu}\n", a.out.c_str(),
                m.tiles.size(), a.size, map.size() - dropped, dropped);
    return;
  }
  std::fprintf(stderr, "%s: %zu tiles of %g m, %zu points%s\n", a.out.c_str(), m.tiles.size(), a.size, map.size() - dropped,
               dropped ? (" (" + std::to_string(dropped) + " non-finite left out)").c_str() : "");
}

struct CompileArgs {
  std::string in, out, part;
  double resolution = 1.0, tile = 20, eigenvalue_ratio = 0.01;
  std::vector<double> resolutions;
  std::size_t min_points = 6;
  bool json = false;
};

void run_compile(const CompileArgs& a) {
  io::CompiledMapSettings s;
  s.tile_x = s.tile_y = a.tile;
  s.resolutions = a.resolutions.empty() ? std::vector<double>{a.resolution} : pyramid_levels(a.resolutions);
  s.min_points = static_cast<std::uint32_t>(a.min_points);
  s.eigenvalue_ratio = a.eigenvalue_ratio;
  std::size_t part = 0, parts = 1;
  if (!a.part.empty()) {
    unsigned k = 0, n = 0;
    char end = 0;
    if (std::sscanf(a.part.c_str(), "%u/%u%c", &k, &n, &end) != 2 || n < 1 || k < 1 || k > n)
      throw std::runtime_error("--part " + a.part + ": want K/N with 1 <= K <= N");
    part = k - 1, parts = n;
  }
  Progress progress("compiling " + a.out, a.json);
  const auto t0 = std::chrono::steady_clock::now();
  const std::uint64_t points = io::compile_map(a.in, s, a.out, part, parts, [&](const io::CompileProgress& p) {
    progress.update(static_cast<double>(p.tiles_done), static_cast<double>(p.tiles), "tiles");
  });
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  copy_datum(a.in, a.out);
  const io::CompiledMap m(a.out);
  std::size_t voxels = 0;
  for (const auto& t : m.tiles()) voxels += t.voxels[s.resolutions.size() - 1];
  const auto bytes = std::filesystem::file_size(a.out);
  if (a.json) {
    std::printf("{\"out\": \"%s\", \"tiles\": %zu, \"points\": %llu, \"voxels\": %zu, \"bytes\": %llu, \"seconds\": %.3f, "
                "\"points_per_second\": %.0f}\n",
                a.out.c_str(), m.tiles().size(), static_cast<unsigned long long>(points), voxels,
                static_cast<unsigned long long>(bytes), seconds, static_cast<double>(points) / std::max(seconds, 1e-9));
    return;
  }
  std::fprintf(stderr, "%s: %zu tiles of %g m, %llu points -> %zu voxels at %g m, %.1f MB, %.2f s (%.1f M points/s)\n",
               a.out.c_str(), m.tiles().size(), m.settings().tile_x, static_cast<unsigned long long>(points), voxels,
               s.resolutions.back(), static_cast<double>(bytes) / 1e6, seconds, static_cast<double>(points) / std::max(seconds, 1e-9) / 1e6);
}

}  // namespace

void add_map_commands(CLI::App& app) {
  CLI::App* map = app.add_subcommand("map", "Maps: build one from scans and their poses, tile it, compile it");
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

  auto t = std::make_shared<TileArgs>();
  cmd = map->add_subcommand("tile", "Cut a PCD map into square tiles with Autoware's pointcloud_map_metadata.yaml");
  cmd->add_option("in", t->in, "the map (PCD)")->required();
  cmd->add_option("--size", t->size, "tile edge, metres (Autoware recommends ~20)")->check(CLI::PositiveNumber);
  cmd->add_option("--out", t->out, "directory for the tiles and the metadata")->required();
  cmd->add_flag("--json", t->json, "machine-readable summary, no progress line");
  cmd->callback([t] { run_tile(*t); });

  auto c = std::make_shared<CompileArgs>();
  cmd = map->add_subcommand("compile", "Fit the NDT map per tile into MAP.ndt (memory-mapped, loaded without a rebuild)");
  cmd->add_option("in", c->in, "a PCD map or a tiled map's directory")->required();
  cmd->add_option("--resolution", c->resolution, "voxel edge, metres")->check(CLI::PositiveNumber);
  cmd->add_option("--resolutions", c->resolutions, "several levels (coarse to fine), e.g. 4,2,1; as map.resolutions")
      ->delimiter(',');
  cmd->add_option("--tile", c->tile, "a PCD's tile edge, metres (a directory keeps its own)")->check(CLI::PositiveNumber);
  cmd->add_option("--min-points", c->min_points, "points a voxel needs for a Gaussian");
  cmd->add_option("--eigenvalue-ratio", c->eigenvalue_ratio, "covariance conditioning (eq. 6.11)");
  cmd->add_option("--part", c->part, "K/N: only the K-th of N shares of the tile columns (parallel processes; join with map merge)");
  cmd->add_option("--out", c->out, "the compiled map")->required();
  cmd->add_flag("--json", c->json, "machine-readable summary, no progress line");
  cmd->callback([c] { run_compile(*c); });

  auto m = std::make_shared<std::pair<std::vector<std::string>, std::string>>();
  cmd = map->add_subcommand("merge", "Join compiled parts (map compile --part) into one compiled map");
  cmd->add_option("parts", m->first, "the parts")->required();
  cmd->add_option("--out", m->second, "the compiled map")->required();
  cmd->callback([m] {
    io::merge_compiled_maps(m->first, m->second);
    copy_datum(m->first.front(), m->second);
  });
}

}  // namespace ndtloc::tools
