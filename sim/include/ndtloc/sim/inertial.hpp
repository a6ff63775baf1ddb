// What an IMU and wheel odometry would have measured along a trajectory: body-frame specific force
// (acceleration less gravity) and angular velocity, and forward speed and yaw rate, each with white
// noise and a slowly wandering bias. Deterministic by seed.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

#include "ndtloc/core/trajectory.hpp"

namespace ndtloc::sim {

struct ImuSample {
  double t = 0;
  Eigen::Vector3d angular_velocity{0, 0, 0};     // rad/s, body frame (x forward, y left, z up)
  Eigen::Vector3d linear_acceleration{0, 0, 0};  // m/s^2, specific force: +9.81 up when at rest
};

struct OdometrySample {
  double t = 0;
  double speed = 0;     // m/s along body x
  double yaw_rate = 0;  // rad/s
};

struct ImuNoise {
  double gyro_noise = 0.002, gyro_bias_walk = 2e-5;      // rad/s per sample; rad/s per sqrt(s)
  double accel_noise = 0.02, accel_bias_walk = 2e-4;     // m/s^2; m/s^2 per sqrt(s)
  double gyro_bias = 0.003, accel_bias = 0.05;           // initial bias magnitudes (per axis, uniform +-)
};
struct OdometryNoise {
  double speed_scale = 0.01;  // a wheel-radius error: speed * (1 + scale)
  double speed_noise = 0.02, yaw_rate_noise = 0.003;
};

// Samples at `rate` Hz over the trajectory's span (central differences of the poses; the first and
// last 2 samples' worth are left out). Zero noise gives the exact values of the trajectory.
std::vector<ImuSample> simulate_imu(const Trajectory& base, double rate, const ImuNoise& noise, std::uint64_t seed);
std::vector<OdometrySample> simulate_odometry(const Trajectory& base, double rate, const OdometryNoise& noise,
                                              std::uint64_t seed);

}  // namespace ndtloc::sim
