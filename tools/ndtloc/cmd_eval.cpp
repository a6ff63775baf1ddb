// `ndtloc eval`: how far an estimated trajectory is from the reference, as numbers and as a picture.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/io/pcd.hpp"
#include "ndtloc/io/trajectory.hpp"

namespace ndtloc::tools {
namespace {

struct EvalArgs {
  std::string estimate, reference, plot, map;
  std::string estimate_format = "tum", reference_format = "tum", estimate_times, reference_times;
  bool json = false;
  EvalOptions options;
};

nlohmann::ordered_json stats_json(const Statistics& s) {
  return {{"count", s.count}, {"mean", s.mean}, {"median", s.median}, {"p99", s.p99}, {"max", s.max}};
}

// An SVG a person reads at a glance: the map from above with both trajectories, and the error over time.
void write_plot(const std::string& path, const Trajectory& estimate, const Trajectory& reference,
                const TrajectoryErrors& e, const std::string& map_path) {
  constexpr double W = 900, top = 640, bottom = 220, margin = 50;
  double x0 = std::numeric_limits<double>::max(), y0 = x0, x1 = -x0, y1 = -x0;
  auto grow = [&](const Trajectory& t) {
    for (const auto& s : t.poses) {
      const auto p = s.pose.translation();
      x0 = std::min(x0, p.x()), x1 = std::max(x1, p.x()), y0 = std::min(y0, p.y()), y1 = std::max(y1, p.y());
    }
  };
  grow(reference);
  grow(estimate);
  if (x0 > x1) x0 = y0 = 0, x1 = y1 = 1;
  const double pad = 0.05 * std::max({x1 - x0, y1 - y0, 1.0});
  x0 -= pad, x1 += pad, y0 -= pad, y1 += pad;
  const double scale = std::min((W - 2 * margin) / (x1 - x0), (top - 2 * margin) / (y1 - y0));
  auto sx = [&](double x) { return margin + (x - x0) * scale; };
  auto sy = [&](double y) { return top - margin - (y - y0) * scale; };  // north up

  std::ofstream svg(path);
  if (!svg) throw std::runtime_error(path + ": cannot write");
  char buf[256];
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << top + bottom
      << "\" font-family=\"sans-serif\" font-size=\"13\">\n<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!map_path.empty()) {
    // The map's points inside the view, thinned to at most ~40,000 dots.
    const PointCloud map = io::read_pcd(map_path);
    const auto x = column_as_double(map, "x"), y = column_as_double(map, "y");
    const std::size_t step = std::max<std::size_t>(1, x.size() / 40000);
    svg << "<g fill=\"#bbbbbb\">\n";
    for (std::size_t i = 0; i < x.size(); i += step) {
      if (!(x[i] >= x0 && x[i] <= x1 && y[i] >= y0 && y[i] <= y1)) continue;
      std::snprintf(buf, sizeof buf, "<rect x=\"%.1f\" y=\"%.1f\" width=\"1.2\" height=\"1.2\"/>\n", sx(x[i]), sy(y[i]));
      svg << buf;
    }
    svg << "</g>\n";
  }
  auto polyline = [&](const Trajectory& t, const char* colour, double width) {
    svg << "<polyline fill=\"none\" stroke=\"" << colour << "\" stroke-width=\"" << width << "\" points=\"";
    for (const auto& s : t.poses) {
      std::snprintf(buf, sizeof buf, "%.1f,%.1f ", sx(s.pose.translation().x()), sy(s.pose.translation().y()));
      svg << buf;
    }
    svg << "\"/>\n";
  };
  polyline(reference, "#2a9d3a", 3);
  polyline(estimate, "#d62728", 1.5);
  std::snprintf(buf, sizeof buf,
                "<text x=\"%.0f\" y=\"22\"><tspan fill=\"#2a9d3a\">reference</tspan>  <tspan fill=\"#d62728\">"
                "estimate</tspan>   ATE RMSE %.3f m, max %.3f m, yaw RMSE %.3f&#176;, %zu of %zu poses matched</text>\n",
                margin, e.translation.rmse, e.translation.max, e.yaw_deg.rmse, e.matched, e.estimated);
  svg << buf;
  // Scale bar: a round number of metres near a fifth of the width.
  const double bar = std::pow(10.0, std::floor(std::log10((x1 - x0) / 5)));
  std::snprintf(buf, sizeof buf,
                "<line x1=\"%.0f\" y1=\"%.0f\" x2=\"%.1f\" y2=\"%.0f\" stroke=\"black\" stroke-width=\"2\"/>"
                "<text x=\"%.0f\" y=\"%.0f\">%g m</text>\n",
                margin, top - 20, margin + bar * scale, top - 20, margin + bar * scale + 6, top - 15, bar);
  svg << buf;

