// 2-D NDT registration (Biber and Straßer 2003): a planar scan matched to an NdtMap2d by Newton's method
// on p = (tx, ty, φ), maximising the sum over the scan's points of their cells' scores at the points
// transformed by x' = R(φ) x + t.
//
// The score of a point in a cell (q, Σ) is Magnusson's Gaussian-plus-uniform mixture (2009, eq. 6.9)
// in the plane, with d = x' − q and b = Σ⁻¹d:
//   s = −d1 exp(−d2/2 · dᵀb)
// which is Biber and Straßer's exp(−dᵀΣ⁻¹d / 2) for d1 = −1, d2 = 1, and with the mixture's constants
// (ndt_constants(cell, outlier_ratio, 2)) is robust to points that fit no cell, as the 3-D engine is.
// The point Jacobian is J = [e_x, e_y, ∂x'/∂φ] with ∂x'/∂φ = (−x sin φ − y cos φ, x cos φ − y sin φ),
// and the only second derivative ∂²x'/∂φ² = (−x cos φ + y sin φ, −x sin φ − y cos φ).
//
// The iteration, its stop reasons and guards, the NVTL-like score and the Laplace covariance over
// (x, y, yaw) are the 3-D engine's (newton_ascent: NdtOptions' step_size, trans_epsilon,
// max_iterations, line_search, outlier_ratio, oscillation_limit, min_overlap_*, max_correction and
// threads apply; search, planar and simd do not). The sum runs over fixed blocks of points combined in
// a fixed tree: bit-identical for any thread count. Nothing is allocated per evaluation.
#pragma once

#include <memory>
#include <span>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "ndtloc/core/ndt_map_2d.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/ndt_score.hpp"
#include "ndtloc/core/pose.hpp"

namespace ndtloc {

// Score, gradient and Hessian at the pose vector p = (x, y, z, roll, pitch, yaw), of which only x, y
// and yaw are read; the other rows and columns are zero. Run it inside a task_arena to bound the threads.
NdtEvaluation evaluate_ndt_2d(const NdtMap2d& map, std::span<const Eigen::Vector2f> source, const Vector6d& p,
                              const NdtConstants& constants, NdtTerms terms);
// The same for 3-D points (base_link points of a planar scan): their x and y, z left out.
NdtEvaluation evaluate_ndt_2d(const NdtMap2d& map, std::span<const Eigen::Vector3f> source, const Vector6d& p,
                              const NdtConstants& constants, NdtTerms terms);

class NdtRegistration2d {
 public:
  explicit NdtRegistration2d(NdtOptions options = {});
  ~NdtRegistration2d();
  NdtRegistration2d(NdtRegistration2d&&) noexcept;
  NdtRegistration2d& operator=(NdtRegistration2d&&) noexcept;

  const NdtOptions& options() const { return options_; }

  // Matches `source` (points in the plane of the guess's frame) from `guess`: x, y and yaw move; z,
  // roll and pitch are held. Never throws for bad input (an empty source or map, a guess that is not
  // finite, a source off the map): a not-converged result with the reason, and the guess as pose.
  // `step_scale` multiplies step_size and trans_epsilon (a coarse level moves in longer steps).
  NdtResult align(const NdtMap2d& map, std::span<const Eigen::Vector2f> source, const Eigen::Isometry3d& guess,
                  double step_scale = 1.0) const;
  // 3-D points (a planar scan in base_link, at the scanner's height): their x and y.
  NdtResult align(const NdtMap2d& map, std::span<const Eigen::Vector3f> source, const Eigen::Isometry3d& guess,
                  double step_scale = 1.0) const;

 private:
  template <class Point>
  NdtResult run(const NdtMap2d& map, std::span<const Point> source, const Eigen::Isometry3d& guess, double step_scale) const;
  struct Arena;
  NdtOptions options_;
  std::unique_ptr<Arena> arena_;
};

// Coarse to fine over the levels, as align_coarse_to_fine does for the 3-D pyramid.
NdtResult align_coarse_to_fine(const NdtRegistration2d& ndt, const NdtPyramid2d& maps,
                               std::span<const Eigen::Vector2f> source, const Eigen::Isometry3d& guess,
                               std::size_t first_level = 0);
NdtResult align_coarse_to_fine(const NdtRegistration2d& ndt, const NdtPyramid2d& maps,
                               std::span<const Eigen::Vector3f> source, const Eigen::Isometry3d& guess,
                               std::size_t first_level = 0);

}  // namespace ndtloc
