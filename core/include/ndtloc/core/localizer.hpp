// Scan-to-map localization over time: a prediction (constant velocity, or measured odometry) that
// knows its uncertainty, the NDT match at it, and the checks that keep a wrong pose from being
// reported as good - statistics that mean the same on every sensor (match_quality.hpp) and a jump
// gate from the prediction's uncertainty (prediction_uncertainty.hpp). States:
//   Initializing - no good match yet since the initial pose (or a re-initialisation);
//   Tracking     - the last match passed every check;
//   Lost         - a match failed: the pose is the prediction, with its own growing covariance, and
//                  the next scans re-localize with a multi-start search around it
//                  (RelocalizationSearch): inline, or - with background_search - off the matching
//                  path by the caller, each scan then matching at the prediction only.
// With a map of several resolutions (NdtPyramid), every scan is matched at the finest level first; a
// match that fails there is tried again coarse to fine from the same prediction, from the level its
// uncertainty calls for, and every start of a search goes coarse to fine: the coarsest level's basin
// with the finest level's accuracy.
// Each scan is deskewed with the predicted motion, downsampled and matched; when the match shows
// that the motion changed (a turn begins or ends), the scan is deskewed again with the corrected
// motion and matched once more - a constant-velocity deskew that lags a turn's onset otherwise
// distorts the scan by degrees and the error feeds back into the next prediction.
// With a planar map (set_map_2d) the matches are the 2-D NDT's, for a single-plane scanner: the same
// states, checks and search.
// Knows nothing of sensors, files or DDS: scans come in as base_link points with their times.
#pragma once

#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/deskew.hpp"
#include "ndtloc/core/match_covariance.hpp"
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/prediction_uncertainty.hpp"
#include "ndtloc/core/relocalization_search.hpp"
#include "ndtloc/core/scan_matcher.hpp"
#include "ndtloc/core/voxel_grid.hpp"

namespace ndtloc {

enum class TrackingState : std::uint8_t { Initializing, Tracking, Lost };
std::string_view to_string(TrackingState state);  // "initializing", "tracking", "lost"

// The 2-D NDT keeps limits of its own, set where a planar map is used (they override min_fit and
// min_sharpness): min_nvtl - its NVTL is at most -d1 of the plane's constants (1.11 at 0.5 m cells and
// outlier ratio 0.55), 0.83-1.0 on a simulated indoor drive tracked within 5 cm, 0.72-0.82 for matches
// that lagged a turn 0.1-0.2 m; and max_sigma_ratio - a 2-D cell's distribution is itself elongated
// along its wall (sqrt(1 / 0.05) = 4.5 at the 2-D map's eigenvalue ratio), so a plain corridor reads
// 4.8 where an indoor drive's matches read at most 2.7 (in its doors).
inline constexpr double kPlanarMinNvtl = 0.7;
inline constexpr double kPlanarMaxSigmaRatio = 3.5;

struct LocalizerOptions {
  NdtOptions ndt;
  VoxelGridOptions filter;                // downsampling of each (deskewed) scan; no range crop here;
                                          // a leaf of 0: the scans come downsampled, matched as they are
  bool deskew = true;
  double refine_angular = 0.03;           // rad/s: a corrected twist this far off the predicted one ...
  double refine_linear = 0.3;             // m/s: ... or this: deskew and match again
  // What a match must show to be believed, on scales that mean the same on every sensor, map density
  // and voxel size (match_quality.hpp; README, "What the localizer's decisions mean"):
  //  - fit, its NVTL against the NVTL of the map's own points. Right matches of real scans fit
  //    0.4-1.2, simulated ones ~1.15; matches in the wrong place 0.2-0.66.
  double min_fit = 0.4;
  //  - a search's match has no prediction to check it against: it must fit better.
  double search_min_fit = 0.7;
  //  - and a match must fit at least this share of what this session's good matches fit (a moving
  //    average): the acceptance calibrates itself to the sensor and the map. A handheld Livox's right
  //    matches fit ~1.0 and those caught 5-12 degrees off in a fast turn 0.45-0.55; Riverside02's
  //    right ones ~0.8, down to 0.40 where the map is sparse.
  double min_relative_fit = 0.6;
  //    A search's match this share: right matches vary by a quarter along a sequence (keyframes that
  //    are in the map fit higher than those between them), so a higher bar set by a few that fit
  //    well refuses every right match after them.
  double search_min_relative_fit = 0.75;