  // Error over time.
  const double gx0 = margin, gx1 = W - margin, gy0 = top + 20, gy1 = top + bottom - 35;
  const double t0 = e.times.empty() ? 0 : e.times.front(), t1 = e.times.empty() ? 1 : std::max(e.times.back(), t0 + 1e-9);
  const double emax = std::max(e.translation.max, 1e-3);
  svg << "<rect x=\"" << gx0 << "\" y=\"" << gy0 << "\" width=\"" << gx1 - gx0 << "\" height=\"" << gy1 - gy0
      << "\" fill=\"none\" stroke=\"#888\"/>\n<polyline fill=\"none\" stroke=\"#d62728\" points=\"";
  for (std::size_t i = 0; i < e.times.size(); ++i) {
    std::snprintf(buf, sizeof buf, "%.1f,%.1f ", gx0 + (e.times[i] - t0) / (t1 - t0) * (gx1 - gx0),
                  gy1 - e.translation_errors[i] / emax * (gy1 - gy0));
    svg << buf;
  }
  std::snprintf(buf, sizeof buf,
                "\"/>\n<text x=\"%.0f\" y=\"%.0f\">translation error (m) over time: 0 .. %.3f m, %.1f s .. %.1f s</text>\n",
                gx0, gy1 + 22, emax, t0, t1);
  svg << buf << "</svg>\n";
}

int run_eval(const EvalArgs& a) {
  const Trajectory estimate = io::read_poses(a.estimate, io::parse_pose_format(a.estimate_format), a.estimate_times);
  const Trajectory reference = io::read_poses(a.reference, io::parse_pose_format(a.reference_format), a.reference_times);
  const TrajectoryErrors e = evaluate(estimate, reference, a.options);
  if (a.json)
    std::printf("%s\n", evaluation_json(e, a.options).dump().c_str());
  else
    print_evaluation(e, a.options);
  if (!a.plot.empty()) write_plot(a.plot, estimate, reference, e, a.map);
  return e.matched == 0 ? 2 : 0;
}

}  // namespace

nlohmann::ordered_json evaluation_json(const TrajectoryErrors& e, const EvalOptions& options) {
  nlohmann::ordered_json j{{"ate_rmse", e.translation.rmse},
                           {"ate_mean", e.translation.mean},
                           {"ate_median", e.translation.median},
                           {"ate_max", e.translation.max},
                           {"yaw_rmse_deg", e.yaw_deg.rmse},
                           {"yaw_max_deg", e.yaw_deg.max},
                           {"rpe_10m", e.rpe.rmse},
                           {"rpe_distance_m", options.rpe_distance},
                           {"rpe_pairs", e.rpe.count},
                           {"error_step_p99", e.error_step.p99},
                           {"error_step_max", e.error_step.max},
                           {"within_0p1m_0p5deg", e.within_bound},
                           {"matched", e.matched},
                           {"estimated", e.estimated}};
  for (const auto& [name, s] : e.extras) j[name] = stats_json(s);
  if (e.nees.count)
    j["nees"] = {{"count", e.nees.count}, {"within_95", e.nees.within_95}, {"mean", e.nees.mean},
                 {"reference_sigma_m", options.reference_sigma}};
  return j;
}

