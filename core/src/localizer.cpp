#include "ndtloc/core/localizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace ndtloc {
namespace {

constexpr std::string_view kLowNvtl = "low nvtl";

// A match that ended where it could be judged: converged, out of iterations, or dithering.
bool usable(const NdtResult& m) {
  return m.reason == StopReason::Converged || m.reason == StopReason::MaxIterations || m.reason == StopReason::Oscillation;
}

}  // namespace

std::string_view to_string(TrackingState state) {
  switch (state) {
    case TrackingState::Initializing: return "initializing";
    case TrackingState::Tracking: return "tracking";
    case TrackingState::Lost: return "lost";
  }
  return "?";
}

Localizer::Localizer(LocalizerOptions options) : options_(options), ndt_(options.ndt), voxel_grid_(options.filter) {}

void Localizer::prepare(std::span<const Eigen::Vector3f> points, std::span<const float> dt, const Twist& twist) {
  std::span<const Eigen::Vector3f> source = points;
  if (options_.deskew && dt.size() == points.size() && !points.empty()) {
    deskewed_.resize(points.size());
    deskew(points, dt, twist, deskewed_);
    source = deskewed_;
  }
  // A scan that comes downsampled (the voxel_filter's) is matched as it is.
  if ((options_.filter.leaf.array() > 0).all())
    voxel_grid_.filter(source, filtered_);
  else
    filtered_.assign(source.begin(), source.end());
}

void Localizer::set_initial_pose(double stamp, const Eigen::Isometry3d& pose) {
  stamp_ = good_stamp_ = stamp;
  pose_ = good_pose_ = pose;
  has_pose_ = true;
  state_ = TrackingState::Initializing;
  twist_ = {};
  good_in_a_row_ = bad_in_a_row_ = 0;
  next_start_ = 1;
}

Eigen::Isometry3d Localizer::predict(double stamp) const { return pose_ * integrate(twist_, stamp - stamp_); }

bool Localizer::believable(const NdtResult& r, const Eigen::Isometry3d& prediction, bool check_jump,
                           std::string_view& why) const {
  // Tracking checks the jump; a search has none to check, so it must score higher instead.
  const double min_nvtl = check_jump ? options_.min_nvtl : options_.min_nvtl + options_.relocalize_margin;
  if (!usable(r)) {
    why = to_string(r.reason);
    return false;
  }
  if (!(r.nvtl >= min_nvtl)) {
    why = kLowNvtl;
    return false;
  }
  if (check_jump) {
    const Eigen::Isometry3d d = prediction.inverse() * r.pose;
    if (d.translation().norm() > options_.max_jump ||
        Eigen::AngleAxisd(d.linear()).angle() > options_.max_jump_deg * M_PI / 180) {
      why = "jump beyond the motion bound";
      return false;
    }
  }
  why = "";
  return true;
}

NdtResult Localizer::search(std::span<const Eigen::Vector3f> points, const Eigen::Isometry3d& guess, double scale,
                            int& starts) {
  // x, y at 0 and +-radius * scale; yaw every search_yaw_deg out to +-search_yaw_deg * scale (the
  // basin of a match is a few degrees wide in yaw, but metres in x and y). Built when the scale changes.
  if (scale != starts_scale_) {
    const double r = options_.search_radius * scale, a = options_.search_yaw_deg * M_PI / 180;
    const int yaw_steps = static_cast<int>(std::ceil(scale));
    starts_.clear();
    for (int k = 0; k < 2 * yaw_steps + 1; ++k) {
      const int step = (k + 1) / 2;                      // 0, 1, 1, 2, 2, ...
      const double yaw = (k % 2 == 1 ? -step : step) * a;  // 0, -a, +a, -2a, +2a, ...
      for (const double dx : {0.0, -r, r})
        for (const double dy : {0.0, -r, r}) starts_.emplace_back(dx, dy, yaw);
    }
    starts_scale_ = scale;
    next_start_ = 1;
  }
  auto align_at = [&](const Eigen::Vector3d& offset) {
    Eigen::Isometry3d start = guess;
    start.translate(Eigen::Vector3d(offset.x(), offset.y(), 0));
    start.rotate(Eigen::AngleAxisd(offset.z(), Eigen::Vector3d::UnitZ()));
    ++starts;
    return ndt_.align(map_, points, start);
  };
  starts = 0;
  // The guess itself first: when it is good the others rarely beat it (the usual case after a short loss).
  NdtResult best = align_at(starts_[0]);
  std::string_view why;
  if (believable(best, guess, false, why)) return best;
  bool have = usable(best);
  // Then the others, from where the last scan stopped, while this scan's budget of iterations
  // lasts. A start runs to its end (a match cut short cannot be judged by its NVTL).
  const int budget = options_.search_iterations > 0 ? options_.search_iterations : std::numeric_limits<int>::max();
  int spent = 0;
  for (std::size_t tried = 1; tried < starts_.size() && spent < budget; ++tried) {
    const Eigen::Vector3d& offset = starts_[next_start_];
    next_start_ = next_start_ + 1 < starts_.size() ? next_start_ + 1 : 1;
    const NdtResult m = align_at(offset);
    spent += std::max(1, m.iterations);
    if (usable(m) && (!have || m.nvtl > best.nvtl)) best = m, have = true;
  }
  return best;
}