  //  - sharpness, the share of the score a one-voxel move along the weakest horizontal axis costs: a
  //    scan that does not pin the pose down (a corridor, the view hidden by trucks) lets NDT slide along
  //    that axis while its NVTL stays high. Clear views of real streets and buildings 1.0-9.
  double min_sharpness = 0.8;
  //    A search's match must also be at least this share as sharp as this session's good matches (a
  //    moving geometric average): after a 10 s gap a match 0.26 m off fit 0.81 of the session's, as
  //    right ones may, but pinned the pose 0.08 as firmly (right matches: 0.26 and above).
  double search_min_relative_sharpness = 0.25;
  //    And find a voxel under at least this share as many of its points as this session's good
  //    matches do (a moving average): NVTL and fit average over the points that found one, so a
  //    pose where a few of them lie well fits as a right one does. Disk searches' matches 20-100 m
  //    off on a simulated 70-degree view covered 0.15-0.2 of the session's; right ones after losses
  //    on the real sequences 0.5 and more.
  double search_min_relative_cover = 0.3;
  //  - the weakest direction: the match's Laplace standard deviation along its weakest horizontal
  //    axis must be at most this share of what the motion model predicts over one scan interval.
  //    Where the prediction carries the pose across a scan about as well, the match's weakest
  //    direction adds nothing but what the unmapped objects in its view make of it: with trucks
  //    beside the car hiding ~60 % of its view, matches that slid 0.3-0.6 m had 10-14 mm against
  //    3.6 cm predicted over 0.1 s with odometry (right ones 5-9 mm); a handheld Livox's keyframes
  //    0.2-0.9 s apart are predicted to 8 cm and more, and its right matches' 5-18 mm pass.
  double max_weak_share = 0.25;
  //  - contrast, 1 - the score one voxel away along that axis over the match's (ScanMatcher::
  //    rate_contrast): the same scan must fit clearly worse next door, or the pose is not pinned.
  double min_contrast = 0.05;
  //  - a tracked match may move off the prediction by this many of the prediction's standard deviations
  //    (prediction_uncertainty.hpp), in position and in heading.
  double jump_gate = 4.0;
  MotionNoise motion;                     // how the prediction's uncertainty grows
  // Lost: the estimate extrapolates until its position is this uncertain (metres), then holds still.
  double max_extrapolation_sigma = 10.0;
  // Absolute limits (0: not checked): NVTL (a search's must beat it by relocalize_margin), the (x, y)
  // Laplace ellipse's axis ratio and its long axis (metres), and the jump off the prediction (metres,
  // degrees).
  double min_nvtl = 0;
  double relocalize_margin = 0.15;
  double max_sigma_ratio = 0;
  double max_sigma = 0;
  double max_jump = 0;
  double max_jump_deg = 0;
  // Re-localization: a grid of starts around the guess (x, y in its frame; yaw), best NVTL wins.
  // Once every start of the grid has been tried, it widens (x, y to 2 r and 3 r; yaw to +-2 a, +-3 a).
  double search_radius = 2.0;             // metres: starts at -r, 0, +r in x and y
  double search_yaw_deg = 10.0;           // starts at -a, 0, +a
  // Newton iterations after which a scan begins no further start of the search (0: no limit; a
  // begun start runs to its end). The search goes on with the next scan where it stopped, around
  // that scan's prediction, so a lost scan costs a few alignments, not 27 or more.
  int search_iterations = 40;
  // Run no search beyond the prediction here: the Localization asks for one (search_wanted) and the
  // caller runs it off the matching path and hands back what it finds (relocalize).
  bool background_search = false;
  // The covariance a good match is reported with (match_covariance.hpp): the Laplace approximation
  // widened by a second match on the scan resampled on a shifted grid (with a leaf; the Laplace one
  // alone when the scans come downsampled), the Laplace approximation, fixed standard deviations
  // (position, metres; rotation, radians), or Autoware's multi-NDT estimates (the horizontal block
  // from matches started at offsets, or from the offsets' scores with multi_ndt_temperature).
  CovarianceMode covariance = CovarianceMode::Resample;
  double fixed_position_sigma = 0.15;
  double fixed_rotation_sigma = 0.025;
  double multi_ndt_temperature = 0.1;  // of the score relative to the match's
};

// Sets the 2-D NDT's own limits (kPlanarMinNvtl, kPlanarMaxSigmaRatio) in place of min_fit,
// min_sharpness, contrast and the weakest direction's share, which are calibrated on the 3-D score.
void use_planar_limits(LocalizerOptions& options);

struct Localization {
  double stamp = 0;
  TrackingState state = TrackingState::Initializing;
  bool good = false;                      // this scan's match passed every check
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();        // base_link in the map
  Eigen::Matrix<double, 6, 6> covariance = Eigen::Matrix<double, 6, 6>::Identity();
  Eigen::Isometry3d prediction = Eigen::Isometry3d::Identity();  // where the match started
  NdtResult ndt;                          // the match (the best start's when re-localizing)
  int starts = 1;                         // alignments run for this scan
  bool refined = false;                   // deskewed and matched a second time
  bool search_wanted = false;             // background_search: not good, a search should run
  std::string_view reason;                // why not good ("", "no map", "low fit", "jump", ...)
  PredictionSigma uncertainty;            // of the prediction (and of the pose when not good)
};

// The match's horizontal uncertainty ellipse from its Laplace covariance's (x, y) block: the
// standard deviations along its longest and shortest axes (infinity when it is not valid).
struct HorizontalSigma {
  double longest = 0, shortest = 0;
  double ratio() const { return shortest > 0 ? longest / shortest : std::numeric_limits<double>::infinity(); }
};
HorizontalSigma horizontal_sigma(const NdtResult& r);

// Whether a search's match is believed: usable, not degenerate, and fitting search_min_fit (tracking
// checks the jump off the prediction; a search has none to check, so it must fit better).
// `r` is rated (its contrast, by `matcher` over the scan's `points`) when it passes every other check.
bool search_convinces(const ScanMatcher& matcher, std::span<const Eigen::Vector3f> points, NdtResult r,
                      const LocalizerOptions& options);
// Why a match is not believed ("" when it is), checking all but the jump off a prediction; `search`:
// judged as a search's match.
// r.contrast is checked when it has been rated (not NaN).
std::string_view match_refusal(const NdtResult& r, const LocalizerOptions& options, bool search);
// The search's grid from the options (search_radius, search_yaw_deg; three rings), for every search.
SearchGrid search_grid(const LocalizerOptions& options);

class Localizer {
 public:
  explicit Localizer(LocalizerOptions options = {});

