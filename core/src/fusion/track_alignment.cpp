#include "ndtloc/core/fusion/track_alignment.hpp"

#include <algorithm>
#include <cmath>

namespace ndtloc::fusion {

Eigen::Isometry3d PlanarAlignment::transform(double z) const {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  t.translation() = Eigen::Vector3d(translation.x(), translation.y(), z);
  return t;
}

PlanarAlignment align_tracks(std::span<const Eigen::Vector2d> from, std::span<const Eigen::Vector2d> to) {
  PlanarAlignment a;
  const std::size_t n = std::min(from.size(), to.size());
  a.pairs = static_cast<int>(n);
  if (n == 0) return a;
  Eigen::Vector2d cf = Eigen::Vector2d::Zero(), ct = Eigen::Vector2d::Zero();
  for (std::size_t i = 0; i < n; ++i) cf += from[i], ct += to[i];
  cf /= static_cast<double>(n), ct /= static_cast<double>(n);
  // Cross-covariance of the centred points; in 2-D its best rotation has the closed form
  // yaw = atan2(sum(f x t), sum(f . t)).
  double dot = 0, cross = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d f = from[i] - cf, t = to[i] - ct;
    dot += f.dot(t);
    cross += f.x() * t.y() - f.y() * t.x();
    a.extent = std::max(a.extent, f.norm());
  }
  a.yaw = n >= 2 ? std::atan2(cross, dot) : 0.0;
  const Eigen::Rotation2Dd r(a.yaw);
  a.translation = ct - r * cf;
  double sum = 0;
  for (std::size_t i = 0; i < n; ++i) sum += (r * from[i] + a.translation - to[i]).squaredNorm();
  a.rms = std::sqrt(sum / static_cast<double>(n));
  return a;
}

}  // namespace ndtloc::fusion
