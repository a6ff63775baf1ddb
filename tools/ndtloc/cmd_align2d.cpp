// `ndtloc align2d`: register a planar scan against a 2-D NDT map (Biber and Straßer's 2-D NDT).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "json.hpp"
#include "ndt_cli_options.hpp"
#include "number_list.hpp"
#include "ndtloc/core/ndt_2d.hpp"
#include "ndtloc/core/ndt_map_2d.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/occupancy_map.hpp"
#include "ndtloc/io/pcd.hpp"

namespace ndtloc::tools {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = 180.0 / 3.14159265358979323846;

struct Align2dArgs {
  std::string target, source, init = "0,0,0", reference, cells;
  double cell = 0.5, z_min = -kInf, z_max = kInf, source_z_min = -kInf, source_z_max = kInf;
  bool single_grid = false;
  NdtCliOptions ndt;
};

Eigen::Isometry3d planar_pose(const std::string& option, const std::string& s) {
  const std::vector<double> v = parse_number_list(option, s, 3);
  Vector6d p = Vector6d::Zero();
  p[0] = v[0], p[1] = v[1], p[5] = v[2];
  return pose_from_vector(p);
}

void run_align2d(const Align2dArgs& a) {
  const Eigen::Isometry3d guess = planar_pose("--init", a.init);
  const bool has_reference = !a.reference.empty();
  const Eigen::Isometry3d reference = has_reference ? planar_pose("--reference", a.reference) : Eigen::Isometry3d::Identity();

  std::vector<Eigen::Vector2f> source;
  for (const Eigen::Vector3f& p : finite_points(io::read_pcd(a.source)))
    if (p.z() >= a.source_z_min && p.z() <= a.source_z_max) source.emplace_back(p.x(), p.y());
  if (source.empty()) throw std::runtime_error(a.source + ": no point in the source's z range");

  const auto t0 = std::chrono::steady_clock::now();
  NdtMap2dOptions mo;
  mo.cell = a.cell;
  mo.overlapping = !a.single_grid;
  // The levels: --cells coarse to fine (the finest is the result's), or --cell and 8, 4, 2 times it.
  const std::vector<double> levels = a.cells.empty() ? std::vector<double>{8 * a.cell, 4 * a.cell, 2 * a.cell, a.cell}
                                                     : parse_number_list("--cells", a.cells);
  const NdtPyramid2d maps = NdtPyramid2d::build(io::read_planar_map_points(a.target, a.z_min, a.z_max), levels, mo);
  const NdtMap2d& map = maps.finest();
  const double build_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();

  const NdtRegistration2d ndt(a.ndt.ndt());
  double align_ms = 0;
  const NdtResult r = a.ndt.repeated([&] { return align_coarse_to_fine(ndt, maps, source, guess); }, align_ms);
  const Vector6d p = vector_from_pose(r.pose);
  const double error_m = (r.pose.translation() - reference.translation()).head<2>().norm();
  const double error_deg = std::abs(std::remainder(p[5] - vector_from_pose(reference)[5], 2 * M_PI)) * kDeg;
  const int free[3] = {0, 1, 5};  // x, y, yaw

  if (a.ndt.json) {
    Json j;
    j.begin_object().key("pose").begin_object().field("x", p[0]).field("y", p[1]).field("yaw", p[5]).end_object();
    j.field("iterations", r.iterations)
        .field("converged", r.converged)
        .field("reason", to_string(r.reason))
        .field("transform_probability", r.transform_probability)
        .field("nvtl", r.nvtl);
    j.key("covariance").begin_array();  // x, y, yaw
    for (int row : free)
      for (int col : free) j.value(r.covariance(row, col));
    j.end_array();
    j.field("covariance_valid", r.covariance_valid)
        .field("source_points", r.source_points)
        .field("matched_points", r.matched_points)
        .field("map_cells", map.size())
        .field("cell", map.cell_size())
        .field("grids", map.grids())
        .field("levels", maps.levels.size())
        .field("build_ms", build_ms)
        .field("align_ms", align_ms);
    if (has_reference) j.field("error_m", error_m).field("error_deg", error_deg);
    j.end_object();
    std::printf("%s\n", j.str().c_str());
    return;
  }
  std::printf("map          %zu cells of %.3g m in %d grid%s, built in %.1f ms, matched coarse to fine at", map.size(),
              map.cell_size(), map.grids(), map.grids() > 1 ? "s" : "", build_ms);
  for (const double c : maps.cells()) std::printf(" %.3g", c);
  std::printf(" m\n");
  std::printf("source       %zu points\n", source.size());
  std::printf("result       %s after %d iterations (%.*s)\n", std::string(to_string(r.reason)).c_str(), r.iterations,
              static_cast<int>(r.message.size()), r.message.data());
  std::printf("pose         x %.4f  y %.4f  yaw %.3f deg\n", p[0], p[1], p[5] * kDeg);
  std::printf("score        transform probability %.4f, NVTL %.4f, %zu of %zu points matched\n", r.transform_probability,
              r.nvtl, r.matched_points, r.source_points);
  std::printf("stddev       x %.4f y %.4f m, yaw %.4f deg%s\n", std::sqrt(r.covariance(0, 0)), std::sqrt(r.covariance(1, 1)),
              std::sqrt(r.covariance(5, 5)) * kDeg, r.covariance_valid ? "" : " (Hessian not definite: covariance invalid)");
  std::printf("time         %.3f ms (median of %d)\n", align_ms, std::max(1, a.ndt.repeat));
  if (has_reference) std::printf("error        %.4f m, %.4f deg from --reference\n", error_m, error_deg);
}

}  // namespace

void add_align2d_command(CLI::App& app) {
  auto a = std::make_shared<Align2dArgs>();
  CLI::App* cmd = app.add_subcommand("align2d", "Align a planar scan to a 2-D NDT map (x, y, yaw)");
  cmd->add_option("--target", a->target,
                  "map: an occupancy map's YAML (map_server format, PGM image), or a 3-D PCD / tile directory sliced "
                  "by --z-min --z-max")
      ->required();
  cmd->add_option("--source", a->source, "scan PCD: its points' x, y in the scanner's plane")->required();
  auto* single = cmd->add_option("--cell", a->cell, "2-D NDT cell size, metres (matched coarse to fine from 8 times it)")
                     ->check(CLI::PositiveNumber);
  cmd->add_option("--cells", a->cells, "the levels, matched coarse to fine (e.g. 2,1,0.5; one: a single level)")->excludes(single);
  cmd->add_flag("--single-grid", a->single_grid, "one grid of cells, not Biber and Strasser's four shifted by half a cell");
  cmd->add_option("--init", a->init, "initial guess x,y,yaw (metres, radians)");
  cmd->add_option("--reference", a->reference, "true pose x,y,yaw: report the error against it");
  cmd->add_option("--z-min", a->z_min, "a 3-D target's slice: lowest z, metres");
  cmd->add_option("--z-max", a->z_max, "a 3-D target's slice: highest z, metres");
  cmd->add_option("--source-z-min", a->source_z_min, "source points below this z are left out");
  cmd->add_option("--source-z-max", a->source_z_max, "source points above this z are left out");
  a->ndt.add_to(cmd);
  cmd->callback([a] { run_align2d(*a); });
}

}  // namespace ndtloc::tools