  const LocalizerOptions& options() const { return options_; }
  void set_map(NdtMap map) { set_maps(NdtPyramid::of(std::move(map))); }
  // Levels coarsest first; the finest tracks.
  void set_maps(NdtPyramid maps) {
    maps_ = std::make_shared<const NdtPyramid>(std::move(maps));
    map_2d_.reset();
  }
  // A planar map (levels coarsest first, as set_maps): scans are matched with the 2-D NDT (x, y and
  // yaw from their points' x and y) in place of the 3-D maps, with the same checks and search.
  void set_maps_2d(NdtPyramid2d maps) {
    map_2d_ = std::make_shared<const NdtPyramid2d>(std::move(maps));
    maps_ = std::make_shared<const NdtPyramid>();
  }
  void set_map_2d(NdtMap2d map) { set_maps_2d(NdtPyramid2d::of(std::move(map))); }
  const NdtPyramid2d* maps_2d() const { return map_2d_.get(); }
  // What scans are matched with now: the 2-D map when one is set, else the 3-D levels.
  ScanMatcher matcher() const { return map_2d_ ? ScanMatcher(ndt_2d_, *map_2d_) : ScanMatcher(ndt_, *maps_); }
  const NdtMap& map() const { return maps_->levels.empty() ? kNoMap : maps_->finest(); }
  const NdtPyramid& maps() const { return *maps_; }
  // The maps shared, for a search running beside the matcher (a later set_map leaves them intact).
  std::shared_ptr<const NdtPyramid> shared_maps() const { return maps_; }
  // A pose to start from (configuration, /initialpose, a GNSS fix): the state goes to Initializing.
  void set_initial_pose(double stamp, const Eigen::Isometry3d& pose);
  // No pose any more (the clock went back: what it knew is of another time): initialized() is
  // false until the next set_initial_pose or place.
  void forget();
  bool initialized() const { return has_pose_; }
  const Eigen::Isometry3d& pose() const { return pose_; }  // the last reported (or the initial pose)
  double stamp() const { return stamp_; }  // of the last pose reported
  TrackingState state() const { return state_; }
  // What a search's match must fit now: search_min_fit, or search_min_relative_fit of what this
  // session's good matches fit, whichever is higher.
  double search_fit() const;

