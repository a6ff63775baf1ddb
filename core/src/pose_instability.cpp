#include "ndtloc/core/pose_instability.hpp"

#include <cmath>

#include <Eigen/Cholesky>

namespace ndtloc {
namespace {

double heading_of(const Eigen::Isometry3d& pose) {
  const Eigen::Vector3d x = pose.linear().col(0);
  return std::atan2(x.y(), x.x());
}

double wrapped(double a) { return std::remainder(a, 2 * M_PI); }

}  // namespace

std::optional<InstabilityCheck> PoseInstabilityMonitor::add(double stamp, const Eigen::Isometry3d& pose,
                                                           const Eigen::Matrix<double, 6, 6>& covariance, bool good,
                                                           const std::optional<Twist>& wheels) {
  Entry e;
  e.stamp = stamp, e.pose = pose, e.good = good;
  const int axes[] = {0, 1, 5};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) e.covariance(i, j) = covariance(axes[i], axes[j]);
  if (!wheels || size_ == 0 || !(stamp > at(size_ - 1).stamp) || !e.covariance.allFinite()) {
    size_ = 0;
  } else {
    const double dt = stamp - at(size_ - 1).stamp;
    e.step = integrate(*wheels, dt);
    e.distance = wheels->linear.head<2>().norm() * dt;
  }
  if (size_ == kCapacity) {
    // Full (scans faster than the ring holds a window of): the second oldest goes into the third,
    // so that the oldest still starts a window.
    Entry& next = at(2);
    next.step = at(1).step * next.step, next.distance += at(1).distance;
    at(1) = at(0);
    first_ = (first_ + 1) % kCapacity, --size_;
  }
  at(size_++) = e;

  // The newest good pose at least `window` old starts the dead reckoning; older ones go.
  std::size_t start = size_;
  for (std::size_t i = size_ - 1; i-- > 0;)
    if (at(i).good && stamp - at(i).stamp >= options_.window) {
      start = i;
      break;
    }
  if (start == size_) return std::nullopt;
  first_ = (first_ + start) % kCapacity, size_ -= start;

  const Entry& from = at(0);
  Eigen::Isometry3d reckoned = from.pose;
  double distance = 0;
  for (std::size_t i = 1; i < size_; ++i) reckoned = reckoned * at(i).step, distance += at(i).distance;
  const double span = stamp - from.stamp;

  // The difference in the dead reckoning's own axes: along its heading, across it, and the heading.
  const double h = heading_of(reckoned);
  const Eigen::Rotation2Dd to_track(-h);
  const Eigen::Vector2d d = to_track * (pose.translation() - reckoned.translation()).head<2>();
  InstabilityCheck c;
  c.along = d.x(), c.across = d.y(), c.heading = wrapped(heading_of(pose) - h), c.span = span;

  // Dead reckoning's error over `span` and `distance`: odometry's scale along the track, its heading
  // drift (growing linearly, so the track bends by half of it on average) across, and what it
  // misses besides on both (prediction_uncertainty.hpp's odometry model, split by axis).
  const double missed = 0.5 * noise_.odometry_accel * span * span;
  const double heading_sigma = noise_.odometry_yaw_drift * span;
  const double along_sigma = noise_.odometry_drift * distance + missed;
  const double across_sigma = 0.5 * heading_sigma * distance + missed;
  // Both estimates' covariances, turned into the track's axes.
  Eigen::Matrix3d rotate = Eigen::Matrix3d::Identity();
  rotate.topLeftCorner<2, 2>() = to_track.toRotationMatrix();
  Eigen::Matrix3d s = rotate * (from.covariance + e.covariance) * rotate.transpose();
  s.diagonal() += Eigen::Vector3d(along_sigma * along_sigma, across_sigma * across_sigma, heading_sigma * heading_sigma);
  const Eigen::LDLT<Eigen::Matrix3d> ldlt(s);
  const Eigen::Vector3d v(c.along, c.across, c.heading);
  c.chi_square = ldlt.info() == Eigen::Success && ldlt.isPositive() ? v.dot(ldlt.solve(v)) : INFINITY;
  return c;
}

}  // namespace ndtloc
