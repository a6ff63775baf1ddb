// A progress line for long work on a terminal: shown only when stderr is a tty and output is not
// --json, redrawn at most ten times a second, cleared when done.
#pragma once

#include <chrono>
#include <cstdio>
#include <string>

#include <unistd.h>

namespace ndtloc::tools {

class Progress {
 public:
  Progress(std::string what, bool quiet) : what_(std::move(what)), on_(!quiet && ::isatty(STDERR_FILENO) == 1) {}
  ~Progress() {
    if (on_ && drawn_) std::fprintf(stderr, "\r\033[K");
  }
  Progress(const Progress&) = delete;
  Progress& operator=(const Progress&) = delete;

  void update(double done, double total, const char* unit) {
    if (!on_) return;
    const auto now = std::chrono::steady_clock::now();
    if (drawn_ && now - last_ < std::chrono::milliseconds(100) && done < total) return;
    last_ = now;
    drawn_ = true;
    if (total > 0)
      std::fprintf(stderr, "\r\033[K%s: %.0f / %.0f %s (%.0f%%)", what_.c_str(), done, total, unit, 100.0 * done / total);
    else
      std::fprintf(stderr, "\r\033[K%s: %.0f %s", what_.c_str(), done, unit);
    std::fflush(stderr);
  }

 private:
  std::string what_;
  bool on_;
  bool drawn_ = false;
  std::chrono::steady_clock::time_point last_{};
};

}  // namespace ndtloc::tools
