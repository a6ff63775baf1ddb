#include "ndtloc/core/fusion/motion_model.hpp"

#include <Eigen/Geometry>

namespace ndtloc::fusion {
namespace {

// R = Rz(yaw) Ry(pitch) Rx(roll) and its derivatives by each angle.
struct Rotation {
  Eigen::Matrix3d r, d_roll, d_pitch, d_yaw;
};

Rotation rotation(double roll, double pitch, double yaw) {
  const double sr = std::sin(roll), cr = std::cos(roll), sp = std::sin(pitch), cp = std::cos(pitch);
  const double sy = std::sin(yaw), cy = std::cos(yaw);
  Eigen::Matrix3d rx, ry, rz, drx, dry, drz;
  rx << 1, 0, 0, 0, cr, -sr, 0, sr, cr;
  ry << cp, 0, sp, 0, 1, 0, -sp, 0, cp;
  rz << cy, -sy, 0, sy, cy, 0, 0, 0, 1;
  drx << 0, 0, 0, 0, -sr, -cr, 0, cr, -sr;
  dry << -sp, 0, cp, 0, 0, 0, -cp, 0, -sp;
  drz << -sy, -cy, 0, cy, -sy, 0, 0, 0, 0;
  return {rz * ry * rx, rz * ry * drx, rz * dry * rx, drz * ry * rx};
}

// Body rates to Euler-angle rates (ZYX): [roll' pitch' yaw'] = E(roll, pitch) w.
Eigen::Matrix3d euler_rate_matrix(double roll, double pitch) {
  const double sr = std::sin(roll), cr = std::cos(roll), cp = std::cos(pitch), tp = std::tan(pitch);
  Eigen::Matrix3d e;
  e << 1, sr * tp, cr * tp, 0, cr, -sr, 0, sr / cp, cr / cp;
  return e;
}

}  // namespace

StateVector predict_state(const StateVector& x, double dt) {
  const Rotation rot = rotation(x(kRoll), x(kPitch), x(kYaw));
  const Eigen::Vector3d v = x.segment<3>(kVx), w = x.segment<3>(kVroll), a = x.segment<3>(kAx);
  StateVector out = x;
  out.segment<3>(kX) += rot.r * (v * dt + 0.5 * a * dt * dt);
  out.segment<3>(kRoll) += euler_rate_matrix(x(kRoll), x(kPitch)) * w * dt;
  out.segment<3>(kVx) += a * dt;
  wrap_angles(out);
  return out;
}

StateMatrix motion_jacobian(const StateVector& x, double dt) {
  const double roll = x(kRoll), pitch = x(kPitch);
  const Rotation rot = rotation(roll, pitch, x(kYaw));
  const Eigen::Vector3d v = x.segment<3>(kVx), w = x.segment<3>(kVroll), a = x.segment<3>(kAx);
  const Eigen::Vector3d travel = v * dt + 0.5 * a * dt * dt;

  StateMatrix f = StateMatrix::Identity();
  f.block<3, 1>(kX, kRoll) = rot.d_roll * travel;
  f.block<3, 1>(kX, kPitch) = rot.d_pitch * travel;
  f.block<3, 1>(kX, kYaw) = rot.d_yaw * travel;
  f.block<3, 3>(kX, kVx) = rot.r * dt;
  f.block<3, 3>(kX, kAx) = rot.r * (0.5 * dt * dt);

  // d(E w)/d roll and d(E w)/d pitch; E does not depend on yaw.
  const double sr = std::sin(roll), cr = std::cos(roll), cp = std::cos(pitch), tp = std::tan(pitch);
  const double wp = w(1), wy = w(2);
  const double a_sr = sr * wp + cr * wy;  // the part of E w that roll moves
  Eigen::Matrix<double, 3, 2> d;
  d << (cr * wp - sr * wy) * tp, a_sr / (cp * cp),
      -sr * wp - cr * wy, 0,
      (cr * wp - sr * wy) / cp, a_sr * tp / cp;
  f.block<3, 2>(kRoll, kRoll) += d * dt;
  f.block<3, 3>(kRoll, kVroll) = euler_rate_matrix(roll, pitch) * dt;
  f.block<3, 3>(kVx, kAx) = Eigen::Matrix3d::Identity() * dt;
  return f;
}

StateMatrix velocity_scaled_noise(const StateMatrix& q, const StateVector& x) {
  // V Q_pose V' with V = |twist| I, as robot_localization scales it.
  const double speed = x.segment<6>(kVx).norm();
  StateMatrix out = q;
  out.block<6, 6>(kX, kX) *= speed * speed;
  return out;
}

}  // namespace ndtloc::fusion
