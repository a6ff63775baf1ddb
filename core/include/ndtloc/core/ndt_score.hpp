// The NDT score of a source cloud against an NdtMap at a pose, with its analytic gradient and Hessian
// (Magnusson 2009, eq. 6.8–6.13, Euler XYZ pose of eq. 6.17).
//
// For a transformed point x' and a voxel (μ, Σ), with d = x' − μ and b = Σ⁻¹d:
//   s   = −d1 exp(−d2/2 · dᵀb)                                                (eq. 6.9)
//   ∂s  = d1 d2 e · bᵀ J_i                                                     (eq. 6.12)
//   ∂²s = d1 d2 e · [−d2 (bᵀJ_i)(bᵀJ_j) + J_jᵀ Σ⁻¹ J_i + bᵀ H_ij]               (eq. 6.13)
// where J, H are the point Jacobian and Hessian (eq. 6.18–6.21). Summed over a point's voxels with
// c = d1 d2 e, G = Σ c b and M = Σ c (Σ⁻¹ − d2 b bᵀ), this is g = Jᵀ G and H = Jᵀ M J + Σ_k G_k H_k:
// the point derivatives are applied once per point, not once per voxel.
//
// The sum runs over fixed blocks of points combined in a fixed tree (TBB's deterministic reduce), so
// the result is bit-identical for any thread count. Nothing is allocated. The per-pair terms run in
// blocks through an instruction-set-specific kernel (simd.hpp).
#pragma once

#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/simd.hpp"

namespace ndtloc {

// The Gaussian-plus-uniform mixture constants of eq. 6.8, for cells of `dimensions` (3: voxels; 2:
// the cells of the 2-D NDT, where the uniform part is p_o / resolution²).
struct NdtConstants {
  double d1 = 0;
  double d2 = 0;
};
NdtConstants ndt_constants(double resolution, double outlier_ratio, int dimensions = 3);

struct NdtEvaluation {
  double score = 0;             // Σ s over point–voxel pairs (higher is better)
  Vector6d gradient = Vector6d::Zero();
  Matrix6d hessian = Matrix6d::Zero();
  double nvtl_sum = 0;          // Σ over points of the best single-voxel s
  std::size_t matched = 0;      // points with at least one voxel

  NdtEvaluation& operator+=(const NdtEvaluation& o);
};

enum class NdtTerms { Score, Gradient, Hessian };

// Evaluates at pose p = (x, y, z, roll, pitch, yaw). Run it inside a task_arena to bound the threads.
// simd picks the per-pair kernel's instruction set (resolved against the CPU).
NdtEvaluation evaluate_ndt(const NdtMap& map, std::span<const Eigen::Vector3f> source, const Vector6d& p,
                           NeighbourSearch search, const NdtConstants& constants, NdtTerms terms,
                           Simd simd = Simd::Auto);

// Each point's best single-voxel likelihood exp(−d2/2 · dᵀΣ⁻¹d), 0..1 (the NVTL's term of eq. 6.9
// without −d1), the points already in the map's frame; 0 where no voxel is near. For showing a
// match (the viewer colours the scan with it), not for the matching path.
void point_scores(const NdtMap& map, std::span<const Eigen::Vector3f> points, NeighbourSearch search,
                  const NdtConstants& constants, std::span<float> out);

}  // namespace ndtloc
