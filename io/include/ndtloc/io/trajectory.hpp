// Trajectory files in the TUM format and the KITTI format (one 3x4 world <- body matrix a line,
// row-major, with the times in a file of their own, one a line), read and written.
//
// TUM: one pose a line, "t x y z qx qy qz qw" (seconds, metres, unit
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

// Times in seconds, one a line ('#' comments), non-decreasing: KITTI's times.txt.
std::vector<double> read_times(const std::string& path);
// KITTI poses stamped with `times` (as many as there are poses), or 0, 1, 2, ... when it is empty.
Trajectory read_kitti_poses(const std::string& path, std::span<const double> times);
// The poses to `poses_path` and their times to `times_path` (9 decimals: exact to the nanosecond as
// far as a double holds it). Throws TrajectoryError naming a file that cannot be written.
void write_kitti_poses(const std::string& poses_path, const std::string& times_path, const Trajectory& trajectory);

enum class PoseFormat { Tum, Kitti };
PoseFormat parse_pose_format(const std::string& name);  // "tum" or "kitti"; throws TrajectoryError
// Either format; times_path only for KITTI (empty: poses stamped 0, 1, 2, ...).
Trajectory read_poses(const std::string& path, PoseFormat format, const std::string& times_path = "");

// The same format a pose at a time, for an estimate that grows as long as a daemon runs: each line
// is written (and flushed) as it comes, nothing is kept. Throws TrajectoryError naming the file when
// it cannot be created; write() throws when a line is not written, try_write() counts it and goes on
// (a daemon whose disk is full keeps localizing; the header and the lines after are written again
// once there is room).
class TumWriter {
 public:
  TumWriter(const std::string& path, std::vector<std::string> extra_names);
  ~TumWriter();
  TumWriter(TumWriter&&) noexcept;
  TumWriter& operator=(TumWriter&&) noexcept;
  void write(const StampedPose& pose);
  void write(double t, const Eigen::Isometry3d& pose, std::span<const double> extra);  // allocates nothing
  // False when the line was not written (lost() counts them, error() is the last errno).
  bool try_write(double t, const Eigen::Isometry3d& pose, std::span<const double> extra);  // allocates nothing
  std::size_t written() const { return written_; }
  std::size_t lost() const { return lost_; }
  int error() const { return error_; }
  const std::string& path() const { return path_; }

 private:
  bool put(const char* text, std::size_t n);
  std::string path_;
  std::string header_;
  bool header_written_ = false;
  std::FILE* file_ = nullptr;
  std::size_t written_ = 0, lost_ = 0;
  int error_ = 0;
};

}  // namespace ndtloc::io
