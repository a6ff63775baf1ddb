// What /diagnostics says of each scan the matcher saw, the daemon's and the ndt_scanmatcher node's
// alike (as Autoware's ndt_scan_matcher and its localization monitors say it): one level per check
// and the worst of them, from the scan's record and the limits of the configuration's `diagnostics`
// section.
//   state         lost: ERROR; a scan not matched well (its reason given): WARN
//   execution     the match's time over realtime.deadline_ms: WARN
//   delay         from the scan's last data to its matching starting (queued behind another)
//   oscillation   long Newton steps that turned back (Autoware warns past 10)
//   skipped       scans in a row not matched well
//   error ellipse the covariance's ellipse at `ellipse_scale` sigmas: its long radius and its
//                 lateral extent (Autoware's 1.2 / 1.5 m and 0.25 / 0.3 m at 3 sigmas)
//   instability   the estimate against the wheels' dead reckoning over a window (pose_instability.hpp):
//                 its chi-square as unlikely as an n-sigma error of one dimension
#pragma once

#include <cstdint>
#include <optional>
#include <string>

#include "ndtloc/core/diagnostic_level.hpp"
#include "ndtloc/core/error_ellipse.hpp"
#include "ndtloc/core/pose_instability.hpp"

namespace ndtloc::runtime {

struct ScanRecord;

struct DiagnosticsOptions {
  Limits delay_ms{100, 1000};
  Limits oscillations{10, INFINITY};
  Limits skipped{0, 9};             // WARN from the first scan not matched well, ERROR past 9 in a row
  double ellipse_scale = 3.0;
  Limits ellipse_long{1.2, 1.5};    // metres at ellipse_scale sigmas
  Limits ellipse_lateral{0.25, 0.3};
  InstabilityOptions instability;
  double instability_warn_sigmas = 3, instability_error_sigmas = 5;  // chi-square 14.2, 31.8
};

struct MatcherVerdict {
  DiagnosticLevel state = DiagnosticLevel::Ok, execution = DiagnosticLevel::Ok, delay = DiagnosticLevel::Ok,
                  oscillation = DiagnosticLevel::Ok, skipped = DiagnosticLevel::Ok, ellipse = DiagnosticLevel::Ok,
                  instability = DiagnosticLevel::Ok;
  DiagnosticLevel level = DiagnosticLevel::Ok;  // the worst
};

// The chi-square limits of instability_*_sigmas (3 degrees of freedom).
Limits instability_limits(const DiagnosticsOptions& o);

// The two localization monitors' levels, the matcher's and the localization_monitor node's: the
// error ellipse against its limits (long radius and lateral extent), the instability check against
// its chi-square (no check: OK).
DiagnosticLevel ellipse_level(const ErrorEllipse& e, const DiagnosticsOptions& o);
DiagnosticLevel instability_level(const std::optional<InstabilityCheck>& c, const DiagnosticsOptions& o);
// What fired of the two, appended to `out` ("; error ellipse ... m long, ...").
void describe_monitors(const ErrorEllipse& e, DiagnosticLevel ellipse, const std::optional<InstabilityCheck>& c,
                       DiagnosticLevel instability, std::string& out);

MatcherVerdict judge(const ScanRecord& r, const DiagnosticsOptions& o, double deadline_ms);

// The status's message into `out` (its capacity kept): the state and its reason, then each check
// that fired with its value.
void describe(const ScanRecord& r, const MatcherVerdict& v, std::string& out);

// Running counts of the verdicts: constant memory however long it runs.
struct MonitorCounts {
  std::uint64_t warn = 0, error = 0;  // scans whose worst level was WARN, ERROR
  std::uint64_t ellipse_warn = 0, ellipse_error = 0, instability_warn = 0, instability_error = 0;
  std::uint64_t instability_checked = 0;
  double max_ellipse_m = 0, max_lateral_m = 0, max_instability_chi2 = 0;  // of the scans reported good
  void add(const ScanRecord& r);  // its verdict, r.verdict
};

}  // namespace ndtloc::runtime