  // Where base_link will be at `stamp`, and the body twist to deskew a scan with (zero until two
  // good matches), from the last good poses at constant velocity: where a scan is matched from.
  Eigen::Isometry3d predict(double stamp) const;
  // How uncertain a prediction for `stamp` is, from the last good match and the motion model.
  // `measured`: the odometry's twist, when it predicts.
  PredictionSigma uncertainty(double stamp, const std::optional<Twist>& measured = std::nullopt) const;
  Twist twist() const { return twist_; }

  // Matches one scan: base_link points measured at `stamp` + dt[i] (dt <= 0; empty: no deskew).
  // `measured`: the body twist since the last scan from odometry, when there is one: it predicts
  // and deskews in place of the constant-velocity model.
  Localization process(double stamp, std::span<const Eigen::Vector3f> points, std::span<const float> dt = {},
                       const std::optional<Twist>& measured = std::nullopt);
  // The scan as last matched: deskewed and downsampled, in base_link.
  const std::vector<Eigen::Vector3f>& matched_points() const { return filtered_; }

  // A search's match for the scan at `stamp`, which was predicted at `predicted`, found off the
  // matching path (and convincing by search_convinces): the estimate moves by the correction it
  // implies, and the next scan is matched from there. Ignored once tracking again.
  void relocalize(double stamp, const Eigen::Isometry3d& predicted, const NdtResult& found);
  // A pose found by a global search for the scan at `stamp`: without a pose, it becomes the initial
  // pose; lost, the estimate moves to it (as relocalize does with the prediction reported for that
  // scan, `predicted`). Either way the next scan must match before the state is tracking.
  void place(double stamp, const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& found);
  // A search's match for the scan just processed at `stamp` (`out`, not good), found around that
  // scan's own prediction and convincing by search_convinces: the scan becomes good with it, as if
  // the localizer's own search had found it. False (nothing changed) when the scan was good, or is
  // not the last one processed.
  bool take(double stamp, const NdtResult& found, Localization& out);

 private:
  // What a match must show by itself:
  //  Tracked  - the prediction pins it within a voxel: the tracking bars;
  //  Loose    - a prediction less certain than that still bounds it (the jump gate), but does not
  //             pin it: the tracking bars on fit, a search's on what pins the pose (relative
  //             sharpness, contrast). A fit does not tell a scan seen turning from one slid along a
  //             street; how firmly it holds does;
  //  Searched - a search's start, or a lost prediction: a search's bars throughout.
  enum class Judged : std::uint8_t { Tracked, Loose, Searched };
  // Passes match_refusal (with a search's fit bar when Searched), what this session's good matches
  // ask, and, but for a start, the jump gate.
  bool believable(NdtResult& r, const Localization& at, Judged judged, std::string_view& why) const;
  // Within jump_gate sigmas of the prediction (always, before a first good match).
  bool within_gate(const Eigen::Isometry3d& pose, const Localization& at) const;
  bool within_gate(const Eigen::Isometry3d& pose, const Eigen::Isometry3d& prediction, const PredictionSigma& u) const;
  // A good match at `stamp`: the estimate, its velocity and the state follow; out reports it.
  void accept(double stamp, Localization& out);
  // The covariance a good match `r` of the scan as matched is reported with (options_.covariance).
  Eigen::Matrix<double, 6, 6> reported_covariance(const NdtResult& r);
  // The estimate since `stamp` moved by the correction `found` makes to `predicted`.
  void move_to(double stamp, const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& found);
  // The motion model's uncertainty `elapsed` seconds on from a pose it knows to a match's.
  PredictionSigma uncertainty_over(double elapsed, const std::optional<Twist>& measured) const;
  // Seconds the pose may be carried on by the motion model from stamp_ to `stamp`.
  double extrapolated(double stamp) const;
  // The pose reported for `stamp` while no match says better: the prediction, carried no further
  // than its uncertainty allows (max_extrapolation_sigma) - never a pose a kilometre off the map.
  Eigen::Isometry3d held(double stamp) const;
  // What a match must fit against this session's good matches (0 before the first).
  double relative_fit(bool search) const;
  // What this session's good matches ask of a match on top of the options' bars (relative fit, a
  // search's when Searched; relative sharpness unless Tracked): "" or why not.
  std::string_view against_session(const NdtResult& r, Judged judged) const;

