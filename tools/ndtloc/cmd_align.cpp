// `ndtloc align`: register a source cloud against a target map with NDT.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "json.hpp"
#include "ndt_cli_options.hpp"
#include "number_list.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/voxel_grid.hpp"
#include "ndtloc/io/compiled_map.hpp"
#include "ndtloc/io/map_tiles.hpp"
#include "ndtloc/io/pcd.hpp"

namespace ndtloc::tools {
namespace {

struct AlignArgs {
  std::string target, source, init = "0,0,0,0,0,0", search = "direct7", reference, resolutions;
  double resolution = 1.0, leaf = 0.1;
  bool planar = false;
  NdtCliOptions ndt;
};

Vector6d parse_pose(const std::string& option, const std::string& s) {
  const std::vector<double> v = parse_number_list(option, s);
  if (v.size() != 6) throw std::invalid_argument(option + " needs six numbers: x,y,z,roll,pitch,yaw");
  return Vector6d(v.data());
}

NeighbourSearch parse_search(const std::string& s) {
  if (s == "direct1") return NeighbourSearch::Direct1;
  if (s == "direct7") return NeighbourSearch::Direct7;
  if (s == "direct27") return NeighbourSearch::Direct27;
  return NeighbourSearch::Radius;
}

double ms_since(std::chrono::steady_clock::time_point t) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t).count();
}

void run_align(const AlignArgs& a) {
  const Vector6d init = parse_pose("--init", a.init);
  const bool has_reference = !a.reference.empty();
  const Eigen::Isometry3d reference = pose_from_vector(has_reference ? parse_pose("--reference", a.reference) : Vector6d::Zero());
  const PointCloud source_cloud = io::read_pcd(a.source);

  std::vector<Eigen::Vector3f> source = finite_points(source_cloud);
  if (a.leaf > 0) {
    VoxelGridOptions vg;
    vg.leaf = Eigen::Vector3d::Constant(a.leaf);
    source = voxel_grid(source, vg);
  }
  // The levels: --resolution alone, or --resolutions coarse to fine (the finest is the result's).
  // A compiled target has its own (its voxels are indexed, not fitted again).
  const std::vector<double> levels =
      a.resolutions.empty() ? std::vector<double>{a.resolution} : parse_number_list("--resolutions", a.resolutions);
  auto t0 = std::chrono::steady_clock::now();
  const NdtPyramid maps = io::is_compiled_map(a.target)
                              ? NdtPyramid{io::read_compiled_levels(io::CompiledMap(a.target))}
                              : NdtPyramid::build(finite_points(io::read_map_cloud(a.target)), levels);
  const NdtMap& map = maps.finest();
  const double build_ms = ms_since(t0);

  NdtOptions o = a.ndt.ndt();
  o.search = parse_search(a.search);
  o.planar = a.planar;
  const NdtRegistration ndt(o);
  const Eigen::Isometry3d guess = pose_from_vector(init);
  double align_ms = 0;
  const NdtResult r = a.ndt.repeated([&] { return align_coarse_to_fine(ndt, maps, source, guess); }, align_ms);
  const Vector6d p = vector_from_pose(r.pose);
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  const double error_m = (r.pose.translation() - reference.translation()).norm();
  const double error_deg = Eigen::AngleAxisd(reference.linear().transpose() * r.pose.linear()).angle() * kDeg;

  if (a.ndt.json) {
    Json j;
    j.begin_object().key("transform").begin_array();
    for (int row = 0; row < 4; ++row)
      for (int col = 0; col < 4; ++col) j.value(r.pose.matrix()(row, col));
    j.end_array();
    j.key("pose").begin_object();
    const char* names[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    for (int i = 0; i < 6; ++i) j.field(names[i], p[i]);
    j.end_object();
    j.field("iterations", r.iterations)
        .field("converged", r.converged)
        .field("reason", to_string(r.reason))
        .field("transform_probability", r.transform_probability)
        .field("nvtl", r.nvtl);
    j.key("covariance").begin_array();
    for (int row = 0; row < 6; ++row)
      for (int col = 0; col < 6; ++col) j.value(r.covariance(row, col));
    j.end_array();
    j.field("covariance_valid", r.covariance_valid)
        .field("source_points", r.source_points)
        .field("matched_points", r.matched_points)
        .field("map_voxels", map.size())
        .field("levels", maps.levels.size())
        .field("map_bytes_per_voxel", map.bytes_per_voxel())
        .field("build_ms", build_ms)
        .field("align_ms", align_ms);
    if (has_reference) j.field("error_m", error_m).field("error_deg", error_deg);
    j.end_object();
    std::printf("%s\n", j.str().c_str());
    return;
  }
  std::printf("map          %zu voxels at %.3g m (%zu bytes each), built in %.1f ms", map.size(), map.resolution(),
              map.bytes_per_voxel(), build_ms);
  if (maps.levels.size() > 1) {
    std::printf(", matched coarse to fine at");
    for (const double res : maps.resolutions()) std::printf(" %.3g", res);
    std::printf(" m");
  }
  std::printf("\n");
  std::printf("source       %zu points (leaf %.3g m)\n", source.size(), a.leaf);
  std::printf("result       %s after %d iterations (%.*s)\n", std::string(to_string(r.reason)).c_str(), r.iterations,
              static_cast<int>(r.message.size()), r.message.data());
  std::printf("pose         x %.4f  y %.4f  z %.4f  roll %.3f  pitch %.3f  yaw %.3f deg\n", p[0], p[1], p[2],
              p[3] * kDeg, p[4] * kDeg, p[5] * kDeg);
  std::printf("score        transform probability %.4f, NVTL %.4f, %zu of %zu points matched\n",
              r.transform_probability, r.nvtl, r.matched_points, r.source_points);
  std::printf("stddev       x %.4f y %.4f z %.4f m, yaw %.4f deg%s\n", std::sqrt(r.covariance(0, 0)),
              std::sqrt(r.covariance(1, 1)), std::sqrt(r.covariance(2, 2)), std::sqrt(r.covariance(5, 5)) * kDeg,
              r.covariance_valid ? "" : " (Hessian not definite: covariance invalid)");
  std::printf("time         %.2f ms (median of %d)\n", align_ms, std::max(1, a.ndt.repeat));
  if (has_reference) std::printf("error        %.4f m, %.4f deg from --reference\n", error_m, error_deg);
}

}  // namespace

