// `ndtloc run --config FILE`: the real-time localization daemon, a line per scan and a report at the
// end (with `ndtloc eval`'s metrics when the configuration names a ground truth).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include <unistd.h>

#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "run_report.hpp"
#include "ndtloc/runtime/daemon.hpp"
#include "ndtloc/runtime/stop_signal.hpp"

namespace ndtloc::tools {
namespace {

struct RunArgs {
  std::string config, trajectory, report_json, fusion;
  double speed = -1;
  bool quiet = false, no_dds = false;
};

int run(const RunArgs& a) {
  runtime::install_stop_handlers();
  runtime::RunConfig c = runtime::read_run_config(a.config);
  if (a.speed >= 0) c.speed = a.speed;
  if (a.no_dds) c.dds = false;
  if (!a.trajectory.empty()) c.trajectory_out = a.trajectory;
  if (!a.report_json.empty()) c.report_json = a.report_json;
  if (a.quiet) c.print_scans = false;
  if (!a.fusion.empty()) c.fusion = runtime::read_fusion_parameter_file(a.fusion);
  // The estimate is streamed to its file as it comes (the daemon keeps nothing that grows); the
  // report against a ground truth reads it back, from a file of its own if none was asked for.
  // Removed however run() leaves, a throw included.
  const ScratchFile scratch_trajectory(c.trajectory_out.empty() && !c.ground_truth.empty() ? "ndtloc-run" : "");
  if (!scratch_trajectory.path.empty()) c.trajectory_out = scratch_trajectory.path.string();
  std::fprintf(stderr, "ndtloc: localizing %s in %s at %s real time%s\n", c.source == "pcap" ? c.pcap.c_str() : c.source.c_str(),
               c.map_pcd.c_str(), c.speed == 0 ? "as fast as possible, not" : (std::to_string(c.speed) + "x").c_str(),
               c.dds ? ", publishing over DDS" : "");
  const auto summary = run_daemon(c);
  report_run(summary, c, "ndtloc run");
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
  cmd->add_option("--fusion", a->fusion,
                  "robot_localization parameter file: every filter section in it runs in-process (over the file's fusion section)")
      ->check(CLI::ExistingFile);
  cmd->add_flag("--quiet", a->quiet, "No line per scan");
  cmd->add_flag("--no-dds", a->no_dds, "Do not publish (no participant)");
  cmd->callback([a] { std::exit(run(*a)); });
}

}  // namespace ndtloc::tools