  void prepare(std::span<const Eigen::Vector3f> points, std::span<const float> dt, const Twist& twist);
  // The match at out.prediction: the finest level, then coarse to fine if that fails; true if believed.
  bool match_at_prediction(std::span<const Eigen::Vector3f> points, Judged judged, Localization& out,
                           std::string_view& why) const;
  // Beyond the time constant velocity knows anything of (a car stopped at a light between keyframes
  // 21 s apart runs on 40 m in its prediction), the vehicle may as well be where the estimate holds
  // still: matched from there too, when that is elsewhere. True (out updated) if believed.
  bool match_where_held(std::span<const Eigen::Vector3f> points, Judged judged, Localization& out,
                        std::string_view& why) const;
  MotionSource motion_source(bool measured) const;
  // How far the scan's points may lie from where the prediction puts them, on average: its position's
  // uncertainty and its heading's at the scan's mean range.
  double reach(const PredictionSigma& u) const;
  // Deskews the scan again with the motion from the last good pose to out.ndt's and matches once
  // more from there, when that motion differs from `used`; true (and out updated) if it convinced.
  bool refine(std::span<const Eigen::Vector3f> raw, std::span<const float> dt, const Twist& used, double stamp,
              Judged judged, Localization& out);

  LocalizerOptions options_;
  NdtRegistration ndt_;
  NdtRegistration2d ndt_2d_;
  VoxelGrid voxel_grid_;
  std::vector<Eigen::Vector3f> deskewed_, filtered_, first_pass_;
  VoxelGrid shifted_grid_;  // the filter's grid shifted by half a leaf (CovarianceMode::Resample)
  std::vector<Eigen::Vector3f> resampled_, first_pass_resampled_;
  double mean_age_ = 0;                 // seconds: the deskewed points' mean |time from the stamp| (0: not deskewed)
  PredictionSigma deskew_rate_sigma_;   // of the motion the scan was deskewed with
  static inline const NdtMap kNoMap{};
  std::shared_ptr<const NdtPyramid> maps_ = std::make_shared<const NdtPyramid>();
  std::shared_ptr<const NdtPyramid2d> map_2d_;
  TrackingState state_ = TrackingState::Initializing;
  bool has_pose_ = false;
  double stamp_ = 0;                       // of pose_
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();  // last reported
  Eigen::Isometry3d expected_ = Eigen::Isometry3d::Identity();  // the prediction at stamp_; pose_ is it, held
  double good_stamp_ = 0;                  // of the last good match
  Eigen::Isometry3d good_pose_ = Eigen::Isometry3d::Identity();
  Twist twist_;
  double velocity_span_ = 0;               // seconds between the matches twist_ came from (0: none)
  double mean_range_ = 0;                  // of the scan's points from base_link, horizontally
  double typical_fit_ = 0;                 // moving average of the good matches' fit (0: none yet)
  double typical_sharpness_ = 0;           // ... and geometric moving average of their sharpness
  double typical_cover_ = 0;               // ... and moving average of their share of points matched
  double scan_interval_sigma_ = 0;         // m: the motion model's over this scan's interval
  RelocalizationSearch search_;           // the inline search, carried over from scan to scan
};

}  // namespace ndtloc
