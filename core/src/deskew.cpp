#include "ndtloc/core/deskew.hpp"

#include <cmath>
#include <stdexcept>

namespace ndtloc {
namespace {

Eigen::Matrix3d hat(const Eigen::Vector3d& w) {
  Eigen::Matrix3d m;
  m << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return m;
}

}  // namespace

Eigen::Isometry3d integrate(const Twist& twist, double dt) {
  const Eigen::Vector3d phi = twist.angular * dt, rho = twist.linear * dt;
  const double theta = phi.norm(), t2 = theta * theta;
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  if (theta > 0) t.linear() = Eigen::AngleAxisd(theta, phi / theta).toRotationMatrix();
  // V = I + (1 - cos t) / t^2 K + (t - sin t) / t^3 K^2; under 1e-4 rad by the series, where the
  // closed forms lose every digit (1 - cos t is 0 in doubles below about 1e-8).
  const bool small = theta < 1e-4;
  const double a = small ? 0.5 - t2 / 24 : (1 - std::cos(theta)) / t2;
  const double b = small ? 1.0 / 6 - t2 / 120 : (theta - std::sin(theta)) / (t2 * theta);
  const Eigen::Matrix3d k = hat(phi);
  t.translation() = (Eigen::Matrix3d::Identity() + a * k + b * k * k) * rho;
  return t;
}

Twist twist_between(const Eigen::Isometry3d& from, const Eigen::Isometry3d& to, double dt) {
  const Eigen::Isometry3d delta = from.inverse() * to;
  const Eigen::AngleAxisd aa(delta.linear());
  const Eigen::Vector3d phi = aa.angle() * aa.axis();
  const double theta = aa.angle(), t2 = theta * theta;
  const Eigen::Matrix3d k = hat(phi);
  // V^-1 = I - K / 2 + (1 / t^2) (1 - (t sin t) / (2 (1 - cos t))) K^2; the coefficient by its
  // series, 1/12 + t^2/720, under 1e-4 rad (two poses equal to the last bit gave 0/0 here: NaN).
  const double c = theta < 1e-4 ? 1.0 / 12 + t2 / 720 : (1 - theta * std::sin(theta) / (2 * (1 - std::cos(theta)))) / t2;
  const Eigen::Matrix3d v_inv = Eigen::Matrix3d::Identity() - 0.5 * k + c * k * k;
  Twist w;
  w.angular = phi / dt;
  w.linear = v_inv * delta.translation() / dt;
  return w;
}

void deskew(std::span<const Eigen::Vector3f> points, std::span<const float> dt, const Twist& twist,
            std::span<Eigen::Vector3f> out) {
  if (points.size() != dt.size() || out.size() != points.size())
    throw std::invalid_argument("deskew: points, times and output differ in size");
  // Within one scan the rotation is a small angle: the second-order series of exp is exact to
  // 1e-7 rad for 0.1 s at 1 rad/s, and needs no trigonometry per point.
  const Eigen::Vector3d w = twist.angular, v = twist.linear;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const double t = dt[i];
    const Eigen::Vector3d phi = w * t;
    const Eigen::Vector3d p = points[i].cast<double>();
    const Eigen::Vector3d pxp = phi.cross(p);
    const Eigen::Vector3d rotated = p + pxp + 0.5 * phi.cross(pxp) + phi.cross(phi.cross(pxp)) / 6.0;
    // V rho, to the same order.
    const Eigen::Vector3d rho = v * t;
    const Eigen::Vector3d pxr = phi.cross(rho);
    out[i] = (rotated + rho + 0.5 * pxr + phi.cross(pxr) / 6.0).cast<float>();
  }
}

}  // namespace ndtloc
