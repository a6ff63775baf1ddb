// The NDT options `ndtloc align` and `ndtloc align2d` share on the command line, the engine options
// they make, and the repeated alignment whose median time both report.
#pragma once

#include <algorithm>
#include <vector>

#include <CLI/CLI.hpp>

#include "ndtloc/core/ndt_registration.hpp"

namespace ndtloc::tools {

struct NdtCliOptions {
  double step_size = 0.1, epsilon = 0.01, outlier_ratio = 0.55;
  int max_iterations = 35, threads = 0, repeat = 1;
  bool no_line_search = false, json = false;

  void add_to(CLI::App* cmd) {
    cmd->add_option("--step-size", step_size, "longest Newton step")->check(CLI::PositiveNumber);
    cmd->add_option("--epsilon", epsilon, "converged when the step is shorter")->check(CLI::PositiveNumber);
    cmd->add_option("--max-iterations", max_iterations, "iteration limit")->check(CLI::PositiveNumber);
    cmd->add_option("--outlier-ratio", outlier_ratio, "outlier ratio of the score")->check(CLI::Range(0.0, 0.999));
    cmd->add_flag("--no-line-search", no_line_search, "Newton steps clamped to --step-size, no More-Thuente");
    cmd->add_option("--threads", threads, "threads (0: all cores)")->check(CLI::NonNegativeNumber);
    cmd->add_option("--repeat", repeat, "align K times, report the median time")->check(CLI::PositiveNumber);
    cmd->add_flag("--json", json, "print one JSON object");
  }
  NdtOptions ndt() const {
    NdtOptions o;
    o.step_size = step_size;
    o.trans_epsilon = epsilon;
    o.outlier_ratio = outlier_ratio;
    o.max_iterations = max_iterations;
    o.line_search = !no_line_search;
    o.threads = threads;
    return o;
  }
  // align() `repeat` times: the last result, and the median of the times in `median_ms`.
  template <class Align>
  NdtResult repeated(Align&& align, double& median_ms) const {
    std::vector<double> times;
    NdtResult r;
    for (int k = 0; k < std::max(1, repeat); ++k) {
      r = align();
      times.push_back(r.time_ms);
    }
    std::sort(times.begin(), times.end());
    median_ms = times[times.size() / 2];
    return r;
  }
};

}  // namespace ndtloc::tools
