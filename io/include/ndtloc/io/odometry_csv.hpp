// Wheel odometry, IMU and GNSS as `ndtloc sim drive` writes them (odom.csv, imu.csv, gnss.csv), for
// replays.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/odometry.hpp"
#include "ndtloc/io/ros_messages.hpp"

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

struct ImuRow {
  double t = 0;
  Eigen::Vector3d angular_velocity{0, 0, 0};     // rad/s, the IMU's frame
  Eigen::Vector3d linear_acceleration{0, 0, 0};  // m/s^2, specific force (+9.81 up at rest)
};
// The rows as written, stamps as in the file.
std::vector<ImuRow> read_imu_samples(const std::string& path);

// The CSVs as the messages they stand for, which carry no covariance of their own: `stddev` gives
// it (the twist's speed and yaw rate; the IMU's rates and accelerations, its orientation unknown as
// sensor_msgs/Imu says it: covariance[0] = -1). Odometry in `odom_frame`, its twist in `base_frame`.
struct CsvStddev {
  double speed = 0.1, yaw_rate = 0.01;  // m/s, rad/s
  double gyro = 0.005, accel = 0.1;     // rad/s, m/s^2
};
std::vector<msg::Odometry> read_odometry_messages(const std::string& path, const std::string& odom_frame,
                                                  const std::string& base_frame, const CsvStddev& stddev = {});
std::vector<msg::Imu> read_imu_messages(const std::string& path, const std::string& frame, const CsvStddev& stddev = {});

// gnss.csv (t,latitude,longitude,altitude,status,variance_east,variance_north,variance_up,multipath)
// as NavSatFix messages of frame `frame_id`, stamped as a message carries them, the covariance
// diagonal and of type "diagonal known". The multipath column is the simulator's truth, not read.
std::vector<msg::NavSatFix> read_gnss_csv(const std::string& path, const std::string& frame_id = "gps");

}  // namespace ndtloc::io
