// Trajectory files in the TUM format: one pose a line, "t x y z qx qy qz qw" (seconds, metres, unit
// quaternion), '#' comments. Extra columns (latency, iterations, ...) follow qw; a header comment
// "# t x y z qx qy qz qw name..." names them.
#pragma once

#include <cstdio>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "ndtloc/core/trajectory.hpp"

namespace ndtloc::io {

struct TrajectoryError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws TrajectoryError naming the file, the line and what is wrong (too few columns, a column that
// is not a number, a zero quaternion, rows of different widths, time going backwards).
Trajectory read_tum(const std::string& path);
// Writes with a header naming the extra columns; 9 significant digits for times, 6 decimals for poses.
void write_tum(const std::string& path, const Trajectory& trajectory);

// The same format a pose at a time, for an estimate that grows as long as a daemon runs: each line
// is written (and flushed) as it comes, nothing is kept. Throws TrajectoryError naming the file.
class TumWriter {
 public:
  TumWriter(const std::string& path, std::vector<std::string> extra_names);
  ~TumWriter();
  TumWriter(TumWriter&&) noexcept;
  TumWriter& operator=(TumWriter&&) noexcept;
  void write(const StampedPose& pose);
  void write(double t, const Eigen::Isometry3d& pose, std::span<const double> extra);  // allocates nothing
  std::size_t written() const { return written_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::FILE* file_ = nullptr;
  std::size_t written_ = 0;
};

}  // namespace ndtloc::io
