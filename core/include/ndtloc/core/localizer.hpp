// Scan-to-map localization over time: a constant-velocity prediction, the NDT match at it, and the
// checks that keep a wrong pose from being reported as good (Autoware's ndt_scan_matcher does the
// same with its transform-probability / NVTL thresholds). States:
//   Initializing - no good match yet since the initial pose (or a re-initialisation);
//   Tracking     - the last match passed every check;
//   Lost         - a match failed: the pose is the prediction, its covariance grows, and the next
//                  scans re-localize with a multi-start search around it (RelocalizationSearch):
//                  inline, or - with background_search - off the matching path by the caller, each
//                  scan then matching at the prediction only.
// With a map of several resolutions (NdtPyramid), every scan is matched at the finest level first; a
// match that fails there is tried again coarse to fine from the same prediction, and every start of a
// search goes coarse to fine: the coarsest level's basin with the finest level's accuracy.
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
#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/relocalization_search.hpp"
#include "ndtloc/core/scan_matcher.hpp"
#include "ndtloc/core/voxel_grid.hpp"

namespace ndtloc {

enum class TrackingState : std::uint8_t { Initializing, Tracking, Lost };
std::string_view to_string(TrackingState state);  // "initializing", "tracking", "lost"

// min_nvtl for the 2-D NDT: its NVTL is at most -d1 of the plane's constants (1.11 at 0.5 m cells and
// outlier ratio 0.55), 0.83-1.0 on a simulated indoor drive tracked within 5 cm; the matches that
// lagged a turn 0.1-0.2 m scored 0.72-0.82.
inline constexpr double kPlanarMinNvtl = 0.7;
// max_sigma_ratio for the 2-D NDT: a 2-D cell's distribution is itself elongated along its wall
// (sqrt(1 / 0.05) = 4.5 at the 2-D map's eigenvalue ratio), so a plain corridor reads 4.8 where the
// 3-D map reads 2.8-13; an indoor drive's matches read at most 2.7 (in its doors).
inline constexpr double kPlanarMaxSigmaRatio = 3.5;

struct LocalizerOptions {
  NdtOptions ndt;
  VoxelGridOptions filter;                // downsampling of each (deskewed) scan; no range crop here;
                                          // a leaf of 0: the scans come downsampled, matched as they are
  bool deskew = true;
  double refine_angular = 0.03;           // rad/s: a corrected twist this far off the predicted one ...
  double refine_linear = 0.3;             // m/s: ... or this: deskew and match again
  double min_nvtl = 1.2;                  // a match below this is not believed (1.5 is typical at 1 m voxels)
  double relocalize_margin = 0.15;        // a re-localization must beat min_nvtl by this (hysteresis)
  double max_jump = 1.0;                  // metres a tracked match may move off the prediction
  double max_jump_deg = 5.0;              // ... degrees likewise
  // A scan that does not pin the pose down: its match slides as it pleases along the direction it
  // leaves free (a corridor, a tunnel, half the view behind trucks) and is not believed. The Laplace
  // covariance of NDT is over-confident (metres wrong at 1-3 cm), so it is read as a measure of how
  // well a scan fixes the pose against what a clear view gives, in its (x, y) block: degenerate when
  // it is `max_sigma_ratio` times longer along its weakest direction than across it, or its standard
  // deviation there exceeds `max_sigma` (0: no check). At 1 m voxels, the demo drive: ratio at most
  // 1.94, sigma 1.6 mm median and 4.1 mm at most; a plain 160 m corridor: ratio 2.8-13; a drive with
  // trucks around the car: sigma 10-30 mm on every match more than 0.3 m off, at most 8 mm on every
  // match within 0.04 m.
  double max_sigma_ratio = 2.5;
  double max_sigma = 0.008;               // metres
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
  // Covariance of a reported pose that is not a good match: grows with the time since the last one.
  double lost_sigma = 0.5;                // metres (and 0.1 rad) at once ...
  double lost_sigma_per_s = 1.0;          // ... plus this much a second
  double max_speed = 40;                  // m/s: a prediction faster than this is not believed
};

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
  std::string_view reason;                // why not good ("", "no map", "low nvtl", "jump", ...)
};

// The match's horizontal uncertainty ellipse from its Laplace covariance's (x, y) block: the
// standard deviations along its longest and shortest axes (infinity when it is not valid).
struct HorizontalSigma {
  double longest = 0, shortest = 0;
  double ratio() const { return shortest > 0 ? longest / shortest : std::numeric_limits<double>::infinity(); }
};
HorizontalSigma horizontal_sigma(const NdtResult& r);

// Whether a search's match is believed: usable, not degenerate, and its NVTL above min_nvtl by relocalize_margin
// (tracking checks the jump off the prediction; a search has none to check, so it must score higher).
bool search_convinces(const NdtResult& r, const LocalizerOptions& options);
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

  // Where base_link will be at `stamp`, and the body twist to deskew a scan with (zero until two
  // good matches), from the last good poses at constant velocity.
  Eigen::Isometry3d predict(double stamp) const;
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
  void relocalize(double stamp, const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& found);
  // A pose found by a global search for the scan at `stamp`: without a pose, it becomes the initial
  // pose; lost, the estimate moves to it (as relocalize does with the prediction reported for that
  // scan, `predicted`). Either way the next scan must match before the state is tracking.
  void place(double stamp, const Eigen::Isometry3d& predicted, const Eigen::Isometry3d& found);

 private:
  bool believable(const NdtResult& r, const Eigen::Isometry3d& prediction, bool check_jump, std::string_view& why) const;

  void prepare(std::span<const Eigen::Vector3f> points, std::span<const float> dt, const Twist& twist);
  // The match at out.prediction: the finest level, then coarse to fine if that fails; true if believed.
  bool match_at_prediction(std::span<const Eigen::Vector3f> points, bool check_jump, Localization& out,
                           std::string_view& why) const;
  // Deskews the scan again with the motion from the last good pose to out.ndt's and matches once
  // more from there, when that motion differs from `used`; true (and out updated) if it convinced.
  bool refine(std::span<const Eigen::Vector3f> raw, std::span<const float> dt, const Twist& used, double stamp,
              bool check_jump, Localization& out);

  LocalizerOptions options_;
  NdtRegistration ndt_;
  NdtRegistration2d ndt_2d_;
  VoxelGrid voxel_grid_;
  std::vector<Eigen::Vector3f> deskewed_, filtered_, first_pass_;
  static inline const NdtMap kNoMap{};
  std::shared_ptr<const NdtPyramid> maps_ = std::make_shared<const NdtPyramid>();
  std::shared_ptr<const NdtPyramid2d> map_2d_;
  TrackingState state_ = TrackingState::Initializing;
  bool has_pose_ = false;
  double stamp_ = 0;                       // of pose_
  Eigen::Isometry3d pose_ = Eigen::Isometry3d::Identity();  // last reported
  double good_stamp_ = 0;                  // of the last good match
  Eigen::Isometry3d good_pose_ = Eigen::Isometry3d::Identity();
  Twist twist_;
  RelocalizationSearch search_;           // the inline search, carried over from scan to scan
};

}  // namespace ndtloc