bool Localizer::refine(std::span<const Eigen::Vector3f> raw, std::span<const float> dt, const Twist& used, double stamp,
                       bool check_jump, Localization& out) {
  const double span = stamp - good_stamp_;
  if (!options_.deskew || dt.empty() || !(span > 1e-3 && span < 1.0)) return false;
  // Did the motion change? Then the scan was deskewed with the wrong one: again, corrected.
  const Twist corrected = twist_between(good_pose_, out.ndt.pose, span);
  if ((corrected.angular - used.angular).norm() <= options_.refine_angular &&
      (corrected.linear - used.linear).norm() <= options_.refine_linear)
    return false;
  std::swap(first_pass_, filtered_);  // buffers swapped, not reallocated
  prepare(raw, dt, corrected);
  NdtResult again = ndt_.align(map_, filtered_, out.ndt.pose);
  std::string_view why;
  if (!believable(again, out.prediction, check_jump, why)) {
    std::swap(first_pass_, filtered_);  // matched_points() stays the scan the pose belongs to
    return false;
  }
  again.iterations += out.ndt.iterations;
  out.ndt = again;
  out.refined = true;
  ++out.starts;
  return true;
}

Localization Localizer::process(double stamp, std::span<const Eigen::Vector3f> raw, std::span<const float> dt,
                                const std::optional<Twist>& measured) {
  const Twist motion = measured ? *measured : twist_;
  prepare(raw, dt, motion);
  const std::span<const Eigen::Vector3f> points = filtered_;
  Localization out;
  out.stamp = stamp;
  out.prediction = !has_pose_ ? Eigen::Isometry3d::Identity()
                   : measured ? pose_ * integrate(*measured, stamp - stamp_)
                              : predict(stamp);
  std::string_view why;
  bool good = false;
  if (!has_pose_) {
    why = "no initial pose";
  } else if (map_.empty()) {
    why = "no map";
  } else if (state_ == TrackingState::Tracking) {
    out.ndt = ndt_.align(map_, points, out.prediction);
    good = believable(out.ndt, out.prediction, true, why);
    // A match that only scored low may be a scan deskewed with the wrong motion (the first scan of a
    // turn, deskewed as if straight on): it gets the second pass too, and must pass every check then.
    if ((good || why == kLowNvtl) && !measured && refine(raw, dt, motion, stamp, true, out)) good = true, why = "";
  } else {
    // Initializing or lost: a multi-start search around the prediction, wider after a while.
    const double scale = std::min(3.0, 1.0 + static_cast<double>(bad_in_a_row_ / options_.search_scans));
    out.ndt = search(points, out.prediction, scale, out.starts);
    good = believable(out.ndt, out.prediction, false, why);
    // Lost in a turn the constant-velocity model did not see coming, every scan is deskewed wrongly:
    // the best start, deskewed with the motion it implies since the last good pose, may convince.
    if (!good && why == kLowNvtl && !measured && refine(raw, dt, motion, stamp, false, out)) good = true, why = "";
  }
  out.good = good;
  out.reason = why;
  if (good) {
    const Eigen::Isometry3d pose = out.ndt.pose;
    const double dt = stamp - stamp_;
    // The velocity of two good matches in a row. After a loss the last one stands (the vehicle
    // has not stopped because we lost it); anything implausible restarts from rest.
    if (state_ == TrackingState::Tracking && dt > 1e-3 && dt < 1.0) {
      twist_ = twist_between(pose_, pose, dt);
      if (twist_.linear.norm() > options_.max_speed) twist_ = {};
    }
    pose_ = good_pose_ = pose;
    stamp_ = good_stamp_ = stamp;
    state_ = TrackingState::Tracking;
    bad_in_a_row_ = 0;
    next_start_ = 1;
    ++good_in_a_row_;
    out.pose = pose;
    out.covariance = out.ndt.covariance_valid ? out.ndt.covariance : Eigen::Matrix<double, 6, 6>::Identity() * 0.01;
  } else {
    // Report the prediction, never the failed match, with an uncertainty that grows.
    if (has_pose_) {
      pose_ = out.prediction;
      stamp_ = stamp;
    }
    if (state_ == TrackingState::Tracking) state_ = TrackingState::Lost;
    ++bad_in_a_row_;
    good_in_a_row_ = 0;
    out.pose = pose_;
    const double sigma = options_.lost_sigma + options_.lost_sigma_per_s * std::max(0.0, stamp - good_stamp_);
    out.covariance.setZero();
    out.covariance.diagonal() << sigma * sigma, sigma * sigma, sigma * sigma, 0.04 * sigma * sigma,
        0.04 * sigma * sigma, 0.04 * sigma * sigma;
  }
  out.state = state_;
  return out;
}

}  // namespace ndtloc
