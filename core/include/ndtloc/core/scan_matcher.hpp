// What a scan is matched with: the 3-D NDT over a pyramid of voxel maps, or the 2-D NDT (Biber and
// Straßer) over a planar map - one view with the same calls and the same NdtResult, so that the
// Localizer's checks and its re-localization search are written once for both. Cheap to copy; it
// owns nothing, and the registration and maps it views must outlive it.
#pragma once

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
  // Coarse to fine over the levels (align_coarse_to_fine); with one level, align.
  NdtResult align_coarse_to_fine(std::span<const Eigen::Vector3f> points, const Eigen::Isometry3d& guess) const {
    return map2d_ ? ndtloc::align_coarse_to_fine(*ndt2d_, *map2d_, points, guess)
                  : ndtloc::align_coarse_to_fine(*ndt_, *maps_, points, guess);
  }

 private:
  const NdtRegistration* ndt_ = nullptr;
  const NdtPyramid* maps_ = nullptr;
  const NdtRegistration2d* ndt2d_ = nullptr;
  const NdtPyramid2d* map2d_ = nullptr;
};

}  // namespace ndtloc
