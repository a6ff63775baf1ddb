#include "ndtloc/core/localizer.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <Eigen/Eigenvalues>

#include "ndtloc/core/match_quality.hpp"

namespace ndtloc {
namespace {

constexpr std::string_view kLowFit = "low fit";
constexpr std::string_view kDegenerate = "degenerate";

// The absolute limits, when configured: the (x, y) Laplace ellipse's shape and size.
bool beyond_sigma_limits(const NdtResult& r, const LocalizerOptions& o) {
  if (!(o.max_sigma_ratio > 0) && !(o.max_sigma > 0)) return false;
  const HorizontalSigma s = horizontal_sigma(r);
  return (o.max_sigma_ratio > 0 && !(s.ratio() <= o.max_sigma_ratio)) || (o.max_sigma > 0 && !(s.longest <= o.max_sigma));
}

double rotation_angle(const Eigen::Isometry3d& d) { return Eigen::AngleAxisd(d.linear()).angle(); }

VoxelGridOptions shifted_by_half_a_leaf(VoxelGridOptions o) {
  o.origin += 0.5 * o.leaf;
  return o;
}

// A pose composed over and over (a loss that lasts, search after search) drifts off a rotation by
// rounding, and the drift feeds on itself through each inverse: kept a rotation.
Eigen::Isometry3d orthonormal(Eigen::Isometry3d pose) {
  pose.linear() = Eigen::Quaterniond(pose.linear()).normalized().toRotationMatrix();
  return pose;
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

Localizer::Localizer(LocalizerOptions options)
    : options_(options),
      ndt_(options.ndt),
      ndt_2d_(options.ndt),
      voxel_grid_(options.filter),
      shifted_grid_(shifted_by_half_a_leaf(options.filter)),
      search_(search_grid(options)) {}

void Localizer::prepare(std::span<const Eigen::Vector3f> points, std::span<const float> dt, const Twist& twist) {
  std::span<const Eigen::Vector3f> source = points;
  mean_age_ = 0;
  if (options_.deskew && dt.size() == points.size() && !points.empty()) {
    deskewed_.resize(points.size());
    deskew(points, dt, twist, deskewed_);
    source = deskewed_;
    double age = 0;
    for (const float t : dt) age += std::abs(t);
    mean_age_ = age / static_cast<double>(dt.size());
  }
  // A scan that comes downsampled (the voxel_filter's) is matched as it is.
  if ((options_.filter.leaf.array() > 0).all())
    voxel_grid_.filter(source, filtered_);
  else
    filtered_.assign(source.begin(), source.end());
  // The covariance's second estimate: the same points on a grid shifted by half a leaf.
  if (options_.covariance == CovarianceMode::Resample && (options_.filter.leaf.array() > 0).all())
    shifted_grid_.filter(source, resampled_);
  else
    resampled_.clear();
  // How far a heading error moves the scan's points, on average.
  double sum = 0;
  for (const Eigen::Vector3f& p : filtered_) sum += p.head<2>().norm();
  mean_range_ = filtered_.empty() ? 0.0 : sum / static_cast<double>(filtered_.size());
}

void Localizer::set_initial_pose(double stamp, const Eigen::Isometry3d& pose) {
  stamp_ = good_stamp_ = stamp;
  pose_ = good_pose_ = expected_ = pose;
  has_pose_ = true;
  state_ = TrackingState::Initializing;
  twist_ = {};
  velocity_span_ = 0;
  search_.reset();
}

void Localizer::forget() {
  has_pose_ = false;
  state_ = TrackingState::Initializing;
  twist_ = {};
  velocity_span_ = 0;
  search_.reset();
}

double Localizer::reach(const PredictionSigma& u) const { return u.position + u.yaw * mean_range_; }

MotionSource Localizer::motion_source(bool measured) const {
  if (measured) return MotionSource::Odometry;
  return velocity_span_ > 0 ? MotionSource::ConstantVelocity : MotionSource::None;
}

PredictionSigma Localizer::uncertainty(double stamp, const std::optional<Twist>& measured) const {
  return uncertainty_over(stamp - good_stamp_, measured);
}

PredictionSigma Localizer::uncertainty_over(double elapsed, const std::optional<Twist>& measured) const {
  return prediction_sigma(options_.motion, motion_source(measured.has_value()), elapsed, velocity_span_,
                          measured ? measured->linear.norm() : 0.0);
}

double Localizer::extrapolated(double stamp) const {
  // Beyond the time its uncertainty reaches max_extrapolation_sigma the motion model says nothing
  // of where the vehicle is: the estimate holds still there instead of running off the map.
  const double limit = good_stamp_ + extrapolation_limit(options_.motion, motion_source(false), velocity_span_,
                                                         options_.max_extrapolation_sigma);
  return std::max(0.0, std::min(stamp, limit) - stamp_);
}

Eigen::Isometry3d Localizer::predict(double stamp) const { return expected_ * integrate(twist_, stamp - stamp_); }

Eigen::Isometry3d Localizer::held(double stamp) const { return pose_ * integrate(twist_, extrapolated(stamp)); }

HorizontalSigma horizontal_sigma(const NdtResult& r) {
  constexpr double kInfinity = std::numeric_limits<double>::infinity();
  if (!r.covariance_valid) return {kInfinity, kInfinity};
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> e(r.covariance.topLeftCorner<2, 2>(), Eigen::EigenvaluesOnly);
  const Eigen::Vector2d l = e.eigenvalues();  // ascending
  return {std::sqrt(std::max(0.0, l(1))), std::sqrt(std::max(0.0, l(0)))};
}

std::string_view match_refusal(const NdtResult& r, const LocalizerOptions& o, bool search) {
  if (!usable(r)) return to_string(r.reason);
  if (!(r.fit >= (search ? o.search_min_fit : o.min_fit))) return kLowFit;
  if (o.min_nvtl > 0 && !(r.nvtl >= o.min_nvtl + (search ? o.relocalize_margin : 0.0))) return kLowFit;
  if (!(r.sharpness >= o.min_sharpness) || beyond_sigma_limits(r, o)) return kDegenerate;
  if (!std::isnan(r.contrast) && !(r.contrast >= o.min_contrast)) return kDegenerate;
  return "";
}

bool Localizer::within_gate(const Eigen::Isometry3d& pose, const Localization& at) const {
  return within_gate(pose, at.prediction, at.uncertainty);
}

bool Localizer::within_gate(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& prediction,
                            const PredictionSigma& u) const {
  // Before a first good match there is no prediction to hold a match to: the start may be off.
  if (state_ == TrackingState::Initializing) return true;
  const Eigen::Isometry3d d = prediction.inverse() * pose;
  const Eigen::Vector3d step = pose.translation() - prediction.translation();  // map axes: z is up
  const double moved = d.translation().norm(), turned = rotation_angle(d);
  return step.head<2>().norm() <= options_.jump_gate * u.position && std::abs(step.z()) <= options_.jump_gate * u.vertical &&
         turned <= options_.jump_gate * u.yaw &&
         !(options_.max_jump > 0 && moved > options_.max_jump) &&
         !(options_.max_jump_deg > 0 && turned > options_.max_jump_deg * M_PI / 180);
}

bool Localizer::believable(NdtResult& r, const Localization& at, Judged judged, std::string_view& why) const {
  const bool search = judged == Judged::Searched;
  why = match_refusal(r, options_, search);
  if (!why.empty()) return false;
  why = against_session(r, judged);
  if (!why.empty()) return false;
  // Before a first good match there is no motion to compare the weakest direction with.
  if (options_.max_weak_share > 0 && state_ != TrackingState::Initializing &&
      !(horizontal_sigma(r).longest <= options_.max_weak_share * scan_interval_sigma_)) {
    why = kDegenerate;
    return false;
  }

  // Contrast costs two more evaluations of the score: matches the prediction does not pin only. Those
  // it holds within a voxel tracked the same without it on every scene and sequence.
  if (judged != Judged::Tracked && std::isnan(r.contrast) && options_.min_contrast > 0) {
    matcher().rate_contrast(filtered_, r);
    why = match_refusal(r, options_, search);
    if (!why.empty()) return false;
  }
  // The jump gate, tracking or lost: off the prediction by more than its uncertainty allows (sigmas
  // of position and heading; a loss that lasts widens it), or beyond the absolute limits when set.
  if (!within_gate(r.pose, at)) {
    why = "jump beyond the motion bound";
    return false;
  }
  return true;
}

std::string_view Localizer::against_session(const NdtResult& r, Judged judged) const {
  if (!(r.fit >= relative_fit(judged == Judged::Searched))) return kLowFit;
  if (judged != Judged::Tracked && !(r.sharpness >= options_.search_min_relative_sharpness * typical_sharpness_)) return kDegenerate;
  if (judged != Judged::Tracked && !(coverage(r) >= options_.search_min_relative_cover * typical_cover_)) return kLowFit;
  return "";
}

double Localizer::relative_fit(bool search) const {
  return (search ? options_.search_min_relative_fit : options_.min_relative_fit) * typical_fit_;
}

double Localizer::search_fit() const { return std::max(options_.search_min_fit, relative_fit(true)); }

void use_planar_limits(LocalizerOptions& o) {
  o.min_nvtl = kPlanarMinNvtl;
  o.max_sigma_ratio = kPlanarMaxSigmaRatio;
  o.min_fit = o.search_min_fit = o.min_sharpness = o.min_contrast = o.search_min_relative_sharpness = 0;
  o.max_weak_share = 0;
}

bool search_convinces(const ScanMatcher& matcher, std::span<const Eigen::Vector3f> points, NdtResult r,
                      const LocalizerOptions& options) {
  if (!match_refusal(r, options, true).empty()) return false;
  if (options.min_contrast > 0) matcher.rate_contrast(points, r);
  return match_refusal(r, options, true).empty();
}

SearchGrid search_grid(const LocalizerOptions& options) { return {options.search_radius, options.search_yaw_deg, 3}; }

void Localizer::place(double stamp, const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& found) {
  if (!has_pose_) return set_initial_pose(stamp, found);
  if (state_ == TrackingState::Tracking) return;
  // Lost, with the velocity of before: it may be anything by now. (A global search is not held to
  // the prediction's gate: it is asked for when the prediction may be anywhere.)
  twist_ = {};
  velocity_span_ = 0;
  move_to(stamp, predicted, found);
}

void Localizer::relocalize(double stamp, const Eigen::Isometry3d& predicted, const NdtResult& found) {
  if (!has_pose_ || state_ == TrackingState::Tracking) return;
  // A search off the matching path is held to the gate of the prediction it started from, as inline.
  // (search_convinces judged it against the options; here against this session's good matches.)
  if (within_gate(found.pose, predicted, uncertainty(stamp)) && against_session(found, Judged::Searched).empty())
    move_to(stamp, predicted, found.pose);
}

void Localizer::accept(double stamp, Localization& out) {
  const Eigen::Isometry3d pose = out.ndt.pose;
  const double dt = stamp - good_stamp_;
  // The velocity of two good poses, however far apart (keyframes come seconds apart, a loss may last:
  // the prediction's uncertainty says how good it is from their span), the earlier a match or where a
  // search placed a lost scan - a car found again is not standing still. Not from a start, which may
  // be a guess metres off; anything implausible is no velocity at all.
  if (state_ != TrackingState::Initializing && dt > 1e-3) {
    twist_ = twist_between(good_pose_, pose, dt);
    velocity_span_ = dt;
    if (twist_.linear.norm() > options_.motion.max_speed) twist_ = {}, velocity_span_ = 0;
  }
  pose_ = good_pose_ = expected_ = pose;
  stamp_ = good_stamp_ = stamp;
  state_ = TrackingState::Tracking;
  search_.reset();
  // The fit this sensor and map give: a moving average over about the last ten good matches.
  typical_fit_ = typical_fit_ > 0 ? 0.9 * typical_fit_ + 0.1 * out.ndt.fit : out.ndt.fit;
  typical_cover_ = typical_cover_ > 0 ? 0.9 * typical_cover_ + 0.1 * coverage(out.ndt) : coverage(out.ndt);
  if (out.ndt.sharpness > 0)  // a scale: averaged in logarithms
    typical_sharpness_ = typical_sharpness_ > 0
                             ? std::exp(0.9 * std::log(typical_sharpness_) + 0.1 * std::log(out.ndt.sharpness))
                             : out.ndt.sharpness;

  out.good = true;
  out.reason = "";
  out.state = state_;
  out.pose = pose;
  out.covariance = reported_covariance(out.ndt);
}

Eigen::Matrix<double, 6, 6> Localizer::reported_covariance(const NdtResult& r) {
  Eigen::Matrix<double, 6, 6> fixed = Eigen::Matrix<double, 6, 6>::Zero();
  const double sp = options_.fixed_position_sigma, sr = options_.fixed_rotation_sigma;
  fixed.diagonal() << sp * sp, sp * sp, sp * sp, sr * sr, sr * sr, sr * sr;
  if (options_.covariance == CovarianceMode::Fixed || !r.covariance_valid) return fixed;
  if (options_.covariance == CovarianceMode::Laplace) return r.covariance;
  Eigen::Matrix<double, 6, 6> c = r.covariance;
  if (options_.covariance == CovarianceMode::Resample && !resampled_.empty()) {
    c = resampled_covariance(r, matcher().optimum_near(resampled_, r.pose));
  } else if (options_.covariance == CovarianceMode::MultiNdt || options_.covariance == CovarianceMode::MultiNdtScore) {
    // Autoware's estimates over the scan as matched, from its starts around the pose found.
    // The 2-D NDT has no score of its own to weigh by: its starts are matched.
    const ScanMatcher m = matcher();
    const bool by_score = options_.covariance == CovarianceMode::MultiNdtScore && !m.planar_map();
    const std::array<Eigen::Vector2d, 6> starts = multi_ndt_starts(r);
    std::array<Eigen::Vector2d, 7> found;
    std::array<double, 6> scores{};
    for (std::size_t i = 0; i < starts.size(); ++i) {
      Eigen::Isometry3d start = r.pose;
      start.translation().head<2>() = starts[i];
      if (by_score)
        scores[i] = m.score_at(filtered_, start);
      else
        found[i] = m.align(filtered_, start).pose.translation().head<2>();
    }
    found[6] = r.pose.translation().head<2>();
    const double here = r.transform_probability * static_cast<double>(r.source_points);
    c = with_horizontal(r.covariance, by_score ? score_weighted_spread(found[6], starts, scores, here,
                                                                        options_.multi_ndt_temperature)
                                               : spread_of(found));
  }
  // A deskewed scan is off by what the motion it was deskewed with is: all of its points together,
  // by the velocity's sigma times their age, on average.
  const double dp = deskew_rate_sigma_.position * mean_age_, dz = deskew_rate_sigma_.vertical * mean_age_;
  const double dy = deskew_rate_sigma_.yaw * mean_age_;
  c.diagonal() += (Eigen::Matrix<double, 6, 1>() << dp * dp, dp * dp, dz * dz, 0, 0, dy * dy).finished();
  return c;
}

bool Localizer::take(double stamp, const NdtResult& found, Localization& out) {
  if (!has_pose_ || out.good || stamp != stamp_ || out.stamp != stamp) return false;
  // Only while the prediction still says where to look, and judged as the localizer judges its own
  // search's matches.
  if (!(out.uncertainty.position <= options_.max_extrapolation_sigma)) return false;
  NdtResult match = found;
  std::string_view why;
  if (!believable(match, out, Judged::Searched, why)) return false;
  out.ndt = std::move(match);
  accept(stamp, out);
  return true;
}

void Localizer::move_to(double stamp, const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& found) {
  // The estimate since `stamp` is the prediction then, carried on by the motion since: moved by
  // the correction the match found, in the map frame.
  pose_ = expected_ = orthonormal(found * predicted.inverse() * expected_);
  good_pose_ = found;
  good_stamp_ = stamp;
  search_.reset();
}

bool Localizer::match_at_prediction(std::span<const Eigen::Vector3f> points, Judged judged, Localization& out,
                                    std::string_view& why) const {
  const ScanMatcher m = matcher();
  // The finest level first: near the pose, with a scan deskewed a little wrong, the coarse levels'
  // pull is the worse. If that fails, coarse to fine from the finest level whose basin holds the
  // prediction's uncertainty (keyframes seconds apart), then from the coarsest.
  out.ndt = m.align(points, out.prediction);
  if (believable(out.ndt, out, judged, why)) return true;
  if (m.levels() < 2) return false;
  const std::size_t first = std::min(m.first_level_for(reach(out.uncertainty)), m.levels() - 2);
  NdtResult wide = m.align_coarse_to_fine(points, out.prediction, first);
  ++out.starts;
  std::string_view wide_why;
  if (!believable(wide, out, judged, wide_why) && first > 0) {
    wide.iterations += out.ndt.iterations;
    out.ndt = std::move(wide);
    wide = m.align_coarse_to_fine(points, out.prediction);
    ++out.starts;
  }
  if (!believable(wide, out, judged, wide_why)) return false;
  wide.iterations += out.ndt.iterations;
  out.ndt = std::move(wide);
  why = "";
  return true;
}

bool Localizer::match_where_held(std::span<const Eigen::Vector3f> points, Judged judged, Localization& out,
                                 std::string_view& why) const {
  const ScanMatcher m = matcher();
  const Eigen::Isometry3d hold = held(out.stamp);
  if (!((hold.translation() - out.prediction.translation()).norm() > m.level_size(m.levels() - 1))) return false;
  Localization from_held = out;
  from_held.prediction = hold;
  std::string_view held_why;
  if (!match_at_prediction(points, judged, from_held, held_why)) return false;
  from_held.ndt.iterations += out.ndt.iterations;
  out.ndt = std::move(from_held.ndt);
  out.starts += from_held.starts + 1;
  why = "";
  return true;
}

bool Localizer::refine(std::span<const Eigen::Vector3f> raw, std::span<const float> dt, const Twist& used, double stamp,
                       Judged judged, Localization& out) {
  const double span = stamp - good_stamp_;
  if (!options_.deskew || dt.empty() || !(span > 1e-3 && span < 1.0)) return false;
  // Did the motion change? Then the scan was deskewed with the wrong one: again, corrected.
  const Twist corrected = twist_between(good_pose_, out.ndt.pose, span);
  if ((corrected.angular - used.angular).norm() <= options_.refine_angular &&
      (corrected.linear - used.linear).norm() <= options_.refine_linear)
    return false;
  std::swap(first_pass_, filtered_);  // buffers swapped, not reallocated
  std::swap(first_pass_resampled_, resampled_);
  prepare(raw, dt, corrected);
  NdtResult again = matcher().align(filtered_, out.ndt.pose);
  std::string_view why;
  if (!believable(again, out, judged, why)) {
    std::swap(first_pass_, filtered_);  // matched_points() stays the scan the pose belongs to
    std::swap(first_pass_resampled_, resampled_);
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
  deskew_rate_sigma_ = motion_rate_sigma(options_.motion, motion_source(measured.has_value()), velocity_span_,
                                         measured ? measured->linear.norm() : 0.0);
  const std::span<const Eigen::Vector3f> points = filtered_;
  Localization out;
  out.stamp = stamp;
  out.prediction = !has_pose_ ? Eigen::Isometry3d::Identity()
                   : measured ? expected_ * integrate(*measured, stamp - stamp_)
                              : predict(stamp);
  out.uncertainty = uncertainty(stamp, measured);
  scan_interval_sigma_ = uncertainty_over(stamp - stamp_, measured).position;
  std::string_view why;
  bool good = false;
  if (!has_pose_) {
    why = "no initial pose";
  } else if (matcher().empty()) {
    why = "no map";
  } else if (state_ == TrackingState::Tracking) {
    // A prediction less certain than the finest voxels (keyframes seconds apart, a turn or a stop it
    // did not see coming) does not pin a match down: the match must pin itself, as a search's must.
    const ScanMatcher m = matcher();
    const Judged judged = reach(out.uncertainty) > m.level_size(m.levels() - 1) ? Judged::Loose : Judged::Tracked;
    good = match_at_prediction(points, judged, out, why) || (!measured && match_where_held(points, judged, out, why));
    // A match that only scored low may be a scan deskewed with the wrong motion (the first scan of a
    // turn, deskewed as if straight on): it gets the second pass too, and must pass every check then.
    if ((good || why == kLowFit) && !measured && refine(raw, dt, motion, stamp, judged, out)) good = true, why = "";
  } else {
    // Initializing or lost: the prediction first, then (inline, or asked of the caller) a search;
    // each match judged as a search's (lost, also held to the prediction's gate, which widens as the
    // loss lasts).
    good = match_at_prediction(points, Judged::Searched, out, why) ||
           (!measured && match_where_held(points, Judged::Searched, out, why));
    if (!good && !options_.background_search) {
      // Then a multi-start search around it, wider after a while, within this scan's budget.
      const SearchOutcome found = search_.run(matcher(), points, out.prediction, options_.search_iterations, false,
                                              [&](const NdtResult& m) {
                                                NdtResult rated = m;
                                                std::string_view refused;
                                                return believable(rated, out, Judged::Searched, refused);
                                              });
      out.starts += found.starts;
      if (found.usable && (!usable(out.ndt) || found.best.nvtl > out.ndt.nvtl)) {
        out.ndt = found.best;
        good = believable(out.ndt, out, Judged::Searched, why);
      }
    }
    // Lost in a turn the constant-velocity model did not see coming, every scan is deskewed wrongly:
    // the best start, deskewed with the motion it implies since the last good pose, may convince.
    if (!good && why == kLowFit && !measured && refine(raw, dt, motion, stamp, Judged::Searched, out)) good = true, why = "";
    out.search_wanted = !good && options_.background_search;
  }
  out.good = good;
  out.reason = why;
  if (good) {
    accept(stamp, out);
  } else {
    // Report the prediction, never the failed match, with an uncertainty that grows; carried on by
    // constant velocity only as far as its uncertainty allows, where the next scan is still matched
    // from the motion model's own guess.
    if (has_pose_) {
      pose_ = orthonormal(measured ? out.prediction : held(stamp));
      expected_ = orthonormal(out.prediction);
      stamp_ = stamp;
    }
    if (state_ == TrackingState::Tracking) state_ = TrackingState::Lost;
    out.pose = pose_;
    // The prediction's own uncertainty (capped: a pose lost for hours is "anywhere", not infinite).
    const double sp = std::min(out.uncertainty.position, 1e4), sz = std::min(out.uncertainty.vertical, 1e4);
    const double sy = std::min(out.uncertainty.yaw, M_PI);
    out.covariance.setZero();
    out.covariance.diagonal() << sp * sp, sp * sp, sz * sz, sy * sy, sy * sy, sy * sy;
  }
  out.state = state_;
  return out;
}

}  // namespace ndtloc
