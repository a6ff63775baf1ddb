// Wheel odometry and IMU rates as `ndtloc sim drive` writes them (odom.csv, imu.csv), for replays.
#pragma once

#include <string>
#include <vector>

#include "ndtloc/core/odometry.hpp"

namespace ndtloc::io {

// All rows of the file, in a buffer that keeps them all, stamps as a message carries them
// (as_message_time). Throws std::runtime_error naming the file and the line that is not
// t,speed,yaw_rate.
TwistBuffer read_odometry_csv(const std::string& path);
// The rows as written (for a replay that sends them as messages).
std::vector<OdometrySample> read_odometry_samples(const std::string& path);
// A gyro's angular velocity from an IMU file as `ndtloc sim drive` writes it (imu.csv:
// t,angular_velocity_x,_y,_z,linear_acceleration_x,_y,_z; rates in rad/s in the IMU's frame), as
// twists with no linear part. Throws std::runtime_error naming the file and the line.
TwistBuffer read_imu_csv(const std::string& path);

}  // namespace ndtloc::io
