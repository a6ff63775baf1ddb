// Multi-resolution NDT: one map at several voxel sizes, matched coarse to fine. A coarse level's
// Gaussians are wide, so its score is smooth over metres and pulls a guess that is metres off
// towards the right pose; each finer level starts where the coarser one ended, and the finest
// gives the accuracy of a single-resolution match (Magnusson 2009, sec. 6.2.2).
#pragma once

#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/point_view.hpp"

namespace ndtloc {

// Resolutions as a pyramid holds them: coarsest first, each once. Throws std::invalid_argument for
// none, or one that is not positive.
std::vector<double> pyramid_levels(std::span<const double> resolutions);

// The levels, coarsest first; the last is the map tracking uses. Copies share the voxels.
struct NdtPyramid {
  std::vector<NdtMap> levels;

  // One NdtMap per resolution (in any order; kept coarsest first, duplicates dropped), each with
  // `options` but its own resolution. Throws std::invalid_argument for no resolution or one that is
  // not positive.
  static NdtPyramid build(PointView points, std::span<const double> resolutions, const NdtMapOptions& options = {});
  // A single level: matching is the plain single-resolution one.
  static NdtPyramid of(NdtMap map);

  bool empty() const { return levels.empty() || levels.back().empty(); }
  const NdtMap& finest() const { return levels.back(); }
  std::vector<double> resolutions() const;
};

// Aligns at each level in turn, from where the coarser one ended, with the step and the convergence
// threshold scaled by the level's resolution over the finest's (a 4 m level moves in steps four times
// those of a 1 m one). A coarse level that does not end usable (too little overlap, diverged) passes
// its start on. The result is the finest level's, with the iterations and the time of all levels.
// Levels before `first_level` (coarsest is 0) are left out.
NdtResult align_coarse_to_fine(const NdtRegistration& ndt, const NdtPyramid& maps,
                               std::span<const Eigen::Vector3f> source, const Eigen::Isometry3d& guess,
                               std::size_t first_level = 0);

}  // namespace ndtloc
