#include "ndtloc/core/ndt_registration.hpp"

#include <array>
#include <cstdio>
#include <chrono>
#include <cmath>

#include <tbb/task_arena.h>

#include "ndtloc/core/ndt_score.hpp"
#include "ndtloc/core/match_quality.hpp"
#include "newton_ascent.hpp"

namespace ndtloc {

std::string_view to_string(StopReason reason) {
  switch (reason) {
    case StopReason::Converged: return "converged";
    case StopReason::MaxIterations: return "max_iterations";
    case StopReason::Oscillation: return "oscillation";
    case StopReason::NotEnoughOverlap: return "not_enough_overlap";
    case StopReason::Diverged: return "diverged";
    case StopReason::InvalidInput: return "invalid_input";
  }
  return "?";
}

struct NdtRegistration::Arena {
  tbb::task_arena arena;
};

NdtRegistration::NdtRegistration(NdtOptions options) : options_(options) {
  if (options_.threads > 0) arena_ = std::make_unique<Arena>(Arena{tbb::task_arena(options_.threads)});
}
NdtRegistration::~NdtRegistration() = default;
NdtRegistration::NdtRegistration(NdtRegistration&&) noexcept = default;
NdtRegistration& NdtRegistration::operator=(NdtRegistration&&) noexcept = default;

NdtResult NdtRegistration::align(const NdtMap& map, std::span<const Eigen::Vector3f> source,
                                 const Eigen::Isometry3d& guess, double step_scale) const {
  return detail::timed_in(arena_ ? &arena_->arena : nullptr,
                          [&] { return run(detail::scaled(options_, step_scale), map, source, guess); });
}

double NdtRegistration::score_at(const NdtMap& map, std::span<const Eigen::Vector3f> source,
                                 const Eigen::Isometry3d& pose) const {
  if (map.empty() || source.empty()) return 0;
  const NdtConstants k = ndt_constants(map.resolution(), options_.outlier_ratio);
  const Vector6d p = vector_from_pose(pose);
  double score = 0;
  auto evaluate = [&] { score = evaluate_ndt(map, source, p, options_.search, k, NdtTerms::Score, options_.simd).score; };
  if (arena_)
    arena_->arena.execute(evaluate);
  else
    evaluate();
  return score;
}

Eigen::Isometry3d NdtRegistration::newton_step_from(const NdtMap& map, std::span<const Eigen::Vector3f> source,
                                                   const Eigen::Isometry3d& pose) const {
  if (map.empty() || source.empty()) return pose;
  const NdtConstants k = ndt_constants(map.resolution(), options_.outlier_ratio);
  const Vector6d p = vector_from_pose(pose);
  NdtEvaluation ev;
  auto evaluate = [&] { ev = evaluate_ndt(map, source, p, options_.search, k, NdtTerms::Hessian, options_.simd); };
  if (arena_)
    arena_->arena.execute(evaluate);
  else
    evaluate();
  if (ev.matched == 0) return pose;
  Vector6d step = detail::newton_step(ev, detail::make_mask(options_.planar));
  if (!step.allFinite()) return pose;
  if (step.dot(ev.gradient) < 0) step = -step;  // ascend the score
  if (step.norm() > options_.step_size) step *= options_.step_size / step.norm();
  return pose_from_vector(p + step);
}

NdtResult NdtRegistration::run(const NdtOptions& o, const NdtMap& map, std::span<const Eigen::Vector3f> source,
                               const Eigen::Isometry3d& guess) const {
  // Full derivatives at every evaluation: the accepted line-search trial then already carries the
  // Hessian of the next iteration.
  const NdtConstants k = ndt_constants(map.resolution(), o.outlier_ratio);
  NdtResult r = detail::checked_ascent(o, o.planar, source.size(), map.empty(), "the source cloud is empty",
                                       "the map has no voxel with a Gaussian", guess, [&](const Vector6d& at) {
                                         return evaluate_ndt(map, source, at, o.search, k, NdtTerms::Hessian, o.simd);
                                       });
  rate_match(r, k, map.resolution(), 3);
  return r;
}

}  // namespace ndtloc
