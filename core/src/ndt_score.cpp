#include "ndtloc/core/ndt_score.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "ndt_score_kernel.hpp"

namespace ndtloc {

NdtConstants ndt_constants(double resolution, double outlier_ratio, int dimensions) {
  // eq. 6.8: c1 = 10 (1 − p_o), c2 = p_o / res³ (res² in the plane), d3 = −ln c2.
  const double c1 = 10.0 * (1.0 - outlier_ratio);
  const double c2 = outlier_ratio / (dimensions == 2 ? resolution * resolution : resolution * resolution * resolution);
  const double d3 = -std::log(c2);
  NdtConstants k;
  k.d1 = -std::log(c1 + c2) - d3;
  k.d2 = -2.0 * std::log((-std::log(c1 * std::exp(-0.5) + c2) - d3) / k.d1);
  return k;
}

NdtEvaluation& NdtEvaluation::operator+=(const NdtEvaluation& o) {
  score += o.score;
  gradient += o.gradient;
  hessian += o.hessian;
  nvtl_sum += o.nvtl_sum;
  matched += o.matched;
  return *this;
}

namespace detail {

NdtLeafKernel ndt_leaf_kernel(Simd simd) {
#if defined(NDTLOC_X86_KERNELS)
  switch (resolve_simd(simd)) {
    case Simd::Avx512: return &kernel_avx512::accumulate;
    case Simd::Avx2: return &kernel_avx2::accumulate;
    default: break;
  }
#else
  (void)simd;
#endif
  return &kernel_baseline::accumulate;
}

}  // namespace detail

constexpr std::size_t kGrain = 128;  // points per leaf of the reduction tree

NdtEvaluation evaluate_ndt(const NdtMap& map, std::span<const Eigen::Vector3f> source, const Vector6d& p,
                           NeighbourSearch search, const NdtConstants& constants, NdtTerms terms, Simd simd) {
  const detail::NdtLeafKernel accumulate = detail::ndt_leaf_kernel(simd);
  const RotationDerivatives rd = rotation_derivatives(p[3], p[4], p[5]);
  const detail::NdtLeaf leaf{&map, source, &rd, p.head<3>(), search, constants};
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.size(), kGrain), NdtEvaluation{},
      [&](const tbb::blocked_range<std::size_t>& r, NdtEvaluation acc) {
        accumulate(leaf, r.begin(), r.end(), terms, acc);
        return acc;
      },
      [](NdtEvaluation a, const NdtEvaluation& b) { return a += b; });
}

void point_scores(const NdtMap& map, std::span<const Eigen::Vector3f> points, NeighbourSearch search,
                  const NdtConstants& constants, std::span<float> out) {
  for (std::size_t i = 0; i < points.size() && i < out.size(); ++i) {
    const Eigen::Vector3d x = points[i].cast<double>();
    double best = 0;
    map.for_each_neighbour(x, search, [&](const NdtVoxel& v) {
      const Eigen::Vector3d d = x - v.mean;
      best = std::max(best, std::exp(-0.5 * constants.d2 * d.dot(v.inverse_covariance * d)));
    });
    out[i] = static_cast<float>(best);
  }
}

}  // namespace ndtloc
