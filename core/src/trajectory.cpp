#include "ndtloc/core/trajectory.hpp"

#include <algorithm>
#include <cmath>

#include "ndtloc/core/pose.hpp"

namespace ndtloc {

std::optional<Eigen::Isometry3d> pose_at(const Trajectory& trajectory, double t, double max_gap, double same_stamp) {
  const auto& p = trajectory.poses;
  if (p.empty() || t < p.front().t - same_stamp || t > p.back().t + same_stamp) return std::nullopt;
  const auto after = std::lower_bound(p.begin(), p.end(), t, [](const StampedPose& s, double x) { return s.t < x; });
  if (after != p.end() && after->t - t <= same_stamp) return after->pose;
  if (after != p.begin() && t - (after - 1)->t <= same_stamp) return (after - 1)->pose;
  if (after == p.end() || after == p.begin()) return std::nullopt;
  const auto before = after - 1;  // t > p.front().t, so after > begin
  const double span = after->t - before->t;
  if (span > max_gap) return std::nullopt;
  return interpolate(before->pose, after->pose, (t - before->t) / span);
}

std::optional<std::size_t> Trajectory::column(std::string_view name) const {
  const auto at = std::find(extra_names.begin(), extra_names.end(), name);
  if (at == extra_names.end()) return std::nullopt;
  return static_cast<std::size_t>(at - extra_names.begin());
}

std::optional<bool> tracking_state(const Trajectory& t, const StampedPose& p) {
  const auto c = t.column(kStateColumn);
  if (!c) return std::nullopt;
  return *c < p.extra.size() && p.extra[*c] == 1;
}

double yaw_of(const Eigen::Isometry3d& pose) { return std::atan2(pose.linear()(1, 0), pose.linear()(0, 0)); }

double angle_difference(double a, double b) {
  double d = std::remainder(a - b, 2 * M_PI);
  if (d <= -M_PI) d += 2 * M_PI;
  return d;
}

Statistics statistics(std::vector<double> v) {
  Statistics s;
  s.count = v.size();
  if (v.empty()) return s;
  double sum = 0, sum2 = 0;
  for (double x : v) sum += x, sum2 += x * x;
  const double n = static_cast<double>(v.size());
  s.mean = sum / n;
  s.rmse = std::sqrt(sum2 / n);
  std::sort(v.begin(), v.end());
  s.max = v.back();
  s.median = v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
  s.p99 = v[std::min(v.size() - 1, static_cast<std::size_t>(std::ceil(0.99 * n)) - 1)];
  return s;
}

namespace {

// e' S^-1 e of the horizontal error with the pose's own covariance columns (xx, xy, yy), the
// reference's variance added; nullopt where the pose reports none or it is not positive definite.
std::optional<double> nees_of(const Eigen::Vector2d& error, const StampedPose& s, std::size_t xx, std::size_t xy,
                              std::size_t yy, double reference_variance) {
  if (std::max({xx, xy, yy}) >= s.extra.size()) return std::nullopt;
  Eigen::Matrix2d S;
  S << s.extra[xx], s.extra[xy], s.extra[xy], s.extra[yy];
  S.diagonal().array() += reference_variance;
  if (!S.allFinite() || !(S(0, 0) > 0) || !(S.determinant() > 0)) return std::nullopt;
  return error.dot(S.inverse() * error);
}

}  // namespace

TrajectoryErrors evaluate(const Trajectory& estimate, const Trajectory& reference, const EvalOptions& o) {
  TrajectoryErrors e;
  e.estimated = estimate.poses.size();
  std::vector<Eigen::Isometry3d> est, ref;  // matched pairs, in time order
  std::size_t within = 0;
  const auto xx = estimate.column(kCovarianceColumns[0]), xy = estimate.column(kCovarianceColumns[1]),
             yy = estimate.column(kCovarianceColumns[2]);
  std::size_t consistent = 0;
  double nees_sum = 0;
  for (const StampedPose& s : estimate.poses) {
    const auto r = pose_at(reference, s.t, o.max_gap, kSameStamp);
    if (!r) continue;
    const Eigen::Vector3d error = s.pose.translation() - r->translation();
    // A localizer's pose that is not tracking is its prediction: its covariance is the prediction's.
    if (xx && xy && yy && tracking_state(estimate, s).value_or(true))
      if (const auto n = nees_of(error.head<2>(), s, *xx, *xy, *yy, o.reference_sigma * o.reference_sigma)) {
        ++e.nees.count;
        nees_sum += *n;
        consistent += *n <= kChiSquare2Dof95;
      }
    const double dt = error.norm();
    const double dyaw = std::abs(angle_difference(yaw_of(s.pose), yaw_of(*r))) * 180.0 / M_PI;
    e.times.push_back(s.t);
    e.translation_errors.push_back(dt);
    e.yaw_errors_deg.push_back(dyaw);
    within += dt <= o.bound_translation && dyaw <= o.bound_yaw_deg;
    est.push_back(s.pose);
    ref.push_back(*r);
  }
  e.matched = est.size();
  e.translation = statistics(e.translation_errors);
  e.yaw_deg = statistics(e.yaw_errors_deg);
  e.within_bound = e.matched ? static_cast<double>(within) / static_cast<double>(e.matched) : 0.0;
  if (e.nees.count) {
    e.nees.within_95 = static_cast<double>(consistent) / static_cast<double>(e.nees.count);
    e.nees.mean = nees_sum / static_cast<double>(e.nees.count);
  }

  // Relative pose error: from each matched pose i to the first j at least rpe_distance further along
  // the reference path, the translation of (ref_i^-1 ref_j)^-1 (est_i^-1 est_j).
  std::vector<double> along(ref.size(), 0.0);
  for (std::size_t k = 1; k < ref.size(); ++k)
    along[k] = along[k - 1] + (ref[k].translation() - ref[k - 1].translation()).norm();
  std::vector<double> rpe;
  std::size_t j = 0;
  for (std::size_t i = 0; i < ref.size(); ++i) {
    j = std::max(j, i + 1);
    while (j < ref.size() && along[j] - along[i] < o.rpe_distance * (1 - 1e-9)) ++j;  // not fooled by rounding
    if (j >= ref.size()) break;
    const Eigen::Isometry3d delta = (ref[i].inverse() * ref[j]).inverse() * (est[i].inverse() * est[j]);
    rpe.push_back(delta.translation().norm());
  }
  e.rpe = statistics(std::move(rpe));

  std::vector<double> steps;
  for (std::size_t k = 1; k < est.size(); ++k)
    steps.push_back(((est[k].translation() - ref[k].translation()) - (est[k - 1].translation() - ref[k - 1].translation())).norm());
  e.error_step = statistics(std::move(steps));

  for (std::size_t c = 0; c < estimate.extra_names.size(); ++c) {
    // The covariance is judged by its consistency, not summarised.
    if (std::find(std::begin(kCovarianceColumns), std::end(kCovarianceColumns), estimate.extra_names[c]) !=
        std::end(kCovarianceColumns))
      continue;
    std::vector<double> v;
    for (const StampedPose& s : estimate.poses)
      if (c < s.extra.size() && std::isfinite(s.extra[c])) v.push_back(s.extra[c]);
    e.extras.emplace_back(estimate.extra_names[c], statistics(std::move(v)));
  }
  return e;
}

}  // namespace ndtloc