void print_evaluation(const TrajectoryErrors& e, const EvalOptions& options) {
  std::printf("matched %zu of %zu estimated poses\n", e.matched, e.estimated);
  std::printf("ATE translation: rmse %.4f m, mean %.4f, median %.4f, max %.4f\n", e.translation.rmse,
              e.translation.mean, e.translation.median, e.translation.max);
  std::printf("ATE yaw: rmse %.4f deg, max %.4f deg\n", e.yaw_deg.rmse, e.yaw_deg.max);
  std::printf("RPE over %g m: rmse %.4f m (%zu pairs)\n", options.rpe_distance, e.rpe.rmse, e.rpe.count);
  std::printf("error step between consecutive poses: p99 %.4f m, max %.4f\n", e.error_step.p99, e.error_step.max);
  std::printf("within %g m and %g deg: %.1f %%\n", options.bound_translation, options.bound_yaw_deg,
              100.0 * e.within_bound);
  for (const auto& [name, s] : e.extras)
    std::printf("%s: median %.4g, p99 %.4g, max %.4g\n", name.c_str(), s.median, s.p99, s.max);
  if (e.nees.count)
    std::printf("covariance consistency (NEES, horizontal): %.1f %% of %zu poses within the 95 %% bound (%.2f), "
                "mean %.2f (consistent: 95 %% and 2)%s\n",
                100.0 * e.nees.within_95, e.nees.count, kChiSquare2Dof95, e.nees.mean,
                options.reference_sigma > 0 ? ", with the reference's own error" : "");
}

void add_eval_command(CLI::App& app) {
  auto a = std::make_shared<EvalArgs>();
  CLI::App* cmd = app.add_subcommand("eval", "Error of an estimated trajectory against a reference (TUM or KITTI files)");
  cmd->add_option("--estimate", a->estimate, "Estimated trajectory (TUM; extra columns such as latency_ms)")
      ->required()
      ->check(CLI::ExistingFile);
  cmd->add_option("--reference", a->reference, "Ground truth (TUM, or KITTI with --reference-format)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--reference-format", a->reference_format, "tum, or kitti (3x4 rows; times from --reference-times)")
      ->check(CLI::IsMember({"tum", "kitti"}));
  cmd->add_option("--reference-times", a->reference_times, "KITTI reference: its times, one a line (times.txt)")->check(CLI::ExistingFile);
  cmd->add_option("--estimate-format", a->estimate_format, "tum or kitti")->check(CLI::IsMember({"tum", "kitti"}));
  cmd->add_option("--estimate-times", a->estimate_times, "KITTI estimate: its times")->check(CLI::ExistingFile);
  cmd->add_flag("--json", a->json, "One JSON object (ate_rmse, ate_median, ate_max, yaw_rmse_deg, rpe_10m, "
                                   "within_0p1m_0p5deg, matched, ...)");
  cmd->add_option("--plot", a->plot, "Write an SVG: trajectories from above and the error over time");
  cmd->add_option("--map", a->map, "PCD map drawn under the trajectories in --plot")->check(CLI::ExistingFile);
  cmd->add_option("--max-gap", a->options.max_gap, "Seconds between reference poses an estimate may fall into");
  cmd->add_option("--rpe-distance", a->options.rpe_distance, "Metres travelled per relative pose error");
  cmd->add_option("--reference-sigma", a->options.reference_sigma,
                  "Metres: the reference's own error, added to the estimate's covariance for its NEES")
      ->check(CLI::NonNegativeNumber);
  cmd->callback([a] {
    if (const int rc = run_eval(*a)) {
      if (rc == 2) std::fprintf(stderr, "ndtloc: no estimated pose falls within the reference trajectory\n");
      std::exit(rc);
    }
  });
}

}  // namespace ndtloc::tools
