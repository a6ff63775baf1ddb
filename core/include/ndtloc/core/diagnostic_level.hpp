// The three levels of a check, as diagnostic_msgs/DiagnosticStatus numbers them, and the limits a
// value is judged by.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string_view>

namespace ndtloc {

enum class DiagnosticLevel : std::uint8_t { Ok = 0, Warn = 1, Error = 2 };

inline std::string_view to_string(DiagnosticLevel l) {
  return l == DiagnosticLevel::Ok ? "OK" : l == DiagnosticLevel::Warn ? "WARN" : "ERROR";
}

inline DiagnosticLevel worst(DiagnosticLevel a, DiagnosticLevel b) { return std::max(a, b); }

// A value above `warn` warns, above `error` is an error; NaN (a value that could not be had) is an
// error. Infinite limits never fire.
struct Limits {
  double warn = INFINITY, error = INFINITY;
  DiagnosticLevel of(double value) const {
    if (std::isnan(value) || value > error) return DiagnosticLevel::Error;
    return value > warn ? DiagnosticLevel::Warn : DiagnosticLevel::Ok;
  }
};

}  // namespace ndtloc
