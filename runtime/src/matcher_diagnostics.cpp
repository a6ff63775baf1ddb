#include "ndtloc/runtime/matcher_diagnostics.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ndtloc/core/fusion/chi_square.hpp"
#include "ndtloc/runtime/matcher_session.hpp"

namespace ndtloc::runtime {
namespace {

double chi_square_of_sigmas(double sigmas) {
  return fusion::chi_square_quantile(fusion::sigma_probability(sigmas), 3);
}

// "; " and the formatted values, into the message's own buffer.
template <class... Values> void append(std::string& out, const char* format, Values... values) {
  char buf[96];
  const int n = std::snprintf(buf, sizeof buf, format, values...);
  out.append("; ").append(buf, static_cast<std::size_t>(std::clamp(n, 0, static_cast<int>(sizeof buf) - 1)));
}

}  // namespace

Limits instability_limits(const DiagnosticsOptions& o) {
  return {chi_square_of_sigmas(o.instability_warn_sigmas), chi_square_of_sigmas(o.instability_error_sigmas)};
}

DiagnosticLevel ellipse_level(const ErrorEllipse& e, const DiagnosticsOptions& o) {
  return worst(o.ellipse_long.of(e.long_radius), o.ellipse_lateral.of(e.lateral));
}

DiagnosticLevel instability_level(const std::optional<InstabilityCheck>& c, const DiagnosticsOptions& o) {
  return c ? instability_limits(o).of(c->chi_square) : DiagnosticLevel::Ok;
}

void describe_monitors(const ErrorEllipse& e, DiagnosticLevel ellipse, const std::optional<InstabilityCheck>& c,
                       DiagnosticLevel instability, std::string& out) {
  if (ellipse != DiagnosticLevel::Ok) append(out, "error ellipse %.2f m long, %.2f m across", e.long_radius, e.lateral);
  if (instability != DiagnosticLevel::Ok && c)
    append(out, "off the wheels' dead reckoning: %.2f m across, %.2f deg", c->across, c->heading * 180 / M_PI);
}

MatcherVerdict judge(const ScanRecord& r, const DiagnosticsOptions& o, double deadline_ms) {
  MatcherVerdict v;
  v.state = r.good ? DiagnosticLevel::Ok : r.state == TrackingState::Lost ? DiagnosticLevel::Error : DiagnosticLevel::Warn;
  v.execution = Limits{deadline_ms, INFINITY}.of(r.match_ms);
  v.delay = o.delay_ms.of(r.sensor_delay_ms);
  v.oscillation = o.oscillations.of(r.oscillations);
  v.skipped = o.skipped.of(static_cast<double>(r.skipped_in_a_row));
  v.ellipse = ellipse_level(r.ellipse, o);
  v.instability = instability_level(r.instability, o);
  for (const DiagnosticLevel l : {v.state, v.execution, v.delay, v.oscillation, v.skipped, v.ellipse, v.instability})
    v.level = worst(v.level, l);
  return v;
}

void describe(const ScanRecord& r, const MatcherVerdict& v, std::string& out) {
  out.assign(to_string(r.state));
  if (!r.reason.empty()) out.append(": ").append(r.reason);
  if (r.searching) out.append(" (the prediction; searching off the matching path)");
  if (v.execution != DiagnosticLevel::Ok) append(out, "matched in %.1f ms, past the deadline", r.match_ms);
  if (v.delay != DiagnosticLevel::Ok) append(out, "waited %.0f ms to be matched", r.sensor_delay_ms);
  if (v.oscillation != DiagnosticLevel::Ok) append(out, "%d oscillations", r.oscillations);
  if (v.skipped != DiagnosticLevel::Ok) append(out, "%llu scans in a row not matched well", static_cast<unsigned long long>(r.skipped_in_a_row));
  describe_monitors(r.ellipse, v.ellipse, r.instability, v.instability, out);
}

void MonitorCounts::add(const ScanRecord& r) {
  const MatcherVerdict& v = r.verdict;
  warn += v.level == DiagnosticLevel::Warn;
  error += v.level == DiagnosticLevel::Error;
  ellipse_warn += v.ellipse == DiagnosticLevel::Warn;
  ellipse_error += v.ellipse == DiagnosticLevel::Error;
  instability_warn += v.instability == DiagnosticLevel::Warn;
  instability_error += v.instability == DiagnosticLevel::Error;
  instability_checked += r.instability.has_value();
  if (!r.good) return;
  max_ellipse_m = std::max(max_ellipse_m, r.ellipse.long_radius);
  max_lateral_m = std::max(max_lateral_m, r.ellipse.lateral);
  if (r.instability) max_instability_chi2 = std::max(max_instability_chi2, r.instability->chi_square);
}

}  // namespace ndtloc::runtime
