#include "ndtloc/core/fusion/inputs.hpp"

#include <Eigen/Eigenvalues>

namespace ndtloc::fusion {
namespace {

// The selection goes through the same rotation as the data: a variable is measured when its row of
// R diag(selected) is not zero.
void rotate_mask(UpdateMask& mask, int offset, const Eigen::Matrix3d& rot) {
  const Eigen::Vector3d selected(mask[offset], mask[offset + 1], mask[offset + 2]);
  const Eigen::Matrix3d m = rot * selected.asDiagonal();
  for (int i = 0; i < 3; ++i) mask[offset + i] = m.row(i).norm() >= 1e-6;
}

bool any(const UpdateMask& mask, int from, int to) {
  for (int i = from; i < to; ++i)
    if (mask[i]) return true;
  return false;
}

Matrix6d block_rotation(const Eigen::Matrix3d& rot) {
  Matrix6d r = Matrix6d::Zero();
  r.topLeftCorner<3, 3>() = rot;
  r.bottomRightCorner<3, 3>() = rot;
  return r;
}

Eigen::Quaterniond usable(const Eigen::Quaterniond& q) {
  if (q.coeffs().isZero(0)) return Eigen::Quaterniond::Identity();  // an empty quaternion means "none"
  return q.normalized();
}

// Checks what the measurement selects: finite values and variances, a covariance that is positive
// semi-definite (up to rounding).
InputStatus checked(const Measurement& m) {
  int idx[kStateSize], k = 0;
  for (int i = 0; i < kStateSize; ++i)
    if (m.mask[i]) idx[k++] = i;
  if (k == 0) return InputStatus::NotSelected;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kStateSize, kStateSize> r(k, k);
  for (int a = 0; a < k; ++a) {
    if (!std::isfinite(m.z(idx[a]))) return InputStatus::NotFinite;
    for (int b = 0; b < k; ++b) r(a, b) = m.R(idx[a], idx[b]);
  }
  if (!r.allFinite()) return InputStatus::NotFinite;
  // Negative variances are taken by magnitude (robot_localization does); what remains must be PSD.
  for (int a = 0; a < k; ++a) r(a, a) = std::abs(r(a, a));
  const Eigen::SelfAdjointEigenSolver<decltype(r)> eig(r, Eigen::EigenvaluesOnly);
  const double scale = std::max(r.diagonal().maxCoeff(), 1e-12);
  if (eig.eigenvalues().minCoeff() < -1e-9 * scale) return InputStatus::BadCovariance;
  return InputStatus::Ok;
}

PreparedInput finish(Measurement m, const InputConfig& c, double sigmas) {
  m.source = c.source;
  m.gate = MahalanobisGate::from_sigmas(sigmas);
  PreparedInput out;
  out.status = checked(m);
  out.measurement = std::move(m);
  return out;
}

// The body's twist measured in the body frame (a differential pose's velocities).
PreparedInput twist_in_body(double stamp, const Eigen::Vector3d& linear, const Eigen::Vector3d& angular,
                            const Matrix6d& covariance, UpdateMask mask, const InputConfig& c, double sigmas) {
  Measurement m;
  m.stamp = stamp;
  m.z.segment<3>(kVx) = linear;
  m.z.segment<3>(kVroll) = angular;
  m.R.block<6, 6>(kVx, kVx) = covariance;
  m.mask = mask;
  return finish(std::move(m), c, sigmas);
}

// The common path of a pose already in the world frame's axes up to `world_from_f`.
PreparedInput pose_in_world(double stamp, Eigen::Isometry3d pose, Matrix6d covariance,
                            const Eigen::Isometry3d& world_from_f, UpdateMask mask, const InputConfig& c,
                            InputMemory& memory) {
  const Eigen::Matrix3d rot = world_from_f.rotation();
  rotate_mask(mask, kX, rot);
  rotate_mask(mask, kRoll, rot);
  const Matrix6d r6 = block_rotation(rot);
  const Matrix6d rotated = r6 * covariance * r6.transpose();

  if (c.differential) {
    // The motion since the previous reading, in the world frame's axes, as a body velocity.
    const bool first = !memory.previous;
    const Eigen::Isometry3d previous = first ? pose : *memory.previous;
    const Matrix6d previous_cov = memory.previous_covariance;
    const double dt = stamp - memory.previous_stamp;
    memory.previous = pose;
    memory.previous_covariance = covariance;
    memory.previous_stamp = stamp;
    if (first) return {InputStatus::FirstDifferential, {}};
    if (!(dt > 0)) return {InputStatus::NotFinite, {}};
    Eigen::Isometry3d delta = previous.inverse() * pose;
    Eigen::Isometry3d rotate_only = Eigen::Isometry3d::Identity();
    rotate_only.linear() = rot;
    delta = rotate_only * delta;
    const Eigen::Vector3d angular = to_rpy(delta.rotation()) / dt;
    UpdateMask twist_mask{};
    for (int i = 0; i < 6; ++i) twist_mask[kVx + i] = mask[kX + i];
    // robot_localization scales the summed covariances by dt; kept so that tuned inputs fuse alike.
    const Matrix6d cov = (rotated + r6 * previous_cov * r6.transpose()) * dt;
    return twist_in_body(stamp, delta.translation() / dt, angular, cov, twist_mask, c, c.twist_rejection_sigmas);
  }
  if (c.relative) {
    if (!memory.first) memory.first = pose;
    pose = memory.first->inverse() * pose;
  }
  const Eigen::Isometry3d world = world_from_f * pose;
  Measurement m;
  m.stamp = stamp;
  m.z.segment<3>(kX) = world.translation();
  m.z.segment<3>(kRoll) = to_rpy(world.rotation());
  m.R.block<6, 6>(kX, kX) = rotated;
  for (int i = 0; i < 6; ++i) m.mask[kX + i] = mask[kX + i];
  return finish(std::move(m), c, c.pose_rejection_sigmas);
}

}  // namespace

std::string_view to_string(InputStatus s) {
  switch (s) {
    case InputStatus::Ok: return "ok";
    case InputStatus::NotSelected: return "nothing selected";
    case InputStatus::NotFinite: return "a selected value or variance is not finite";
    case InputStatus::BadCovariance: return "the covariance is not positive semi-definite";
    case InputStatus::FirstDifferential: return "first reading of a differential input";
    case InputStatus::NoTransform: return "no transform to the filter's frames";
  }
  return "?";
}

Eigen::Vector3d to_rpy(const Eigen::Matrix3d& r) {
  // ZYX: pitch from r(2,0), clamped so that rounding past +-1 gives +-pi/2, not NaN.
  const double pitch = std::asin(std::clamp(-r(2, 0), -1.0, 1.0));
  if (std::abs(r(2, 0)) > 1 - 1e-12) return {0.0, pitch, std::atan2(-r(0, 1), r(1, 1))};
  return {std::atan2(r(2, 1), r(2, 2)), pitch, std::atan2(r(1, 0), r(0, 0))};
}

Eigen::Matrix3d from_rpy(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

PreparedInput prepare_pose(const PoseReading& r, const Eigen::Isometry3d& world_from_f, const InputConfig& c,
                           InputMemory& memory, const StateVector&) {
  if (!any(c.mask, kX, kVx)) return {InputStatus::NotSelected, {}};
  if (!r.position.allFinite() || !r.orientation.coeffs().allFinite()) return {InputStatus::NotFinite, {}};
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = r.position;
  pose.linear() = usable(r.orientation).toRotationMatrix();
  return pose_in_world(r.stamp, pose, r.covariance, world_from_f, c.mask, c, memory);
}

PreparedInput prepare_twist(const TwistReading& r, const Eigen::Isometry3d& body_from_s, const InputConfig& c,
                            const StateVector& state) {
  if (!any(c.mask, kVx, kAx)) return {InputStatus::NotSelected, {}};
  const Eigen::Matrix3d rot = body_from_s.rotation();
  UpdateMask mask = c.mask;
  rotate_mask(mask, kVx, rot);
  rotate_mask(mask, kVroll, rot);
  // A sensor away from the body's origin also sees the rotation's velocity at its lever arm.
  const Eigen::Vector3d linear = rot * r.linear + body_from_s.translation().cross(state.segment<3>(kVroll));
  const Matrix6d r6 = block_rotation(rot);
  UpdateMask twist_mask{};
  for (int i = kVx; i < kAx; ++i) twist_mask[i] = mask[i];
  return twist_in_body(r.stamp, linear, rot * r.angular, r6 * r.covariance * r6.transpose(), twist_mask, c,
                       c.twist_rejection_sigmas);
}

PreparedImu prepare_imu(const ImuReading& r, const Eigen::Isometry3d& body_from_imu, const InputConfig& c,
                        InputMemory& memory, const StateVector& state) {
  PreparedImu out;
  out.orientation.status = out.rates.status = out.acceleration.status = InputStatus::NotSelected;
  const Eigen::Matrix3d mount = body_from_imu.rotation();
  const Eigen::Quaterniond attitude = usable(r.orientation);

  if (any(c.mask, kRoll, kVx) && r.has_orientation()) {
    // The orientation is the sensor's in an earth frame; its frame_id names the mounting, not the
    // frame of the angles. Remove the mounting's angles, then turn roll and pitch by its yaw (a
    // sideways IMU's pitch is the vehicle's roll): robot_localization's treatment, so that the same
    // URDF gives the same vehicle attitude.
    if (!r.orientation.coeffs().allFinite()) {
      out.orientation.status = InputStatus::NotFinite;
    } else {
      const Eigen::Vector3d offset = to_rpy(mount);
      Eigen::Vector3d rpy = to_rpy(attitude.toRotationMatrix()) - offset;
      for (int i = 0; i < 3; ++i) rpy(i) = wrap_angle(rpy(i));
      const Eigen::Matrix3d yaw_only = from_rpy(0, 0, offset.z());
      rpy = yaw_only * rpy;
      Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
      pose.linear() = from_rpy(rpy.x(), rpy.y(), rpy.z());
      UpdateMask mask{};
      for (int i = kRoll; i < kVx; ++i) mask[i] = c.mask[i];
      rotate_mask(mask, kRoll, yaw_only);
      Matrix6d cov = Matrix6d::Zero();
      cov.bottomRightCorner<3, 3>() = yaw_only * r.orientation_covariance * yaw_only.transpose();
      out.orientation = pose_in_world(r.stamp, pose, cov, Eigen::Isometry3d::Identity(), mask, c, memory);
    }
  }
  if (any(c.mask, kVroll, kAx)) {
    TwistReading t;
    t.stamp = r.stamp;
    t.angular = r.angular_velocity;
    t.covariance.bottomRightCorner<3, 3>() = r.angular_velocity_covariance;
    InputConfig rates = c;
    for (int i = 0; i < kVroll; ++i) rates.mask[i] = false;
    for (int i = kAx; i < kStateSize; ++i) rates.mask[i] = false;
    out.rates = prepare_twist(t, body_from_imu, rates, state);
  }
  if (any(c.mask, kAx, kStateSize)) {
    Eigen::Vector3d acc = r.linear_acceleration;
    if (c.remove_gravitational_acceleration) {
      // The sensor's attitude: its own orientation, or the estimate's carried through the mounting.
      const Eigen::Matrix3d sensor_attitude =
          r.has_orientation() ? attitude.toRotationMatrix()
                              : Eigen::Matrix3d(from_rpy(state(kRoll), state(kPitch), state(kYaw)) * mount);
      acc -= sensor_attitude.transpose() * Eigen::Vector3d(0, 0, c.gravity);
    }
    UpdateMask mask{};
    for (int i = kAx; i < kStateSize; ++i) mask[i] = c.mask[i];
    rotate_mask(mask, kAx, mount);
    Measurement m;
    m.stamp = r.stamp;
    m.z.segment<3>(kAx) = mount * acc;
    m.R.block<3, 3>(kAx, kAx) = mount * r.linear_acceleration_covariance * mount.transpose();
    m.mask = mask;
    out.acceleration = finish(std::move(m), c, c.acceleration_rejection_sigmas);
  }
  return out;
}

}  // namespace ndtloc::fusion
