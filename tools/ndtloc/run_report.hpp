// What `ndtloc run` and `ndtloc localize` print: a line per scan and the final report (with `ndtloc
// eval`'s metrics when there is a ground truth), and the report as JSON.
#pragma once

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "ndtloc/runtime/daemon.hpp"

namespace ndtloc::tools {

void print_scan(const runtime::ScanRecord& r);

// The daemon over `config` until its source ends or a stop signal, a line per scan when
// config.print_scans.
runtime::DaemonSummary run_daemon(const runtime::RunConfig& config);

// A file of our own under the temp directory (named by `stem` and the pid; none for an empty stem),
// removed however the command leaves, a throw included.
struct ScratchFile {
  std::filesystem::path path;
  explicit ScratchFile(const std::string& stem);
  ~ScratchFile();
  ScratchFile(const ScratchFile&) = delete;
  ScratchFile& operator=(const ScratchFile&) = delete;
};

// The run's counts, latency and memory, and - when config.ground_truth is set - the errors of the
// estimate in config.trajectory_out against it. Printed unless `quiet`; written to config.report_json
// when that is set; returned either way.
nlohmann::ordered_json report_run(const runtime::DaemonSummary& summary, const runtime::RunConfig& config, const char* title,
                                  bool quiet = false);

}  // namespace ndtloc::tools
