// A daemon's estimate streamed to its TUM file: a line that cannot be written (the disk is full)
// is counted and said - at the 1st, 10th, 100th ... lost line, so that the log does not fill the
// disk too - and localization goes on.
#pragma once

#include <cstdio>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Geometry>

#include "ndtloc/core/trajectory.hpp"
#include "ndtloc/io/trajectory.hpp"
#include "ndtloc/runtime/say_sparingly.hpp"

namespace ndtloc::runtime {

// A trajectory's columns: `own`, then the pose's covariance (kCovarianceColumns), which `ndtloc eval`
// judges for consistency.
inline std::vector<std::string> trajectory_columns(std::vector<std::string> own) {
  for (const std::string_view c : kCovarianceColumns) own.emplace_back(c);
  return own;
}

inline void stream_pose(io::TumWriter& writer, std::string_view who, double t, const Eigen::Isometry3d& pose,
                        std::span<const double> extra) {
  if (writer.try_write(t, pose, extra)) return;
  if (worth_saying(writer.lost()))
    std::fprintf(stderr, "%.*s: %s: %zu poses not written: %s; localization goes on\n", static_cast<int>(who.size()),
                 who.data(), writer.path().c_str(),
                 writer.lost(), std::strerror(writer.error()));
}

}  // namespace ndtloc::runtime
