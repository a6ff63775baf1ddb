// The leaf of the NDT score's reduction, built once per instruction set (ndt_score_kernel.inl) and
// chosen at run time by ndt_score.cpp.
#pragma once

#include <cstddef>
#include <span>

#include <Eigen/Core>

#include "ndtloc/core/ndt_map.hpp"
#include "ndtloc/core/ndt_score.hpp"
#include "ndtloc/core/pose.hpp"
#include "ndtloc/core/simd.hpp"

namespace ndtloc::detail {

// What every leaf of one evaluation shares.
struct NdtLeaf {
  const NdtMap* map = nullptr;
  std::span<const Eigen::Vector3f> source;
  const RotationDerivatives* rd = nullptr;
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  NeighbourSearch search = NeighbourSearch::Direct7;
  NdtConstants k;
};

// Adds the terms of source points [begin, end) to acc.
using NdtLeafKernel = void (*)(const NdtLeaf& leaf, std::size_t begin, std::size_t end, NdtTerms terms,
                               NdtEvaluation& acc);

namespace kernel_baseline { void accumulate(const NdtLeaf&, std::size_t, std::size_t, NdtTerms, NdtEvaluation&); }
namespace kernel_avx2 { void accumulate(const NdtLeaf&, std::size_t, std::size_t, NdtTerms, NdtEvaluation&); }
namespace kernel_avx512 { void accumulate(const NdtLeaf&, std::size_t, std::size_t, NdtTerms, NdtEvaluation&); }

NdtLeafKernel ndt_leaf_kernel(Simd simd);

}  // namespace ndtloc::detail
