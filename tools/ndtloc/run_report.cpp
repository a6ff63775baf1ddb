#include "run_report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <sys/resource.h>
#include <unistd.h>

#include "commands.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/runtime/stop_signal.hpp"

namespace ndtloc::tools {
namespace {

// The process's peak resident set (getrusage: kilobytes on Linux).
double peak_rss_bytes() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

}  // namespace

void print_scan(const runtime::ScanRecord& r) {
  const Eigen::Vector3d t = r.pose.translation();
  const double yaw = std::atan2(r.pose.linear()(1, 0), r.pose.linear()(0, 0)) * 180 / M_PI;
  char error[64] = "";
  if (r.error_m) std::snprintf(error, sizeof error, "  err %6.3f m %5.2f deg", *r.error_m, *r.error_deg);
  // The diagnostics' level when it is not OK, and which monitor raised it.
  char diagnostics[96] = "";
  if (r.verdict.level != DiagnosticLevel::Ok) {
    const std::string level(to_string(r.verdict.level));
    int n = std::snprintf(diagnostics, sizeof diagnostics, "  [%s", level.c_str());
    if (r.verdict.ellipse != DiagnosticLevel::Ok && n < 80)
      n += std::snprintf(diagnostics + n, sizeof diagnostics - n, " ellipse %.2f m", r.ellipse.long_radius);
    if (r.verdict.instability != DiagnosticLevel::Ok && r.instability && n < 80)
      n += std::snprintf(diagnostics + n, sizeof diagnostics - n, " instability %.1f", r.instability->chi_square);
    if (n < 94) std::snprintf(diagnostics + n, sizeof diagnostics - n, "]");
  }
  std::printf("%.3f  %-12s x %9.3f y %9.3f z %7.3f yaw %7.2f%s  nvtl %5.2f fit %4.2f cover %4.2f sharp %5.2f contrast %5.2f it %2d  latency %6.2f ms (match %5.2f)%s%s%s%s\n", r.stamp,
              std::string(to_string(r.state)).c_str(), t.x(), t.y(), t.z(), yaw, error, r.nvtl, r.fit, r.coverage, std::min(r.sharpness, 99.99), r.contrast, r.iterations,
              r.latency_ms, r.match_ms, r.reason.empty() ? "" : "  ", std::string(r.reason).c_str(),
              r.searching ? ", searching" : "", diagnostics);
}

runtime::DaemonSummary run_daemon(const runtime::RunConfig& c) {
  runtime::Daemon daemon(c);
  const auto summary = daemon.run(runtime::stop_requested(), [&](const runtime::ScanRecord& r) {
    if (c.print_scans) print_scan(r);
  });
  std::fflush(stdout);
  return summary;
}

ScratchFile::ScratchFile(const std::string& stem) {
  if (!stem.empty()) path = std::filesystem::temp_directory_path() / (stem + "-" + std::to_string(::getpid()) + ".tum");
}

ScratchFile::~ScratchFile() {
  std::error_code ignored;
  if (!path.empty()) std::filesystem::remove(path, ignored);
}

nlohmann::ordered_json report_run(const runtime::DaemonSummary& summary, const runtime::RunConfig& c, const char* title, bool quiet) {
  const double peak_rss_mb = peak_rss_bytes() / 1e6;
  if (!quiet) {
    std::printf("\n== %s: %llu scans in %.1f s of data, %.1f s of wall time\n",
                title, static_cast<unsigned long long>(summary.scans), summary.data_s, summary.wall_s);
    std::printf("processed %llu, dropped %llu (queue full), late %llu (> %.0f ms)\n",
                static_cast<unsigned long long>(summary.processed), static_cast<unsigned long long>(summary.dropped),
                static_cast<unsigned long long>(summary.late), c.deadline_ms);
    std::printf("tracking %llu, lost %llu, initializing %llu\n", static_cast<unsigned long long>(summary.good),
                static_cast<unsigned long long>(summary.lost), static_cast<unsigned long long>(summary.initializing));
    std::printf("latency: median %.2f ms, p99 %.2f ms, max %.2f ms\n", summary.latency_ms.median, summary.latency_ms.p99,
                summary.latency_ms.max);
    const runtime::MonitorCounts& m = summary.monitors;
    std::printf("diagnostics: %llu scans WARN, %llu ERROR; error ellipse %llu WARN, %llu ERROR (largest of a good pose "
                "%.3f m, %.3f m across); pose instability %llu WARN, %llu ERROR of %llu checked (largest chi-square %.1f)\n",
                static_cast<unsigned long long>(m.warn), static_cast<unsigned long long>(m.error),
                static_cast<unsigned long long>(m.ellipse_warn), static_cast<unsigned long long>(m.ellipse_error),
                m.max_ellipse_m, m.max_lateral_m, static_cast<unsigned long long>(m.instability_warn),
                static_cast<unsigned long long>(m.instability_error), static_cast<unsigned long long>(m.instability_checked),
                m.max_instability_chi2);
    std::printf("peak resident memory: %.1f MB\n", peak_rss_mb);
    if (const auto& t = summary.tiles) {
      std::printf("tiles: %zu sets, %zu tiles read, %zu held of %zu in reach at the end, planned peak %.1f MB, slowest set %.1f ms\n",
                  t->sets, t->tiles_read, t->tiles_held, t->tiles_in_reach, static_cast<double>(t->peak_bytes) / 1e6, t->max_build_ms);
      if (summary.latency_while_tiles_load_ms.count)
        std::printf("latency while tiles load: median %.2f ms, p99 %.2f ms, max %.2f ms (%zu scans)\n",
                    summary.latency_while_tiles_load_ms.median, summary.latency_while_tiles_load_ms.p99,
                    summary.latency_while_tiles_load_ms.max, summary.latency_while_tiles_load_ms.count);
      for (const auto& e : t->errors) std::printf("tile refused: %s\n", e.c_str());
    }
    for (const auto& [reason, n] : summary.skipped_packets)
      std::printf("skipped packets: %llu %s\n", static_cast<unsigned long long>(n), reason.c_str());
    if (summary.rejected_clouds) std::printf("skipped clouds: %llu\n", static_cast<unsigned long long>(summary.rejected_clouds));
    for (const auto& [reason, n] : summary.skipped_scans)
      std::printf("skipped scans: %llu %s\n", static_cast<unsigned long long>(n), reason.c_str());
    if (summary.clock_jumps)
      std::printf("the clock went back %llu times: started again each time\n", static_cast<unsigned long long>(summary.clock_jumps));
    if (summary.failed_scans)
      std::printf("failed scans (after matching: publishing, fusion, output): %llu\n",
                  static_cast<unsigned long long>(summary.failed_scans));
    if (summary.rejected_transforms)
      std::printf("refused transforms on /tf: %llu\n", static_cast<unsigned long long>(summary.rejected_transforms));
  }
  nlohmann::ordered_json j;
  // A source that looped wrote its passes one after another, its time going back: each scan's error
  // is in the per-scan lines and max_tracked_error_m, not in one trajectory's evaluation.
  // One whose file did not take every pose (its disk full) is not evaluated either.
  const bool one_time = summary.clock_jumps == 0;
  const bool whole = summary.trajectory_lost == 0;
  if (!one_time && !quiet && !c.ground_truth.empty())
    std::printf("\n== the estimate is not evaluated as one trajectory: the clock went back (max tracked error %.3f m)\n",
                summary.max_tracked_error_m);
  if (!whole && !quiet)
    std::printf("\n== %s did not take %llu poses: the estimate is not evaluated (max tracked error %.3f m)\n",
                c.trajectory_out.c_str(), static_cast<unsigned long long>(summary.trajectory_lost), summary.max_tracked_error_m);
  const Trajectory estimate = c.ground_truth.empty() || !one_time || !whole ? Trajectory{} : io::read_tum(c.trajectory_out);
  if (!estimate.poses.empty()) {
    const Trajectory truth = io::read_tum(c.ground_truth);
    const EvalOptions options;
    const TrajectoryErrors e = evaluate(estimate, truth, options);
    if (!quiet) {
      std::printf("\n== against the ground truth (%s)\n", c.ground_truth.c_str());
      print_evaluation(e, options);
    }
    j = evaluation_json(e, options);
  }
  j["scans"] = summary.scans, j["processed"] = summary.processed, j["dropped"] = summary.dropped;
  j["late"] = summary.late, j["tracking"] = summary.good, j["lost"] = summary.lost;
  j["initializing"] = summary.initializing;
  j["clock_jumps"] = summary.clock_jumps;
  j["trajectory_lost"] = summary.trajectory_lost;
  j["skipped_packets"] = nlohmann::ordered_json::object();
  for (const auto& [reason, n] : summary.skipped_packets) j["skipped_packets"][reason] = n;
  std::uint64_t skipped = 0;
  for (const auto& [reason, n] : summary.skipped_scans) skipped += n;
  j["skipped_scans"] = skipped;
  j["failed_scans"] = summary.failed_scans;
  j["latency_median_ms"] = summary.latency_ms.median, j["latency_p99_ms"] = summary.latency_ms.p99;
  j["latency_max_ms"] = summary.latency_ms.max, j["wall_s"] = summary.wall_s, j["data_s"] = summary.data_s;
  j["queue_high_water"] = summary.queue_high_water;
  j["processed_after_source_end"] = summary.processed_after_source_end;
  j["max_tracked_error_m"] = summary.max_tracked_error_m;
  const runtime::MonitorCounts& m = summary.monitors;
  j["monitors"] = {{"warn", m.warn},
                   {"error", m.error},
                   {"error_ellipse", {{"warn", m.ellipse_warn}, {"error", m.ellipse_error}, {"max_long_m", m.max_ellipse_m}, {"max_lateral_m", m.max_lateral_m}}},
                   {"pose_instability", {{"warn", m.instability_warn}, {"error", m.instability_error}, {"checked", m.instability_checked}, {"max_chi_square", m.max_instability_chi2}}}};
  j["peak_rss_mb"] = peak_rss_mb;
  if (const auto& t = summary.tiles) {
    j["tiles"] = {{"sets", t->sets},         {"read", t->tiles_read},           {"held", t->tiles_held},
                  {"in_reach", t->tiles_in_reach}, {"refused", t->refused},     {"planned_peak_mb", static_cast<double>(t->peak_bytes) / 1e6},
                  {"max_build_ms", t->max_build_ms}, {"errors", t->errors}};
    const Statistics& w = summary.latency_while_tiles_load_ms;
    j["latency_while_tiles_load"] = {{"scans", w.count}, {"median_ms", w.median}, {"p99_ms", w.p99}, {"max_ms", w.max}};
  }
  // The filters: their counts, and their estimates against the ground truth.
  for (const runtime::FusionSummary& f : summary.fusion) {
    nlohmann::ordered_json fj;
    if (f.trajectory_lost) {
      if (!quiet)
        std::printf("fusion %s: %s did not take %llu estimates: not evaluated\n", f.name.c_str(), f.trajectory.c_str(),
                    static_cast<unsigned long long>(f.trajectory_lost));
      fj["trajectory_lost"] = f.trajectory_lost;
    } else if (!c.ground_truth.empty() && !f.trajectory.empty()) {
      const Trajectory fused = io::read_tum(f.trajectory);
      if (!fused.poses.empty()) {
        const EvalOptions options;
        const TrajectoryErrors e = evaluate(fused, io::read_tum(c.ground_truth), options);
        if (f.world_frame == c.map_frame) {
          if (!quiet) {
            std::printf("\n== fusion %s (%s, %s) against the ground truth\n", f.name.c_str(), f.filter.c_str(), f.world_frame.c_str());
            print_evaluation(e, options);
          }
          fj = evaluation_json(e, options);
        } else {  // another frame than the ground truth's: only its drift compares
          if (!quiet)
            std::printf("\n== fusion %s (%s, %s): drift over %g m: rmse %.4f m (%zu pairs)\n", f.name.c_str(), f.filter.c_str(),
                        f.world_frame.c_str(), options.rpe_distance, e.rpe.rmse, e.rpe.count);
          fj = {{"rpe_10m", e.rpe.rmse}, {"rpe_pairs", e.rpe.count}};
        }
      }
    }
    if (!quiet) std::printf("fusion %s: %llu estimates; %s\n", f.name.c_str(), static_cast<unsigned long long>(f.outputs), f.counts.c_str());
    fj["filter"] = f.filter, fj["world_frame"] = f.world_frame, fj["outputs"] = f.outputs, fj["counts"] = f.counts;
    j["fusion"][f.name] = fj;
  }
  if (!c.report_json.empty() && (!estimate.poses.empty() || !one_time || !whole)) std::ofstream(c.report_json) << j.dump(2) << "\n";
  return j;
}

}  // namespace ndtloc::tools
