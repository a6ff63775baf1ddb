// Pose math: the Euler XYZ parameterisation of Magnusson's NDT (thesis eq. 6.17), as PCL uses it:
//   T(p) = Translation(x, y, z) * Rx(roll) * Ry(pitch) * Rz(yaw),   p = (x, y, z, roll, pitch, yaw).
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ndtloc {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

Eigen::Isometry3d pose_from_vector(const Vector6d& p);
// Inverse of pose_from_vector for |pitch| < 90 degrees; roll and yaw in (-pi, pi].
Vector6d vector_from_pose(const Eigen::Isometry3d& pose);

// The pose a fraction f of the way from a to b: translation linearly, rotation by slerp.
Eigen::Isometry3d interpolate(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b, double f);

// Rotation part of T(p) and its first and second derivatives with respect to (roll, pitch, yaw):
// d[i] = dR/dθi and dd[k] = d²R/dθi dθj for (i, j) = (0,0), (0,1), (0,2), (1,1), (1,2), (2,2).
// Applied to a point x they give the angular columns of the point Jacobian (eq. 6.18/6.19) and the
// second-order terms of the point Hessian (eq. 6.20/6.21); computed once per pose, not per point.
struct RotationDerivatives {
  Eigen::Matrix3d r;
  Eigen::Matrix3d d[3];
  Eigen::Matrix3d dd[6];
};
RotationDerivatives rotation_derivatives(double roll, double pitch, double yaw);

// Maps a covariance over p (x, y, z, roll, pitch, yaw) to one over (x, y, z) and small rotations about
// the fixed map axes X, Y, Z (R' = exp([w]x) R), the convention of geometry_msgs/PoseWithCovariance.
Matrix6d euler_covariance_to_map_axes(const Matrix6d& covariance, const Vector6d& p);

}  // namespace ndtloc
