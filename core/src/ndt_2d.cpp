#include "ndtloc/core/ndt_2d.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>
#include <tbb/task_arena.h>

#include "coarse_to_fine.hpp"
#include "ndtloc/core/match_quality.hpp"
#include "newton_ascent.hpp"

namespace ndtloc {
namespace {

constexpr std::size_t kGrain = 128;  // points per leaf of the reduction tree (as the 3-D score)

// One block of points: each point's cell terms summed into G = Σ c b and M = Σ c (Σ⁻¹ − d2 b bᵀ) with
// c = d1 d2 e, then applied through the point's Jacobian once (the 3-D score's factoring of eq. 6.12
// and 6.13): g = Jᵀ G, H = Jᵀ M J + G · ∂²x'/∂φ² in the (φ, φ) entry.
template <class Point>
void accumulate_2d(const NdtMap2d& map, std::span<const Point> source, std::size_t begin, std::size_t end,
                   double cos_phi, double sin_phi, const Eigen::Vector2d& t, const NdtConstants& k, NdtTerms terms,
                   NdtEvaluation& acc) {
  const bool gradient = terms != NdtTerms::Score, hessian = terms == NdtTerms::Hessian;
  for (std::size_t i = begin; i < end; ++i) {
    const double x = source[i].x(), y = source[i].y();
    if (!std::isfinite(x) || !std::isfinite(y)) continue;
    const Eigen::Vector2d moved(cos_phi * x - sin_phi * y + t.x(), sin_phi * x + cos_phi * y + t.y());
    Eigen::Vector2d g_sum = Eigen::Vector2d::Zero();
    Eigen::Matrix2d m_sum = Eigen::Matrix2d::Zero();
    double best = 0;
    bool any = false;
    map.for_each_cell(moved, [&](const NdtCell2d& cell) {
      const Eigen::Vector2d d = moved - cell.mean;
      const Eigen::Vector2d b = cell.inverse_covariance * d;
      const double e = std::exp(-0.5 * k.d2 * d.dot(b));
      const double s = -k.d1 * e;  // eq. 6.9
      acc.score += s;
      best = std::max(best, s);
      any = true;
      if (!gradient) return;
      const double c = k.d1 * k.d2 * e;
      g_sum += c * b;                                                               // eq. 6.12
      if (hessian) m_sum.noalias() += c * (cell.inverse_covariance - k.d2 * b * b.transpose());  // eq. 6.13
    });
    if (!any) continue;
    ++acc.matched;
    acc.nvtl_sum += best;
    if (!gradient) continue;
    const Eigen::Vector2d j_phi(-sin_phi * x - cos_phi * y, cos_phi * x - sin_phi * y);  // ∂x'/∂φ
    acc.gradient[0] += g_sum.x();
    acc.gradient[1] += g_sum.y();
    acc.gradient[5] += g_sum.dot(j_phi);
    if (!hessian) continue;
    const Eigen::Vector2d h_phi(-cos_phi * x + sin_phi * y, -sin_phi * x - cos_phi * y);  // ∂²x'/∂φ²
    const Eigen::Vector2d m_j = m_sum * j_phi;
    acc.hessian(0, 0) += m_sum(0, 0);
    acc.hessian(0, 1) += m_sum(0, 1);
    acc.hessian(1, 1) += m_sum(1, 1);
    acc.hessian(0, 5) += m_j.x();
    acc.hessian(1, 5) += m_j.y();
    acc.hessian(5, 5) += j_phi.dot(m_j) + g_sum.dot(h_phi);
  }
}

template <class Point>
NdtEvaluation evaluate(const NdtMap2d& map, std::span<const Point> source, const Vector6d& p, const NdtConstants& constants,
                       NdtTerms terms) {
  const double cos_phi = std::cos(p[5]), sin_phi = std::sin(p[5]);
  const Eigen::Vector2d t(p[0], p[1]);
  NdtEvaluation ev = tbb::parallel_deterministic_reduce(
      tbb::blocked_range<std::size_t>(0, source.size(), kGrain), NdtEvaluation{},
      [&](const tbb::blocked_range<std::size_t>& r, NdtEvaluation acc) {
        accumulate_2d(map, source, r.begin(), r.end(), cos_phi, sin_phi, t, constants, terms, acc);
        return acc;
      },
      [](NdtEvaluation a, const NdtEvaluation& b) { return a += b; });
  // The upper triangle was summed; the Hessian is symmetric.
  ev.hessian(1, 0) = ev.hessian(0, 1);
  ev.hessian(5, 0) = ev.hessian(0, 5);
  ev.hessian(5, 1) = ev.hessian(1, 5);
  return ev;
}

}  // namespace

NdtEvaluation evaluate_ndt_2d(const NdtMap2d& map, std::span<const Eigen::Vector2f> source, const Vector6d& p,
                              const NdtConstants& constants, NdtTerms terms) {
  return evaluate(map, source, p, constants, terms);
}
NdtEvaluation evaluate_ndt_2d(const NdtMap2d& map, std::span<const Eigen::Vector3f> source, const Vector6d& p,
                              const NdtConstants& constants, NdtTerms terms) {
  return evaluate(map, source, p, constants, terms);
}

struct NdtRegistration2d::Arena {
  tbb::task_arena arena;
};

NdtRegistration2d::NdtRegistration2d(NdtOptions options) : options_(options) {
  if (options_.threads > 0) arena_ = std::make_unique<Arena>(Arena{tbb::task_arena(options_.threads)});
}
NdtRegistration2d::~NdtRegistration2d() = default;
NdtRegistration2d::NdtRegistration2d(NdtRegistration2d&&) noexcept = default;
NdtRegistration2d& NdtRegistration2d::operator=(NdtRegistration2d&&) noexcept = default;

template <class Point>
NdtResult NdtRegistration2d::run(const NdtMap2d& map, std::span<const Point> source, const Eigen::Isometry3d& guess,
                                 double step_scale) const {
  const NdtOptions o = detail::scaled(options_, step_scale);
  const NdtConstants k = ndt_constants(map.cell_size(), o.outlier_ratio, 2);
  return detail::timed_in(arena_ ? &arena_->arena : nullptr, [&] {
    NdtResult r = detail::checked_ascent(o, true, source.size(), map.empty(), "the scan is empty",
                                         "the 2-D map has no cell with a distribution", guess,
                                         [&](const Vector6d& at) { return evaluate(map, source, at, k, NdtTerms::Hessian); });
    rate_match(r, k, map.cell_size(), 2);
    return r;
  });
}

NdtResult NdtRegistration2d::align(const NdtMap2d& map, std::span<const Eigen::Vector2f> source,
                                   const Eigen::Isometry3d& guess, double step_scale) const {
  return run(map, source, guess, step_scale);
}
NdtResult NdtRegistration2d::align(const NdtMap2d& map, std::span<const Eigen::Vector3f> source,
                                   const Eigen::Isometry3d& guess, double step_scale) const {
  return run(map, source, guess, step_scale);
}

namespace {
template <class Point>
NdtResult pyramid_align(const NdtRegistration2d& ndt, const NdtPyramid2d& maps, std::span<const Point> source,
                        const Eigen::Isometry3d& guess, std::size_t first_level) {
  if (maps.levels.empty()) return ndt.align(NdtMap2d(), source, guess);
  return detail::coarse_to_fine(
      maps.levels, [](const NdtMap2d& m) { return m.cell_size(); },
      [&](const NdtMap2d& level, const Eigen::Isometry3d& start, double scale) { return ndt.align(level, source, start, scale); },
      guess, first_level);
}
}  // namespace

NdtResult align_coarse_to_fine(const NdtRegistration2d& ndt, const NdtPyramid2d& maps,
                               std::span<const Eigen::Vector2f> source, const Eigen::Isometry3d& guess,
                               std::size_t first_level) {
  return pyramid_align(ndt, maps, source, guess, first_level);
}
NdtResult align_coarse_to_fine(const NdtRegistration2d& ndt, const NdtPyramid2d& maps,
                               std::span<const Eigen::Vector3f> source, const Eigen::Isometry3d& guess,
                               std::size_t first_level) {
  return pyramid_align(ndt, maps, source, guess, first_level);
}

}  // namespace ndtloc
