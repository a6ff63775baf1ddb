// Sensor readings into the filter's frames, as robot_localization prepares them: a pose into the
// world frame, a twist and an acceleration into the body frame, an IMU's orientation with its
// mounting removed. Each input's 15 booleans select what is fused; the selection is rotated with the
// data (a sideways IMU's pitch is the vehicle's roll), and the covariance with it.
//
// The frames come as transforms the caller looked up (a TF buffer): core knows no frame names.
#pragma once

#include <limits>
#include <optional>
#include <string_view>

#include <Eigen/Geometry>

#include "ndtloc/core/fusion/kalman_filter.hpp"

namespace ndtloc::fusion {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

struct PoseReading {
  double stamp = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Matrix6d covariance = Matrix6d::Zero();  // x y z roll pitch yaw (ROS' order)
};
struct TwistReading {
  double stamp = 0;
  Eigen::Vector3d linear = Eigen::Vector3d::Zero(), angular = Eigen::Vector3d::Zero();
  Matrix6d covariance = Matrix6d::Zero();
};
struct ImuReading {
  double stamp = 0;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Eigen::Matrix3d orientation_covariance = Eigen::Matrix3d::Zero();  // (0,0) == -1: no orientation
  Eigen::Vector3d angular_velocity = Eigen::Vector3d::Zero();
  Eigen::Matrix3d angular_velocity_covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d linear_acceleration = Eigen::Vector3d::Zero();
  Eigen::Matrix3d linear_acceleration_covariance = Eigen::Matrix3d::Zero();
  bool has_orientation() const { return std::abs(orientation_covariance(0, 0) + 1) > 1e-9; }
};

// How one input (`odom0`, `imu0`, `pose0`, ...) is fused.
struct InputConfig {
  UpdateMask mask{};
  bool differential = false;  // poses as the velocity between consecutive ones
  bool relative = false;      // poses relative to the input's first one
  double pose_rejection_sigmas = std::numeric_limits<double>::infinity();
  double twist_rejection_sigmas = std::numeric_limits<double>::infinity();
  double acceleration_rejection_sigmas = std::numeric_limits<double>::infinity();
  bool remove_gravitational_acceleration = false;
  double gravity = 9.80665;
  int source = 0;  // counters' index
};

// What an input remembers between readings (differential and relative modes).
struct InputMemory {
  std::optional<Eigen::Isometry3d> first, previous;
  Matrix6d previous_covariance = Matrix6d::Zero();
  double previous_stamp = 0;
};

// Why a reading gave no measurement; `Ok` when it did.
enum class InputStatus : std::uint8_t {
  Ok,
  NotSelected,        // the config selects nothing this reading carries
  NotFinite,          // a selected value or variance is NaN or Inf
  BadCovariance,      // the selected covariance is not positive semi-definite
  FirstDifferential,  // a differential input's first reading: nothing to difference yet
  NoTransform,        // set by callers: the frames could not be resolved
};
std::string_view to_string(InputStatus s);

struct PreparedInput {
  InputStatus status = InputStatus::Ok;
  Measurement measurement;
};

// A pose in frame F, with world_from_f = world <- F: position and orientation of the body in the world.
PreparedInput prepare_pose(const PoseReading& r, const Eigen::Isometry3d& world_from_f, const InputConfig& c,
                           InputMemory& memory, const StateVector& state);
// A twist in sensor frame S, with body_from_s = base_link <- S; the state's angular rate adds the
// lever arm's velocity.
PreparedInput prepare_twist(const TwistReading& r, const Eigen::Isometry3d& body_from_s, const InputConfig& c,
                            const StateVector& state);
// An IMU's orientation (earth-referenced, of the sensor), its rates and its accelerations, with
// body_from_imu = base_link <- imu frame: three measurements (robot_localization's `_pose`, `_twist`
// and `_acceleration` parts), each empty where the config selects nothing of it.
struct PreparedImu {
  PreparedInput orientation, rates, acceleration;
};
PreparedImu prepare_imu(const ImuReading& r, const Eigen::Isometry3d& body_from_imu, const InputConfig& c,
                        InputMemory& memory, const StateVector& state);

// roll, pitch, yaw (ZYX) of a rotation, as tf2's getRPY gives them.
Eigen::Vector3d to_rpy(const Eigen::Matrix3d& r);
Eigen::Matrix3d from_rpy(double roll, double pitch, double yaw);

}  // namespace ndtloc::fusion
