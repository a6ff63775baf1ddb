#include "ndtloc/core/ndt_score.hpp"

#include <algorithm>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

namespace ndtloc {

NdtConstants ndt_constants(double resolution, double outlier_ratio) {
  // eq. 6.8: c1 = 10 (1 − p_o), c2 = p_o / res³, d3 = −ln c2.
  const double c1 = 10.0 * (1.0 - outlier_ratio);
  const double c2 = outlier_ratio / (resolution * resolution * resolution);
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

namespace {

constexpr std::size_t kGrain = 128;  // points per leaf of the reduction tree

template <NdtTerms kTerms>
void accumulate(const NdtMap& map, std::span<const Eigen::Vector3f> source, std::size_t begin, std::size_t end,
                const RotationDerivatives& rd, const Eigen::Vector3d& t, NeighbourSearch search, const NdtConstants& k,
                NdtEvaluation& acc) {
  constexpr bool kGradient = kTerms != NdtTerms::Score;
  constexpr bool kHessian = kTerms == NdtTerms::Hessian;
  const double d1 = k.d1, d2 = k.d2, d1d2 = k.d1 * k.d2;
  Eigen::Matrix3d h_tt = Eigen::Matrix3d::Zero(), h_ta = Eigen::Matrix3d::Zero(), h_aa = Eigen::Matrix3d::Zero();
  Eigen::Vector3d g_t = Eigen::Vector3d::Zero(), g_a = Eigen::Vector3d::Zero();
  for (std::size_t i = begin; i < end; ++i) {
    const Eigen::Vector3d x = source[i].cast<double>();
    const Eigen::Vector3d xt = rd.r * x + t;
    double score = 0, best = 0;
    bool found = false;
    Eigen::Vector3d G = Eigen::Vector3d::Zero();
    Eigen::Matrix3d M = Eigen::Matrix3d::Zero();
    map.for_each_neighbour(xt, search, [&](const NdtVoxel& v) {
      const Eigen::Vector3d d = xt - v.mean;
      const Eigen::Vector3d b = v.inverse_covariance * d;
      const double e = std::exp(-0.5 * d2 * d.dot(b));
      const double s = -d1 * e;
      score += s;
      best = std::max(best, s);
      found = true;
      if constexpr (kGradient) {
        const double c = d1d2 * e;
        G += c * b;
        if constexpr (kHessian) M.noalias() += c * (v.inverse_covariance - d2 * b * b.transpose());
      }
    });
    if (!found) continue;
    acc.score += score;
    acc.nvtl_sum += best;
    ++acc.matched;
    if constexpr (kGradient) {
      // Angular columns of the point Jacobian (eq. 6.19): dR/dθk x.
      Eigen::Matrix3d A;
      A.col(0) = rd.d[0] * x;
      A.col(1) = rd.d[1] * x;
      A.col(2) = rd.d[2] * x;
      g_t += G;
      g_a.noalias() += A.transpose() * G;
      if constexpr (kHessian) {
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

template <NdtTerms kTerms>
NdtEvaluation reduce(const NdtMap& map, std::span<const Eigen::Vector3f> source, const Vector6d& p,
                     NeighbourSearch search, const NdtConstants& k) {
  const RotationDerivatives rd = rotation_derivatives(p[3], p[4], p[5]);
  const Eigen::Vector3d t = p.head<3>();
  return tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.size(), kGrain), NdtEvaluation{},
      [&](const tbb::blocked_range<std::size_t>& r, NdtEvaluation acc) {
        accumulate<kTerms>(map, source, r.begin(), r.end(), rd, t, search, k, acc);
        return acc;
      },
      [](NdtEvaluation a, const NdtEvaluation& b) { return a += b; });
}

}  // namespace

NdtEvaluation evaluate_ndt(const NdtMap& map, std::span<const Eigen::Vector3f> source, const Vector6d& p,
                           NeighbourSearch search, const NdtConstants& constants, NdtTerms terms) {
  switch (terms) {
    case NdtTerms::Score: return reduce<NdtTerms::Score>(map, source, p, search, constants);
    case NdtTerms::Gradient: return reduce<NdtTerms::Gradient>(map, source, p, search, constants);
    case NdtTerms::Hessian: break;
  }
  return reduce<NdtTerms::Hessian>(map, source, p, search, constants);
}

}  // namespace ndtloc
