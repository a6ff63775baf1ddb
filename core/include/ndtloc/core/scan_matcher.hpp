// What a scan is matched with: the 3-D NDT over a pyramid of voxel maps, or the 2-D NDT (Biber and
// Straßer) over a planar map - one view with the same calls and the same NdtResult, so that the
// Localizer's checks and its re-localization search are written once for both. Cheap to copy; it
// owns nothing, and the registration and maps it views must outlive it.
#pragma once

#include <algorithm>
#include <limits>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/ndt_2d.hpp"
#include "ndtloc/core/ndt_map_2d.hpp"
#include "ndtloc/core/ndt_pyramid.hpp"
#include "ndtloc/core/ndt_registration.hpp"

namespace ndtloc {

class ScanMatcher {
 public:
  ScanMatcher(const NdtRegistration& ndt, const NdtPyramid& maps) : ndt_(&ndt), maps_(&maps) {}
  ScanMatcher(const NdtRegistration2d& ndt, const NdtPyramid2d& maps) : ndt2d_(&ndt), map2d_(&maps) {}

  bool planar_map() const { return map2d_ != nullptr; }
  bool empty() const { return map2d_ ? map2d_->empty() : maps_->empty(); }
  // Levels a coarse-to-fine match goes through (a 2-D map has one).
  std::size_t levels() const { return map2d_ ? map2d_->levels.size() : maps_->levels.size(); }

  // At the finest level (base_link points; a 2-D map takes their x and y).
  NdtResult align(std::span<const Eigen::Vector3f> points, const Eigen::Isometry3d& guess) const {
    return map2d_ ? ndt2d_->align(map2d_->finest(), points, guess) : ndt_->align(maps_->finest(), points, guess);
  }
  // Coarse to fine over the levels from `first_level` (align_coarse_to_fine); with one level, align.
  NdtResult align_coarse_to_fine(std::span<const Eigen::Vector3f> points, const Eigen::Isometry3d& guess,
                                 std::size_t first_level = 0) const {
    return map2d_ ? ndtloc::align_coarse_to_fine(*ndt2d_, *map2d_, points, guess, first_level)
                  : ndtloc::align_coarse_to_fine(*ndt_, *maps_, points, guess, first_level);
  }
  // Where the scan's optimum lies near `pose` (at the finest level): one Newton step in 3-D; the 2-D
  // NDT aligns from there.
  Eigen::Isometry3d optimum_near(std::span<const Eigen::Vector3f> points, const Eigen::Isometry3d& pose) const {
    return map2d_ ? ndt2d_->align(map2d_->finest(), points, pose).pose : ndt_->newton_step_from(maps_->finest(), points, pose);
  }
  // The score of `points` at `pose` at the finest level (3-D; the 2-D NDT's: NaN, it scores otherwise).
  double score_at(std::span<const Eigen::Vector3f> points, const Eigen::Isometry3d& pose) const {
    return map2d_ ? std::numeric_limits<double>::quiet_NaN() : ndt_->score_at(maps_->finest(), points, pose);
  }
  // Sets r.contrast (r aligned on `points` at the finest level): the match against the same scan one
  // voxel away along its weakest horizontal axis, either way - 1 minus the better of those two scores
  // over the match's. A scan that fixes the pose loses much of its score a voxel away; along a plain
  // corridor the next voxel fits as well (the score's curvature there is the voxels' own ripple, not
  // the scene's). The 2-D NDT: 1 (its own limits judge it).
  void rate_contrast(std::span<const Eigen::Vector3f> points, NdtResult& r) const {
    r.contrast = 1;
    if (map2d_ || maps_->empty() || points.empty()) return;
    const NdtMap& map = maps_->finest();
    // The match's own score at its pose, as its last evaluation left it (r was aligned on `points`).
    const double here = r.transform_probability * static_cast<double>(r.source_points);
    r.contrast = 0;
    if (!(here > 0)) return;
    double shifted = 0;
    for (const double side : {-1.0, 1.0}) {
      Eigen::Isometry3d at = r.pose;
      at.translation().head<2>() += side * map.resolution() * r.weak_axis;
      shifted = std::max(shifted, ndt_->score_at(map, points, at));
    }
    r.contrast = 1 - shifted / here;
  }
  // Edge of a level's voxels or cells (coarsest is 0).
  double level_size(std::size_t level) const {
    return map2d_ ? map2d_->levels[level].cell_size() : maps_->levels[level].resolution();
  }
  // The level a guess this uncertain (standard deviation of its position, metres) is matched from:
  // the finest whose voxels are twice that, so the right pose lies within the basin of its score;
  // the coarsest when none is.
  std::size_t first_level_for(double sigma) const {
    for (std::size_t k = levels(); k-- > 0;)
      if (level_size(k) >= 2 * sigma) return k;
    return 0;
  }

 private:
  const NdtRegistration* ndt_ = nullptr;
  const NdtPyramid* maps_ = nullptr;
  const NdtRegistration2d* ndt2d_ = nullptr;
  const NdtPyramid2d* map2d_ = nullptr;
};

}  // namespace ndtloc
