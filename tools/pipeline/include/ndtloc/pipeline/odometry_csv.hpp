// Wheel odometry as `ndtloc sim drive` writes it (odom.csv: t,speed,yaw_rate), for replays.
#pragma once

#include <string>
#include <vector>

#include "ndtloc/core/odometry.hpp"

namespace ndtloc::pipeline {

// All rows of the file, in a buffer that keeps them all, stamps as a message carries them
// (as_message_time). Throws std::runtime_error naming the file and the line that is not
// t,speed,yaw_rate.
OdometryBuffer read_odometry_csv(const std::string& path);
// The rows as written (for a replay that sends them as messages).
std::vector<OdometrySample> read_odometry_samples(const std::string& path);

}  // namespace ndtloc::pipeline
