// `ndtloc localize`: the daemon's localizer over a recording (a folder of scans, or a bag's cloud or
// packet topic) as fast as it can, without DDS: a line per scan, a final report, and - given a
// reference trajectory - `ndtloc eval`'s errors.
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "ndtloc/core/data_scale.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/compiled_map.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/scan_folder.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/runtime/daemon.hpp"
#include "ndtloc/runtime/stop_signal.hpp"
#include "run_report.hpp"

namespace ndtloc::tools {
namespace {

struct LocalizeArgs {
  std::string map, scans, times, bag, cloud_topic, config, trajectory;
  std::vector<double> initial_pose;
  std::string initial_from, poses_format = "", reference, reference_format = "", reference_times;
  bool json = false;
};

// KITTI or TUM by what the file says, unless told: 12 numbers a line is KITTI.
io::PoseFormat guess_format(const std::string& path, const std::string& told) {
  if (!told.empty()) return io::parse_pose_format(told);
  std::FILE* f = std::fopen(path.c_str(), "r");
  if (!f) throw std::runtime_error(path + ": cannot open");
  char line[4096] = "";
  while (std::fgets(line, sizeof line, f) && (line[0] == '#' || line[0] == '\n')) {
  }
  std::fclose(f);
  int n = 0;
  for (char* p = std::strtok(line, " \t,\r\n"); p; p = std::strtok(nullptr, " \t,\r\n")) ++n;
  return n == 12 ? io::PoseFormat::Kitti : io::PoseFormat::Tum;
}

// A folder of scans against a PCD map with no scale configured: the NDT's resolution and the scan's
// leaf from the first scan's reach and the map's density, said on stderr and in the report.
std::optional<DataScale> derive_scale(const LocalizeArgs& a, runtime::RunConfig& c) {
  if (c.scale_given || a.scans.empty() || c.planar_2d || io::is_compiled_map(a.map) || !std::filesystem::is_regular_file(a.map))
    return std::nullopt;
  const io::ScanFolder folder = io::read_scan_folder(a.scans, a.times);
  const std::vector<Eigen::Vector3f> scan = finite_points(io::read_scan(folder.files.front()));
  const DataScale s = data_scale(scan, finite_points(io::read_map_cloud(a.map)), c.map.min_points);
  c.map.resolution = s.resolution;
  c.map_resolutions.clear();  // the default levels: 4, 2 and 1 times it
  c.filter.leaf = Eigen::Vector3d::Constant(s.resolution);
  std::fprintf(stderr,
               "ndtloc localize: NDT resolution and scan leaf %g m: the first scan reaches %.0f m (a hundredth: %g m), "
               "%.0f %% of the map's points in Gaussians at it (map.resolution and filter.leaf override)\n",
               s.resolution, s.scan_reach, s.from_reach, 100 * s.map_share);
  return s;
}

int run_localize(const LocalizeArgs& a) {
  runtime::install_stop_handlers();
  runtime::RunConfig c;
  if (!a.config.empty()) {
    c = runtime::read_run_config(a.config, /*need_source=*/false);
  } else {
    c.filter.leaf = Eigen::Vector3d::Constant(1.0);  // as a configuration without a filter section
    c.filter.intensity = false;
  }
  c.map_pcd = a.map;
  const std::optional<DataScale> scale = derive_scale(a, c);
  if (!a.scans.empty()) {
    c.source = "scans", c.scans = a.scans, c.scan_times = a.times;
  } else {
    c.source = "bag", c.bag = a.bag, c.bag_topic = a.cloud_topic;
    if (c.odometry_bag.empty()) c.odometry_bag = a.bag;  // the config's odometry / imu bag_topic: of this recording
    if (c.imu_bag.empty()) c.imu_bag = a.bag;
  }
  c.speed = 0;
  c.dds = false;
  c.trajectory_out = a.trajectory;
  c.print_scans = !a.json;
  if (a.initial_pose.size() == 6) {
    c.initial_pose = runtime::pose_vector_from_degrees(a.initial_pose);
  } else if (!a.initial_from.empty()) {
    const std::string times = a.reference_times.empty() ? a.times : a.reference_times;
    const Trajectory t = io::read_poses(a.initial_from, guess_format(a.initial_from, a.poses_format), times);
    if (t.poses.empty()) throw std::runtime_error(a.initial_from + ": no poses");
    c.initial_pose = vector_from_pose(t.poses.front().pose);
  }
  // The reference as TUM for the session's per-scan errors and the report; a file of our own for KITTI.
  const bool kitti_reference = !a.reference.empty() && guess_format(a.reference, a.reference_format) == io::PoseFormat::Kitti;
  const ScratchFile reference_tum(kitti_reference ? "ndtloc-reference" : "");
  if (!a.reference.empty()) {
    if (!kitti_reference) {
      c.ground_truth = a.reference;
    } else {
      const std::string times = a.reference_times.empty() ? a.times : a.reference_times;
      if (times.empty() && a.scans.empty()) throw std::runtime_error("--reference in KITTI format needs --reference-times");
      const std::string t = !times.empty() ? times : (std::filesystem::path(a.scans) / "times.txt").string();
      const std::string found = std::filesystem::exists(t) ? t : (std::filesystem::path(a.scans).parent_path() / "times.txt").string();
      io::write_tum(reference_tum.path.string(), io::read_kitti_poses(a.reference, io::read_times(found)));
      c.ground_truth = reference_tum.path.string();
    }
  }
  const auto summary = run_daemon(c);
  auto j = report_run(summary, c, "ndtloc localize", a.json);
  if (scale)
    j["scale"] = {{"resolution", scale->resolution}, {"scan_reach_m", scale->scan_reach},
                  {"from_reach", scale->from_reach}, {"map_share_in_gaussians", scale->map_share}};
  if (a.json) std::printf("%s\n", j.dump(2).c_str());
  return 0;
}

}  // namespace

void add_localize_command(CLI::App& app) {
  auto a = std::make_shared<LocalizeArgs>();
  CLI::App* cmd = app.add_subcommand("localize", "The daemon's localizer over a recording, as fast as it can (no DDS)");
  cmd->add_option("--map", a->map, "the map (PCD)")->required()->check(CLI::ExistingFile);
  auto* scans = cmd->add_option("--scans", a->scans, "a folder of .pcd or KITTI .bin scans (base_link frame unless the config's frames say)");
  cmd->add_option("--times", a->times, "the scans' times, one a line (default: times.txt in or beside the folder)");
  auto* bag = cmd->add_option("--bag", a->bag, "a .bag, .db3, .mcap or rosbag2 directory");
  cmd->add_option("--cloud-topic", a->cloud_topic, "the bag's PointCloud2, VelodyneScan or Ouster packet topic");
  scans->excludes(bag);
  cmd->add_option("--initial-pose", a->initial_pose, "x,y,z,roll,pitch,yaw (metres, degrees)")->delimiter(',')->expected(6);
  cmd->add_option("--initial-from", a->initial_from, "start at the first pose of this trajectory (KITTI or TUM)");
  cmd->add_option("--poses-format", a->poses_format, "format of --initial-from (default: by its columns)")->check(CLI::IsMember({"kitti", "tum"}));
  cmd->add_option("--config", a->config, "a daemon configuration for the NDT, filter, localizer and frames sections")->check(CLI::ExistingFile);
  cmd->add_option("--trajectory", a->trajectory, "write the estimate here (TUM)")->required();
  cmd->add_option("--reference", a->reference, "a reference trajectory to report the errors against (KITTI or TUM)");
  cmd->add_option("--reference-format", a->reference_format, "format of --reference (default: by its columns)")->check(CLI::IsMember({"kitti", "tum"}));
  cmd->add_option("--reference-times", a->reference_times, "times of a KITTI reference (default: the scans' times)");
  cmd->add_flag("--json", a->json, "the final report as JSON on stdout, no line per scan");
  cmd->callback([a] {
    if (a->scans.empty() && a->bag.empty()) throw CLI::ValidationError("--scans or --bag", "give one source");
    if (!a->bag.empty() && a->cloud_topic.empty()) throw CLI::ValidationError("--cloud-topic", "needed with --bag");
    std::exit(run_localize(*a));
  });
}

}  // namespace ndtloc::tools
