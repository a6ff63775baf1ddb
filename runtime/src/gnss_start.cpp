#include "ndtloc/runtime/gnss_start.hpp"

#include <cmath>
#include <cstdio>

#include "ndtloc/core/stamp.hpp"

namespace ndtloc::runtime {

GnssStart::GnssStart(const MapDatum& datum, GnssStartOptions options)
    : map_from_enu_(datum.map_from_enu()), datum_(datum), options_(options) {}

void GnssStart::add(const io::msg::NavSatFix& fix) {
  const auto& c = fix.position_covariance;
  // Horizontal accuracy where the receiver reports one (COVARIANCE_TYPE_UNKNOWN: taken as good).
  const double sigma = fix.position_covariance_type == 0 ? 0.0 : std::sqrt(std::max(c[0], c[4]));
  if (fix.status < 0 || !std::isfinite(fix.latitude) || !std::isfinite(fix.longitude) || !std::isfinite(fix.altitude) ||
      !std::isfinite(sigma) || sigma > options_.max_sigma) {
    ++refused_;
    return;
  }
  const double t = from_ns(fix.header.stamp_ns);
  if (!fixes_.empty() && t <= fixes_.back().t) {  // out of order or a replay looping: start over
    fixes_.clear();
  }
  ++used_;
  fixes_.push_back({t, map_from_enu_ * enu_of_wgs84(datum_.origin, {fix.latitude, fix.longitude, fix.altitude}), sigma});
  while (fixes_.size() > 1 && t - fixes_.front().t > options_.max_track_s) fixes_.pop_front();
}

std::optional<Eigen::Isometry3d> GnssStart::pose(double stamp, const std::function<double(double, double)>& yaw_turned) const {
  if (fixes_.size() < 2) return std::nullopt;
  const Fix& b = fixes_.back();
  // The newest fix at least min_track behind the last one.
  const Fix* a = nullptr;
  for (auto it = fixes_.rbegin(); it != fixes_.rend(); ++it)
    if ((b.p - it->p).head<2>().norm() >= options_.min_track) {
      a = &*it;
      break;
    }
  if (!a || b.t - a->t <= 0) return std::nullopt;
  const Eigen::Vector2d chord = (b.p - a->p).head<2>();
  double yaw = std::atan2(chord.y(), chord.x());
  if (yaw_turned) yaw += yaw_turned(0.5 * (a->t + b.t), stamp);
  // Along the heading at the track's speed, from the fix to the scan.
  const double speed = chord.norm() / (b.t - a->t);
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();
  pose.translation() = b.p + speed * (stamp - b.t) * Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0);
  pose.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return pose;
}

std::optional<GnssStart::Position> GnssStart::latest() const {
  if (fixes_.empty()) return std::nullopt;
  return Position{fixes_.back().t, fixes_.back().p, fixes_.back().sigma};
}

std::string GnssStart::waiting_for() const {
  if (fixes_.empty()) return refused_ ? "no usable GNSS fix yet (" + std::to_string(refused_) + " refused)" : "no GNSS fix yet";
  double span = 0;
  for (const Fix& f : fixes_) span = std::max(span, (fixes_.back().p - f.p).head<2>().norm());
  char buf[128];
  std::snprintf(buf, sizeof buf, "a GNSS track of %.1f m, waiting for %.0f m for the heading", span, options_.min_track);
  return buf;
}

}  // namespace ndtloc::runtime
