// `ndtloc globalize`: where in a map one scan was taken, with no pose to start from (core's
// global_search); or, with --scans, each scan of a folder against its ground truth.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "json.hpp"
#include "number_list.hpp"
#include "progress.hpp"
#include "ndtloc/core/global_search.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/runtime/map_datum.hpp"

namespace ndtloc::tools {
namespace {

using Clock = std::chrono::steady_clock;
constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct GlobalizeArgs {
  std::string map, scan, scans, area, gnss, datum, gravity, resolutions = "4,2,1", yaw;
  double resolution = 1.0, leaf = 1.0, budget_ms = 0, min_nvtl = 0, truth_disk = 0;
  double found_m = 0.5, found_deg = 2.0;
  int threads = 0, candidates = 8;
  bool json = false, quiet = false;
};

// What every query shares: the map's levels, its coarse grid, the registration.
struct Searcher {
  NdtPyramid maps;
  ScoreGrid grid;
  NdtRegistration ndt;
  GlobalSearchOptions options;
  VoxelGridOptions filter;
  double build_ms = 0;
};

std::vector<Eigen::Vector3f> scan_points(const std::string& path, const VoxelGridOptions& filter) {
  const PointCloud cloud = io::read_pcd(path);
  const std::vector<Eigen::Vector3f> points = finite_points(cloud);
  return filter.leaf.x() > 0 ? voxel_grid(points, filter) : points;
}

void write_hypotheses(Json& j, const GlobalSearchResult& r) {
  j.key("hypotheses").begin_array();
  for (const GlobalHypothesis& h : r.hypotheses) {
    j.begin_object().key("transform").begin_array();
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 4; ++col) j.value(h.pose.matrix()(row, col));
    j.end_array();
    j.field("score", h.score).field("nvtl", h.match.nvtl).field("reason", to_string(h.match.reason)).end_object();
  }
  j.end_array();
}

void run_globalize(const GlobalizeArgs& a) {
  if (a.scan.empty() == a.scans.empty()) throw std::invalid_argument("give --scan SCAN.pcd or --scans DIR");
  GlobalSearchPrior prior;
  if (!a.area.empty()) {
    const auto v = parse_number_list("--area", a.area, 3);
    prior.center = Eigen::Vector2d(v[0], v[1]), prior.radius = v[2];
  }
  if (!a.gnss.empty()) {
    if (!prior.center) {
      const auto v = parse_number_list("--gnss", a.gnss, 3);
      const std::string datum_file = a.datum.empty() ? runtime::map_datum_path(a.map) : a.datum;
      const runtime::MapDatum datum = runtime::read_map_datum_file(datum_file);
      const Eigen::Vector3d enu = runtime::enu_of_wgs84(datum.origin, {v[0], v[1], datum.origin.altitude});
      const Eigen::Vector3d in_map = datum.map_from_enu() * enu;
      // A disk of three standard deviations (and never under 2 m: the fix's own rounding).
      prior.center = in_map.head<2>(), prior.radius = std::max(2.0, 3 * v[2]);
    } else {
      throw std::invalid_argument("give --area or --gnss, not both");
    }
  }
  if (!a.gravity.empty()) {
    const auto v = parse_number_list("--gravity", a.gravity, 3);
    prior.up = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (!a.yaw.empty()) {
    const auto v = parse_number_list("--yaw", a.yaw, 2);
    prior.yaw = v[0] / kDeg, prior.yaw_tolerance = v[1] / kDeg;
  }

  const auto t0 = Clock::now();
  const PointCloud map_cloud = io::read_pcd(a.map);
  const std::vector<Eigen::Vector3f> map_points = finite_points(map_cloud);
  std::vector<double> resolutions = parse_number_list("--resolutions", a.resolutions, 0);
  if (std::find(resolutions.begin(), resolutions.end(), a.resolution) == resolutions.end()) resolutions.push_back(a.resolution);
  for (const double r : resolutions)
    if (r < a.resolution) throw std::invalid_argument("--resolutions: every level is coarser than --resolution");
  NdtOptions ndt;
  ndt.threads = a.threads;
  Searcher s{NdtPyramid::build(map_points, resolutions), {}, NdtRegistration(ndt), {}, {}, 0};
  s.grid = ScoreGrid::build(s.maps.finest());
  s.build_ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  s.options.budget_ms = a.budget_ms;
  s.options.threads = a.threads;
  s.options.min_nvtl = a.min_nvtl;
  s.options.candidates = a.candidates;

  s.filter.leaf = Eigen::Vector3d::Constant(a.leaf);

  if (!a.scan.empty()) {
    const std::vector<Eigen::Vector3f> points = scan_points(a.scan, s.filter);
    const GlobalSearchResult r = global_search(s.grid, s.maps, s.ndt, points, prior, s.options);
    if (a.json) {
      Json j;
      j.begin_object();
      write_hypotheses(j, r);
      j.field("accepted", r.accepted).field("reason", r.reason).field("ambiguity", r.ambiguity);
      j.field("time_ms", r.time_ms).field("evaluated", r.evaluated).field("yaws", r.yaws);
      j.field("scan_points", r.scan_points).field("complete", r.complete).field("build_ms", s.build_ms);
      j.end_object();
      std::printf("%s\n", j.str().c_str());
      return;
    }
    std::printf("map          %zu voxels at %.3g m, coarse grid %d x %d cells of %.2f m from %zu voxels (%.1f ms)\n",
                s.maps.finest().size(), a.resolution, s.grid.width(), s.grid.height(), s.grid.cell(), s.grid.band_voxels(),
                s.build_ms);
    std::printf("scan         %zu points, %zu upright for the coarse score, %d headings\n", points.size(), r.scan_points, r.yaws);
    for (std::size_t k = 0; k < r.hypotheses.size(); ++k) {
      const Vector6d p = vector_from_pose(r.hypotheses[k].pose);
      std::printf("%s %zu  x %9.3f y %9.3f z %7.3f yaw %7.2f deg  coarse %.3f  NVTL %.3f (%s)\n",
                  k == 0 ? "best        " : "            ", k + 1, p[0], p[1], p[2], p[5] * kDeg, r.hypotheses[k].score,
                  r.hypotheses[k].match.nvtl, std::string(to_string(r.hypotheses[k].match.reason)).c_str());
    }
    std::printf("%s\n", r.accepted ? "accepted" : ("not accepted: " + r.reason).c_str());
    std::printf("ambiguity    %.3f (runner-up's NVTL / best's)\n", r.ambiguity);
    std::printf("time         %.1f ms, %zu coarse nodes scored%s\n", r.time_ms, r.evaluated,
                r.complete ? "" : " (the budget ran out)");
    return;
  }

  // A folder: NNN.pcd with truth.tum (stamp NNN) and off_road.txt, as `ndtloc sim scans` writes it.
  const std::filesystem::path dir = a.scans;
  std::vector<std::filesystem::path> files;
  for (const auto& e : std::filesystem::directory_iterator(dir))
    if (e.path().extension() == ".pcd") files.push_back(e.path());
  std::sort(files.begin(), files.end());
  if (files.empty()) throw std::invalid_argument("--scans " + a.scans + ": no .pcd file there");
  const Trajectory truth = io::read_tum((dir / "truth.tum").string());
  std::set<int> off_road;
  if (std::ifstream in(dir / "off_road.txt"); in)
    for (int k; in >> k;) off_road.insert(k);
  struct Tally {
    int queries = 0, found = 0, best_right = 0, wrong_accepted = 0, not_accepted = 0;
    std::vector<double> times;
  } road, off;
  Progress progress("globalize", a.quiet || a.json);
  std::size_t done = 0;
  std::uint64_t key = 0x5eedu;
  for (const auto& file : files) {
    const int index = std::stoi(file.stem().string());
    const auto true_pose = pose_at(truth, index, 0.5, kSameStamp);
    if (!true_pose) throw std::invalid_argument(file.string() + ": truth.tum has no pose at stamp " + std::to_string(index));
    GlobalSearchPrior p = prior;
    if (a.truth_disk > 0) {
      // A disk of that radius around a point drawn within half of it from the truth (seeded).
      key = key * 6364136223846793005ull + 1442695040888963407ull;
      const double angle = static_cast<double>(key >> 11) * (2 * M_PI / 9007199254740992.0);
      const double off = 0.5 * a.truth_disk * static_cast<double>((key * 0x9E3779B97F4A7C15ull) >> 11) / 9007199254740992.0;
      p.center = true_pose->translation().head<2>() + off * Eigen::Vector2d(std::cos(angle), std::sin(angle));
      p.radius = a.truth_disk;
    }
    const std::vector<Eigen::Vector3f> points = scan_points(file.string(), s.filter);
    const GlobalSearchResult r = global_search(s.grid, s.maps, s.ndt, points, p, s.options);
    const auto right = [&](const Eigen::Isometry3d& pose) {
      return (pose.translation() - true_pose->translation()).norm() <= a.found_m &&
             Eigen::AngleAxisd(true_pose->linear().transpose() * pose.linear()).angle() * kDeg <= a.found_deg;
    };
    const bool best_right = !r.hypotheses.empty() && right(r.hypotheses.front().pose);
    Tally& t = off_road.count(index) ? off : road;
    ++t.queries;
    t.times.push_back(r.time_ms);
    if (best_right) ++t.best_right;
    if (r.accepted && best_right) ++t.found;
    if (r.accepted && !best_right) ++t.wrong_accepted;
    if (!r.accepted) ++t.not_accepted;
    if (!a.json && !a.quiet) {
      const double err = r.hypotheses.empty() ? NAN : (r.hypotheses.front().pose.translation() - true_pose->translation()).norm();
      std::printf("%s %s  %-8s best %s (%.2f m off)  NVTL %.2f  ambiguity %.2f  %.0f ms%s%s\n",
                  file.filename().string().c_str(), off_road.count(index) ? "off-road" : "road    ",
                  r.accepted ? (best_right ? "found" : "WRONG") : "refused", best_right ? "right" : "wrong", err,
                  r.hypotheses.empty() ? 0.0 : r.hypotheses.front().match.nvtl, r.ambiguity, r.time_ms,
                  r.accepted ? "" : "  ", r.accepted ? "" : r.reason.c_str());
    }
    progress.update(static_cast<double>(++done), static_cast<double>(files.size()), "scans");
  }
  const auto percentile = [](std::vector<double> v, double q) {
    if (v.empty()) return 0.0;
    std::sort(v.begin(), v.end());
    return v[std::min(v.size() - 1, static_cast<std::size_t>(q * static_cast<double>(v.size())))];
  };
  const auto report = [&](Json& j, const char* name, const Tally& t) {
    j.key(name).begin_object();
    j.field("queries", t.queries).field("found", t.found).field("best_right", t.best_right);
    j.field("wrong_accepted", t.wrong_accepted).field("not_accepted", t.not_accepted);
    j.field("time_ms_p50", percentile(t.times, 0.5)).field("time_ms_p95", percentile(t.times, 0.95));
    j.field("time_ms_max", percentile(t.times, 1.0)).end_object();
  };
  Json j;
  j.begin_object();
  report(j, "road", road);
  report(j, "off_road", off);
  j.field("build_ms", s.build_ms).end_object();
  std::printf("%s\n", j.str().c_str());
}

}  // namespace

void add_globalize_command(CLI::App& app) {
  auto a = std::make_shared<GlobalizeArgs>();
  CLI::App* cmd = app.add_subcommand("globalize", "Find where in the map a scan was taken, with no pose to start from");
  cmd->add_option("--map", a->map, "map PCD")->required()->check(CLI::ExistingFile);
  cmd->add_option("--scan", a->scan, "the scan (PCD, base_link)")->check(CLI::ExistingFile);
  cmd->add_option("--scans", a->scans, "a folder of scans NNN.pcd with truth.tum (as `ndtloc sim scans` writes): "
                                       "each searched, the share found reported")
      ->check(CLI::ExistingDirectory);
  cmd->add_option("--area", a->area, "x,y,radius: base_link is within radius metres of (x, y)");
  cmd->add_option("--gnss", a->gnss, "lat,lon,sigma: a GNSS fix (degrees, metres): searched within 3 sigma");
  cmd->add_option("--datum", a->datum, "the map's datum (default MAP.datum.yaml beside the map)")->check(CLI::ExistingFile);
  cmd->add_option("--gravity", a->gravity, "x,y,z: up in the scan's frame (an accelerometer at rest); default: level");
  cmd->add_option("--yaw", a->yaw, "heading,tolerance: yaw within tolerance of heading (degrees)");
  cmd->add_option("--resolution", a->resolution, "NDT voxel size of the finest level, metres")->check(CLI::PositiveNumber);
  cmd->add_option("--resolutions", a->resolutions, "the refinement's levels, coarse to fine (metres)");
  cmd->add_option("--leaf", a->leaf, "voxel-grid leaf of the scan, metres (0: off)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--budget-ms", a->budget_ms, "time budget (0: none, deterministic): the best so far when it runs out")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--min-nvtl", a->min_nvtl, "an absolute NVTL the best must reach besides (0: none; the fit, sharpness and contrast decide)");
  cmd->add_option("--candidates", a->candidates, "coarse poses refined with NDT")->check(CLI::PositiveNumber);
  cmd->add_option("--truth-disk", a->truth_disk, "with --scans: search a disk of this radius around each truth (a GNSS stand-in)");
  cmd->add_option("--threads", a->threads, "threads (0: all cores)")->check(CLI::NonNegativeNumber);
  cmd->add_flag("--quiet", a->quiet, "with --scans: only the summary");
  cmd->add_flag("--json", a->json, "print one JSON object");
  cmd->callback([a] { run_globalize(*a); });
}

}  // namespace ndtloc::tools
