// The body of the NDT score's leaf (one block of points of the deterministic reduction), compiled once
// per instruction set into namespace NDTLOC_KERNEL_NAMESPACE; ndt_score.cpp picks one at run time.
//
// Keeping the instruction sets apart: every function here has internal linkage except accumulate(),
// which is flattened (everything it calls, Eigen and NdtMap::find included, is inlined into it), so
// the unit defines no shared inline (COMDAT) symbol through which an AVX instruction could reach
// baseline code; tests/core/check_kernel_symbols.cmake checks the objects. Eigen's static alignment is
// held at 16 bytes in every copy, so NdtEvaluation has one layout.
#include <algorithm>
#include <cstdint>
#include <cstring>

#include "ndt_score_kernel.hpp"

static_assert(alignof(ndtloc::Matrix6d) <= 16, "ISA kernels must keep the baseline's Eigen layout");

namespace ndtloc::detail::NDTLOC_KERNEL_NAMESPACE {
namespace {

// A block of point-voxel pairs as columns (each 2 KB, so every column starts on a cache line).
struct alignas(64) PairBlock {
  static constexpr std::size_t kCapacity = 256;
  // In: d = x' - mu, and the 6 distinct entries of the symmetric inverse covariance.
  double dx[kCapacity], dy[kCapacity], dz[kCapacity];
  double ixx[kCapacity], ixy[kCapacity], ixz[kCapacity], iyy[kCapacity], iyz[kCapacity], izz[kCapacity];
  // Out: s = -d1 e (eq. 6.9); with gradient, G = c b (c = d1 d2 e, b = Σ⁻¹d); with Hessian,
  // M = c (Σ⁻¹ - d2 b bᵀ) as its 6 distinct entries.
  double s[kCapacity];
  double gx[kCapacity], gy[kCapacity], gz[kCapacity];
  double mxx[kCapacity], mxy[kCapacity], mxz[kCapacity], myy[kCapacity], myz[kCapacity], mzz[kCapacity];
};

// exp(a) for the NDT exponent a = -d2/2 dᵀΣ⁻¹d <= 0 (a rounding-level positive a is fine), written so
// it vectorizes: a = k ln2 + r with |r| <= ln2/2, exp(r) by its Taylor series to r^12 (truncation below
// 2e-16 relative), 2^k built in the exponent bits. Below -708 (where 2^k would leave the normal
// range) it returns exp(-708), 3e-308: the term vanishes in any sum either way.
inline double exp_nonpositive(double a) {
  constexpr double kLog2e = 1.4426950408889634, kLn2Hi = 6.93147180369123816490e-01,
                   kLn2Lo = 1.90821492927058770002e-10, kShifter = 6755399441055744.0;  // 1.5 * 2^52
  a = a < -708.0 ? -708.0 : a;
  double kd = a * kLog2e + kShifter;  // round to nearest: the integer k sits in the low mantissa bits
  std::uint64_t kbits;
  std::memcpy(&kbits, &kd, sizeof kd);
  kd -= kShifter;
  double r = a - kd * kLn2Hi;
  r -= kd * kLn2Lo;
  double p = 1.0 / 479001600.0;  // 1/12!
  p = p * r + 1.0 / 39916800.0;
  p = p * r + 1.0 / 3628800.0;
  p = p * r + 1.0 / 362880.0;
  p = p * r + 1.0 / 40320.0;
  p = p * r + 1.0 / 5040.0;
  p = p * r + 1.0 / 720.0;
  p = p * r + 1.0 / 120.0;
  p = p * r + 1.0 / 24.0;
  p = p * r + 1.0 / 6.0;
  p = p * r + 0.5;
  p = p * r + 1.0;
  p = p * r + 1.0;
  const std::uint64_t sbits = (kbits + 1023u) << 52;  // the shifter's bits shift out: (k + 1023) << 52
  double scale;
  std::memcpy(&scale, &sbits, sizeof scale);
  return p * scale;
}

// The per-pair terms of a block (eq. 6.9, 6.12, 6.13 before the point Jacobians), one column at a time
// so the loop vectorizes.
template <NdtTerms kTerms> void evaluate_pairs(PairBlock& __restrict blk, std::size_t n, double d1, double d2) {
  const double d1d2 = d1 * d2, minus_half_d2 = -0.5 * d2;
  for (std::size_t j = 0; j < n; ++j) {
    const double dx = blk.dx[j], dy = blk.dy[j], dz = blk.dz[j];
    const double ixx = blk.ixx[j], ixy = blk.ixy[j], ixz = blk.ixz[j], iyy = blk.iyy[j], iyz = blk.iyz[j],
                 izz = blk.izz[j];
    const double bx = ixx * dx + ixy * dy + ixz * dz;  // b = Σ⁻¹ d
    const double by = ixy * dx + iyy * dy + iyz * dz;
    const double bz = ixz * dx + iyz * dy + izz * dz;
    const double e = exp_nonpositive(minus_half_d2 * (dx * bx + dy * by + dz * bz));  // eq. 6.9
    blk.s[j] = -d1 * e;
    if constexpr (kTerms != NdtTerms::Score) {
      const double c = d1d2 * e;  // eq. 6.12
      blk.gx[j] = c * bx, blk.gy[j] = c * by, blk.gz[j] = c * bz;
      if constexpr (kTerms == NdtTerms::Hessian) {  // eq. 6.13, the point-independent part
        blk.mxx[j] = c * (ixx - d2 * bx * bx), blk.mxy[j] = c * (ixy - d2 * bx * by);
        blk.mxz[j] = c * (ixz - d2 * bx * bz), blk.myy[j] = c * (iyy - d2 * by * by);
        blk.myz[j] = c * (iyz - d2 * by * bz), blk.mzz[j] = c * (izz - d2 * bz * bz);
      }
    }
  }
}

// The most voxels one point can meet: DIRECT27's block; RADIUS finds means within one edge, which lie
// in at most 4 cells per axis.
constexpr std::size_t max_neighbours(NeighbourSearch search) {
  switch (search) {
    case NeighbourSearch::Direct1: return 1;
    case NeighbourSearch::Direct7: return 7;
    case NeighbourSearch::Direct27: return 27;
    case NeighbourSearch::Radius: break;
  }
  return 64;
}

// One leaf: points are taken in runs that fill a pair block (the pairs of a point are contiguous, in
// the map's fixed neighbour order), the block's per-pair terms are evaluated column-wise, and each
// point's pairs are then summed and carried through the point Jacobians, in point order.
template <NdtTerms kTerms> void accumulate(const NdtLeaf& leaf, std::size_t begin, std::size_t end, NdtEvaluation& acc) {
  const NdtMap& map = *leaf.map;
  const RotationDerivatives& rd = *leaf.rd;
  const std::span<const Eigen::Vector3f> source = leaf.source;
  const Eigen::Vector3d& t = leaf.t;
  const NeighbourSearch search = leaf.search;
  constexpr bool kGradient = kTerms != NdtTerms::Score;
  constexpr bool kHessian = kTerms == NdtTerms::Hessian;
  constexpr std::size_t kCapacity = PairBlock::kCapacity;
  const std::size_t per_point = max_neighbours(search);
  PairBlock blk;  // on the stack: ~40 KB, nothing allocated
  std::uint16_t first[kCapacity + 1];
  Eigen::Matrix3d h_tt = Eigen::Matrix3d::Zero(), h_ta = Eigen::Matrix3d::Zero(), h_aa = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g_t = Eigen::Vector3d::Zero(), g_a = Eigen::Vector3d::Zero();
  for (std::size_t run = begin; run < end;) {
    std::size_t n = 0, points = 0;
    for (; run + points < end && n + per_point <= kCapacity; ++points) {
      first[points] = static_cast<std::uint16_t>(n);
      const Eigen::Vector3d xt = rd.r * source[run + points].cast<double>() + t;
      const std::size_t limit = n + per_point;
      map.for_each_neighbour(xt, search, [&](const NdtVoxel& v) {
        if (n == limit) return;
        const Eigen::Matrix3d& ic = v.inverse_covariance;
        blk.dx[n] = xt.x() - v.mean.x(), blk.dy[n] = xt.y() - v.mean.y(), blk.dz[n] = xt.z() - v.mean.z();
        blk.ixx[n] = ic(0, 0), blk.ixy[n] = ic(0, 1), blk.ixz[n] = ic(0, 2);
        blk.iyy[n] = ic(1, 1), blk.iyz[n] = ic(1, 2), blk.izz[n] = ic(2, 2);
        ++n;
      });
    }
    first[points] = static_cast<std::uint16_t>(n);
    evaluate_pairs<kTerms>(blk, n, leaf.k.d1, leaf.k.d2);
    for (std::size_t q = 0; q < points; ++q) {
      const std::size_t j0 = first[q], j1 = first[q + 1];
      if (j0 == j1) continue;
      double score = 0, best = 0;
      Eigen::Vector3d G = Eigen::Vector3d::Zero();
      Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
      for (std::size_t j = j0; j < j1; ++j) {
        score += blk.s[j];
        best = std::max(best, blk.s[j]);
        if constexpr (kGradient) {
          G += Eigen::Vector3d(blk.gx[j], blk.gy[j], blk.gz[j]);
          if constexpr (kHessian) {
            M(0, 0) += blk.mxx[j], M(0, 1) += blk.mxy[j], M(0, 2) += blk.mxz[j];
            M(1, 1) += blk.myy[j], M(1, 2) += blk.myz[j], M(2, 2) += blk.mzz[j];
          }
        }
      }
      acc.score += score;
      acc.nvtl_sum += best;
      ++acc.matched;
      if constexpr (kGradient) {
        const Eigen::Vector3d x = source[run + q].cast<double>();
        // Angular columns of the point Jacobian (eq. 6.19): dR/dθk x.
        Eigen::Matrix3d A;
        A.col(0) = rd.d[0] * x;
        A.col(1) = rd.d[1] * x;
        A.col(2) = rd.d[2] * x;
        g_t += G;
        g_a.noalias() += A.transpose() * G;
        if constexpr (kHessian) {
          M(1, 0) = M(0, 1), M(2, 0) = M(0, 2), M(2, 1) = M(1, 2);
          const Eigen::Matrix3d MA = M * A;
          h_tt += M;
          h_ta += MA;
          h_aa.noalias() += A.transpose() * MA;
          // Second-order point terms (eq. 6.21): Gᵀ d²R/dθi dθj x.
          const double s00 = G.dot(rd.dd[0] * x), s01 = G.dot(rd.dd[1] * x), s02 = G.dot(rd.dd[2] * x);
          const double s11 = G.dot(rd.dd[3] * x), s12 = G.dot(rd.dd[4] * x), s22 = G.dot(rd.dd[5] * x);
          h_aa(0, 0) += s00, h_aa(0, 1) += s01, h_aa(0, 2) += s02;
          h_aa(1, 0) += s01, h_aa(1, 1) += s11, h_aa(1, 2) += s12;
          h_aa(2, 0) += s02, h_aa(2, 1) += s12, h_aa(2, 2) += s22;
        }
      }
    }
    run += points;
  }
  if constexpr (kGradient) {
    acc.gradient.head<3>() += g_t;
    acc.gradient.tail<3>() += g_a;
  }
  if constexpr (kHessian) {
    acc.hessian.topLeftCorner<3, 3>() += h_tt;
    acc.hessian.topRightCorner<3, 3>() += h_ta;
    acc.hessian.bottomLeftCorner<3, 3>() += h_ta.transpose();
    acc.hessian.bottomRightCorner<3, 3>() += h_aa;
  }
}

}  // namespace

__attribute__((flatten)) void accumulate(const NdtLeaf& leaf, std::size_t begin, std::size_t end, NdtTerms terms,
                                         NdtEvaluation& acc) {
  switch (terms) {
    case NdtTerms::Score: return accumulate<NdtTerms::Score>(leaf, begin, end, acc);
    case NdtTerms::Gradient: return accumulate<NdtTerms::Gradient>(leaf, begin, end, acc);
    case NdtTerms::Hessian: break;
  }
  accumulate<NdtTerms::Hessian>(leaf, begin, end, acc);
}

}  // namespace ndtloc::detail::NDTLOC_KERNEL_NAMESPACE
