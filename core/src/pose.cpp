#include "ndtloc/core/pose.hpp"

#include <algorithm>
#include <cmath>

namespace ndtloc {
namespace {

// Elementary rotations and their derivatives with respect to the angle.
struct Axis {
  Eigen::Matrix3d r, d, dd;
};

Axis axis_x(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Axis m;
  m.r << 1, 0, 0, 0, c, -s, 0, s, c;
  m.d << 0, 0, 0, 0, -s, -c, 0, c, -s;
  m.dd << 0, 0, 0, 0, -c, s, 0, -s, -c;
  return m;
}
Axis axis_y(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Axis m;
  m.r << c, 0, s, 0, 1, 0, -s, 0, c;
  m.d << -s, 0, c, 0, 0, 0, -c, 0, -s;
  m.dd << -c, 0, -s, 0, 0, 0, s, 0, -c;
  return m;
}
Axis axis_z(double a) {
  const double c = std::cos(a), s = std::sin(a);
  Axis m;
  m.r << c, -s, 0, s, c, 0, 0, 0, 1;
  m.d << -s, -c, 0, c, -s, 0, 0, 0, 0;
  m.dd << -c, s, 0, -s, -c, 0, 0, 0, 0;
  return m;
}

}  // namespace

Eigen::Isometry3d pose_from_vector(const Vector6d& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = p.head<3>();
  t.linear() = axis_x(p[3]).r * axis_y(p[4]).r * axis_z(p[5]).r;
  return t;
}

Vector6d vector_from_pose(const Eigen::Isometry3d& pose) {
  // R = Rx Ry Rz = [[cp cy, -cp sy, sp], [.., .., -sr cp], [.., .., cr cp]].
  const Eigen::Matrix3d& r = pose.linear();
  Vector6d p;
  p.head<3>() = pose.translation();
  p[4] = std::asin(std::clamp(r(0, 2), -1.0, 1.0));
  p[3] = std::atan2(-r(1, 2), r(2, 2));
  p[5] = std::atan2(-r(0, 1), r(0, 0));
  return p;
}

RotationDerivatives rotation_derivatives(double roll, double pitch, double yaw) {
  const Axis x = axis_x(roll), y = axis_y(pitch), z = axis_z(yaw);
  RotationDerivatives out;
  out.r = x.r * y.r * z.r;
  out.d[0] = x.d * y.r * z.r;
  out.d[1] = x.r * y.d * z.r;
  out.d[2] = x.r * y.r * z.d;
  out.dd[0] = x.dd * y.r * z.r;  // roll, roll
  out.dd[1] = x.d * y.d * z.r;   // roll, pitch
  out.dd[2] = x.d * y.r * z.d;   // roll, yaw
  out.dd[3] = x.r * y.dd * z.r;  // pitch, pitch
  out.dd[4] = x.r * y.d * z.d;   // pitch, yaw
  out.dd[5] = x.r * y.r * z.dd;  // yaw, yaw
  return out;
}

Matrix6d euler_covariance_to_map_axes(const Matrix6d& covariance, const Vector6d& p) {
  // Perturbing roll rotates about map X (Rx is outermost), pitch about Rx*Y, yaw about Rx*Ry*Z.
  const Eigen::Matrix3d rx = axis_x(p[3]).r, ry = axis_y(p[4]).r;
  Matrix6d b = Matrix6d::Identity();
  b.block<3, 1>(3, 3) = Eigen::Vector3d::UnitX();
  b.block<3, 1>(3, 4) = rx * Eigen::Vector3d::UnitY();
  b.block<3, 1>(3, 5) = rx * ry * Eigen::Vector3d::UnitZ();
  return b * covariance * b.transpose();
}

Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double f) {
  Eigen::Isometry3d out = Eigen::Isometry3d::Identity();
  out.translation() = (1 - f) * a.translation() + f * b.translation();
  out.linear() = Eigen::Quaterniond(a.linear()).slerp(f, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return out;
}

}  // namespace ndtloc