void add_align_command(CLI::App& app) {
  auto a = std::make_shared<AlignArgs>();
  CLI::App* cmd = app.add_subcommand("align", "Align a source cloud to a target map with NDT");
  cmd->add_option("--target", a->target, "target (map): a PCD, a tiled map directory or a compiled MAP.ndt")->required();
  cmd->add_option("--source", a->source, "source (scan) PCD")->required();
  cmd->add_option("--init", a->init, "initial guess x,y,z,roll,pitch,yaw (metres, radians)");
  cmd->add_option("--reference", a->reference, "true pose x,y,z,roll,pitch,yaw: report the error against it");
  auto* single = cmd->add_option("--resolution", a->resolution, "NDT voxel size, metres")->check(CLI::PositiveNumber);
  cmd->add_option("--resolutions", a->resolutions, "several voxel sizes, matched coarse to fine (e.g. 4,2,1): the basin "
                                                   "of the coarsest, the accuracy of the finest")
      ->excludes(single);
  cmd->add_option("--leaf", a->leaf, "voxel-grid leaf for the source, metres (0: off)")->check(CLI::NonNegativeNumber);
  cmd->add_option("--search", a->search, "neighbour search")
      ->check(CLI::IsMember({"direct1", "direct7", "direct27", "radius"}));
  cmd->add_flag("--planar", a->planar, "3 DoF: x, y, yaw");
  a->ndt.add_to(cmd);
  cmd->callback([a] { run_align(*a); });
}

}  // namespace ndtloc::tools
