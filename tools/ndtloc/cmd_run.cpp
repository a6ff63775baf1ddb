// `ndtloc run --config FILE`: the real-time localization daemon, a line per scan and a report at the
// end (with `ndtloc eval`'s metrics when the configuration names a ground truth).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <sys/resource.h>
#include <unistd.h>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/runtime/daemon.hpp"
#include "ndtloc/runtime/stop_signal.hpp"

namespace ndtloc::tools {
namespace {

struct RunArgs {
  std::string config, trajectory, report_json;
  double speed = -1;
  bool quiet = false, no_dds = false;
};

void print_scan(const runtime::ScanRecord& r) {
  const Eigen::Vector3d t = r.pose.translation();
  const double yaw = std::atan2(r.pose.linear()(1, 0), r.pose.linear()(0, 0)) * 180 / M_PI;
  char error[64] = "";
  if (r.error_m) std::snprintf(error, sizeof error, "  err %6.3f m %5.2f deg", *r.error_m, *r.error_deg);
  std::printf("%.3f  %-12s x %9.3f y %9.3f z %7.3f yaw %7.2f%s  nvtl %5.2f it %2d  latency %6.2f ms (match %5.2f)%s%s%s\n", r.stamp,
              std::string(to_string(r.state)).c_str(), t.x(), t.y(), t.z(), yaw, error, r.nvtl, r.iterations,
              r.latency_ms, r.match_ms, r.reason.empty() ? "" : "  ", std::string(r.reason).c_str(),
              r.searching ? ", searching" : "");
}

// The process's peak resident set (getrusage: kilobytes on Linux).
double peak_rss_bytes() {
  rusage usage{};
  ::getrusage(RUSAGE_SELF, &usage);
  return static_cast<double>(usage.ru_maxrss) * 1024.0;
}

int run(const RunArgs& a) {
  runtime::install_stop_handlers();
  runtime::RunConfig c = runtime::read_run_config(a.config);
  if (a.speed >= 0) c.speed = a.speed;
  if (a.no_dds) c.dds = false;
  if (!a.trajectory.empty()) c.trajectory_out = a.trajectory;
  if (!a.report_json.empty()) c.report_json = a.report_json;
  if (a.quiet) c.print_scans = false;
  // The estimate is streamed to its file as it comes (the daemon keeps nothing that grows); the
  // report against a ground truth reads it back, from a file of its own if none was asked for.
  // Removed however run() leaves, a throw included.
  struct Scratch {
    std::filesystem::path path;
    ~Scratch() {
      std::error_code ignored;
      if (!path.empty()) std::filesystem::remove(path, ignored);
    }
  } scratch_trajectory;
  if (c.trajectory_out.empty() && !c.ground_truth.empty()) {
    scratch_trajectory.path = std::filesystem::temp_directory_path() / ("ndtloc-run-" + std::to_string(::getpid()) + ".tum");
    c.trajectory_out = scratch_trajectory.path.string();
  }
  runtime::Daemon daemon(c);
  std::fprintf(stderr, "ndtloc: localizing %s in %s at %s real time%s\n", c.source == "pcap" ? c.pcap.c_str() : c.source.c_str(),
               c.map_pcd.c_str(), c.speed == 0 ? "as fast as possible, not" : (std::to_string(c.speed) + "x").c_str(),
               c.dds ? ", publishing over DDS" : "");
  const auto summary = daemon.run(runtime::stop_requested(), [&](const runtime::ScanRecord& r) {
    if (c.print_scans) print_scan(r);
  });
  std::fflush(stdout);

  std::printf("\n== ndtloc run: %llu scans in %.1f s of data, %.1f s of wall time\n",
              static_cast<unsigned long long>(summary.scans), summary.data_s, summary.wall_s);
  std::printf("processed %llu, dropped %llu (queue full), late %llu (> %.0f ms)\n",
              static_cast<unsigned long long>(summary.processed), static_cast<unsigned long long>(summary.dropped),
              static_cast<unsigned long long>(summary.late), c.deadline_ms);
  std::printf("tracking %llu, lost %llu, initializing %llu\n", static_cast<unsigned long long>(summary.good),
              static_cast<unsigned long long>(summary.lost), static_cast<unsigned long long>(summary.initializing));
  std::printf("latency: median %.2f ms, p99 %.2f ms, max %.2f ms\n", summary.latency_ms.median, summary.latency_ms.p99,
              summary.latency_ms.max);
  const double peak_rss_mb = peak_rss_bytes() / 1e6;
  std::printf("peak resident memory: %.1f MB\n", peak_rss_mb);
  for (const auto& [reason, n] : summary.skipped_packets)
    std::printf("skipped packets: %llu %s\n", static_cast<unsigned long long>(n), reason.c_str());
  if (summary.rejected_clouds) std::printf("skipped clouds: %llu\n", static_cast<unsigned long long>(summary.rejected_clouds));
  for (const auto& [reason, n] : summary.skipped_scans)
    std::printf("skipped scans: %llu %s\n", static_cast<unsigned long long>(n), reason.c_str());
  if (summary.rejected_transforms)
    std::printf("refused transforms on /tf: %llu\n", static_cast<unsigned long long>(summary.rejected_transforms));
  const Trajectory estimate = c.ground_truth.empty() ? Trajectory{} : io::read_tum(c.trajectory_out);
  if (!estimate.poses.empty()) {
    const Trajectory truth = io::read_tum(c.ground_truth);
    const EvalOptions options;
    const TrajectoryErrors e = evaluate(estimate, truth, options);
    std::printf("\n== against the ground truth (%s)\n", c.ground_truth.c_str());
    print_evaluation(e, options);
    if (!c.report_json.empty()) {
      auto j = evaluation_json(e, options);
      j["scans"] = summary.scans, j["processed"] = summary.processed, j["dropped"] = summary.dropped;
      j["late"] = summary.late, j["tracking"] = summary.good, j["lost"] = summary.lost;
      j["initializing"] = summary.initializing;
      std::uint64_t skipped = 0;
      for (const auto& [reason, n] : summary.skipped_scans) skipped += n;
      j["skipped_scans"] = skipped;
      j["latency_median_ms"] = summary.latency_ms.median, j["latency_p99_ms"] = summary.latency_ms.p99;
      j["latency_max_ms"] = summary.latency_ms.max, j["wall_s"] = summary.wall_s, j["data_s"] = summary.data_s;
      j["queue_high_water"] = summary.queue_high_water;
      j["processed_after_source_end"] = summary.processed_after_source_end;
      j["max_tracked_error_m"] = summary.max_tracked_error_m;
      j["peak_rss_mb"] = peak_rss_mb;
      std::ofstream(c.report_json) << j.dump(2) << "\n";
    }
  }
  return 0;
}

}  // namespace

void add_run_command(CLI::App& app) {
  auto a = std::make_shared<RunArgs>();
  CLI::App* cmd = app.add_subcommand("run", "The real-time localization daemon (see maps/demo/config.yaml)");
  cmd->add_option("--config", a->config, "Configuration (YAML)")->required()->check(CLI::ExistingFile);
  cmd->add_option("--speed", a->speed, "Replay at this factor of real time (0: as fast as possible), over the file's");
  cmd->add_option("--trajectory", a->trajectory, "Write the estimate here (TUM), over the file's output.trajectory");
  cmd->add_option("--report-json", a->report_json, "Write the final report here (JSON)");
  cmd->add_flag("--quiet", a->quiet, "No line per scan");
  cmd->add_flag("--no-dds", a->no_dds, "Do not publish (no participant)");
  cmd->callback([a] { std::exit(run(*a)); });
}

}  // namespace ndtloc::tools
