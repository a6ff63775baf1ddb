// Motion compensation of a scan (as KISS-ICP's Deskew): a spinning LiDAR measures each point from
// where the vehicle was at that point's firing time; moving every point into the frame of one
// reference time, under constant body velocity, removes the skew (0.8 m across a scan at 8 m/s).
#pragma once

#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace ndtloc {

// Body-frame velocity: linear (m/s) and angular (rad/s), constant over a scan.
struct Twist {
  Eigen::Vector3d linear{0, 0, 0};
  Eigen::Vector3d angular{0, 0, 0};
};

// The body's motion over dt seconds at constant twist: exp([w, v]^ dt) on SE(3) (Barfoot,
// "State Estimation for Robotics", eq. 7.86: translation V(phi) v dt with V the left Jacobian).
Eigen::Isometry3d integrate(const Twist& twist, double dt);
// The twist that moves `from` to `to` in dt seconds (body frame of `from`): the inverse of integrate.
Twist twist_between(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to, double dt);

// out[i] = integrate(twist, dt[i]) * points[i]: point i, measured in the body frame at the reference
// time plus dt[i] seconds, in the body frame of the reference time. out may alias points.
// Throws std::invalid_argument when the spans' sizes differ.
void deskew(std::span<const Eigen::Vector3f> points, std::span<const float> dt, const Twist& twist,
            std::span<Eigen::Vector3f> out);

}  // namespace ndtloc
