// Global localization: where in the map one scan was taken, with no pose to start from. A branch and
// bound over (x, y, yaw) on the ScoreGrid's coarse score (Hess et al. 2016, sec. V-C: a node bounds
// every translation of its window by the max-pooled field; a node that cannot beat the candidates
// held is not opened) yields the best distinct coarse poses; each is refined by coarse-to-fine NDT in
// 6 DoF, and ranked by its NVTL. The best is accepted only when it fits and is as sharp as a search's
// match must be, and the runner-up - the best pose distinct from it - scores clearly lower.
//
// Deterministic for a given input and thread count (any thread count, in fact: roots are opened in
// fixed batches against the bound held at the batch's start); anytime, with a time budget; memory
// bounded by the grid and (yaws x points) offsets. Knows nothing of files, GNSS or DDS: a GNSS disk
// or a clicked pose comes in as an area and a heading.
#pragma once

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/score_grid.hpp"

namespace ndtloc {

struct GlobalSearchPrior {
  // Where base_link is (x, y within `radius` of `center`): a GNSS disk, a region, a clicked pose.
  // None: anywhere in the grid.
  std::optional<Eigen::Vector2d> center;
  double radius = 0;
  std::optional<double> yaw;            // radians: the heading, within +- yaw_tolerance
  double yaw_tolerance = 3.14159265358979323846;
  // Up in the scan's frame, as an accelerometer at rest reads it (the IMU's gravity): the scan is
  // levelled with it. None: the scan's frame is taken as level.
  std::optional<Eigen::Vector3d> up;
};

struct GlobalSearchOptions {
  double max_range = 80;          // metres: farther points do not enter the coarse score
  std::size_t max_points = 400;   // points of the coarse score
  double yaw_step_deg = 0;        // 0: yaw_cells cells of arc at the farthest point used per step (the
  double yaw_cells = 3.0;         //   field's blur forgives that much)
  double min_score = 0.15;        // a coarse pose must explain this share of the band's points
  int candidates = 8;             // distinct coarse poses refined with NDT, at most ...
  double candidate_ratio = 0.8;   // ... of those scoring at least this share of the best coarse score
  double distinct_m = 2.0;        // poses farther apart than this, or turned more than distinct_deg,
  double distinct_deg = 15.0;     //   are different hypotheses
  double min_fit = 0.7;           // what a search's match must fit and how sharp it must be (the
  double min_sharpness = 0.8;     //   Localizer's search_min_fit and min_sharpness; match_quality.hpp)
  // A pose found with no prediction at all must stand out from its neighbours twice as clearly as a
  // tracked match (ScanMatcher::rate_contrast): the demo town in a mirror, turned 90 degrees, fits
  // 0.85 at contrast 0.05-0.06 where the town's right poses stand at 0.13-0.8.
  double min_contrast = 0.1;
  double min_nvtl = 0;            // an absolute NVTL besides, when set
  double max_ambiguity = 0.9;     // runner-up's NVTL / best's at most this
  double budget_ms = 0;           // 0: no limit; else the best so far when it runs out
  int threads = 0;                // of the branch and bound (0: all cores); NDT has its own
};

struct GlobalHypothesis {
  Eigen::Isometry3d pose = Eigen::Isometry3d::Identity();  // base_link in the map, refined
  Eigen::Isometry3d coarse = Eigen::Isometry3d::Identity();  // where the refinement started
  double score = 0;               // coarse: the share of the band explained, 0..1
  NdtResult match;                // the refinement (its nvtl ranks the hypotheses)
};

struct GlobalSearchResult {
  std::vector<GlobalHypothesis> hypotheses;  // distinct, best NVTL first
  bool accepted = false;          // hypotheses[0] passed every check
  std::string reason;             // why not accepted, for a person ("" when accepted)
  // Runner-up's NVTL / best's. 0: no runner-up, i.e. no distinct pose scored candidate_ratio of the
  // best coarse score.
  double ambiguity = 0;
  std::size_t evaluated = 0;      // coarse nodes scored
  std::size_t scan_points = 0;    // of the coarse score
  int yaws = 0;                   // headings searched
  bool complete = true;           // the branch and bound ran to its end (not cut by the budget)
  double time_ms = 0;
};

// `points`: the scan in base_link, downsampled as the Localizer matches it (they are also what the
// refinement aligns). `maps`: the NDT levels for the refinement (finest last); `grid` built from one
// of them (ScoreGrid::build). Never throws for bad input: an empty scan or grid gives no hypothesis
// and the reason.
GlobalSearchResult global_search(const ScoreGrid& grid, const NdtPyramid& maps, const NdtRegistration& ndt,
                                 std::span<const Eigen::Vector3f> points, const GlobalSearchPrior& prior,
                                 const GlobalSearchOptions& options = {});

}  // namespace ndtloc
