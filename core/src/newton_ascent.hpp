// The Newton iteration that the 3-D and the 2-D NDT share (Magnusson 2009, sec. 6.1.3; Biber and
// Straßer 2003 use the same scheme on (tx, ty, φ)): a modified Newton direction on the free
// parameters, a More–Thuente line search along it (or the step clamped to step_size), the guards that
// stop it (overlap, max_correction, oscillation) and the convergence tests; at the end the score's
// NVTL, transform probability and the Laplace covariance (−H⁻¹). Only the evaluation of score,
// gradient and Hessian differs between the two: `evaluate(p)` returns an NdtEvaluation at the pose
// vector p = (x, y, z, roll, pitch, yaw), with the derivatives of the held parameters left at zero.
// Private to core.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <string_view>
#include <utility>

#include <chrono>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <tbb/task_arena.h>

#include "ndtloc/core/line_search.hpp"
#include "ndtloc/core/ndt_registration.hpp"
#include "ndtloc/core/ndt_score.hpp"
#include "ndtloc/core/pose.hpp"

namespace ndtloc::detail {

// The parameters a mode optimises: all six, or x, y and yaw.
struct Mask {
  std::array<int, 6> index{};
  int size = 0;
};

inline Mask make_mask(bool planar) {
  Mask m;
  if (planar) {
    m.index = {0, 1, 5, 0, 0, 0};
    m.size = 3;
  } else {
    m.index = {0, 1, 2, 3, 4, 5};
    m.size = 6;
  }
  return m;
}

// Newton step for maximising the score: H Δ = −g over the free parameters. Far from the optimum H may
// be indefinite and the plain Newton step then points anywhere; mirroring its non-negative eigenvalues
// (H' = V min(λ, −|λ|) Vᵀ, floored relative to the largest) keeps the step an ascent direction with
// Newton's scaling (a modified Newton method, Nocedal & Wright §3.4). Fixed sizes: no allocation.
template <int N> Vector6d newton_step(const NdtEvaluation& ev, const Mask& m) {
  Eigen::Matrix<double, N, N> h;
  Eigen::Matrix<double, N, 1> g;
  for (int i = 0; i < N; ++i) {
    g[i] = ev.gradient[m.index[i]];
    for (int j = 0; j < N; ++j) h(i, j) = ev.hessian(m.index[i], m.index[j]);
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, N, N>> eig(h);
  Eigen::Matrix<double, N, 1> lambda = eig.eigenvalues();
  const double floor = 1e-6 * std::max(1e-12, lambda.cwiseAbs().maxCoeff());
  for (int i = 0; i < N; ++i) lambda[i] = -std::max(std::abs(lambda[i]), floor);
  const auto& v = eig.eigenvectors();
  const Eigen::Matrix<double, N, 1> d = -(v * (v.transpose() * g).cwiseQuotient(lambda));
  Vector6d step = Vector6d::Zero();
  for (int i = 0; i < N; ++i) step[m.index[i]] = d[i];
  return step;
}

inline Vector6d newton_step(const NdtEvaluation& ev, const Mask& m) {
  return m.size == 3 ? newton_step<3>(ev, m) : newton_step<6>(ev, m);
}

template <int N> void fill_covariance(NdtResult& r, const Vector6d& p, const Mask& m) {
  Eigen::Matrix<double, N, N> neg_h;
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) neg_h(i, j) = -r.hessian(m.index[i], m.index[j]);
  const Eigen::LLT<Eigen::Matrix<double, N, N>> llt(neg_h);
  if (llt.info() != Eigen::Success) {
    r.covariance = Matrix6d::Identity() * 1e6;
    r.covariance_valid = false;
    return;
  }
  const Eigen::Matrix<double, N, N> inv = llt.solve(Eigen::Matrix<double, N, N>::Identity());
  Matrix6d cov = Matrix6d::Zero();
  for (int i = 0; i < N; ++i)
    for (int j = 0; j < N; ++j) cov(m.index[i], m.index[j]) = inv(i, j);
  r.covariance = euler_covariance_to_map_axes(cov, p);
  r.covariance_valid = true;
}

inline void fill_covariance(NdtResult& r, const Vector6d& p, const Mask& m) {
  if (m.size == 3)
    fill_covariance<3>(r, p, m);
  else
    fill_covariance<6>(r, p, m);
}


// Runs `match()` inside `arena` (the registration's own thread count) when there is one, and sets
// the result's time_ms to its wall time.
template <class Match>
NdtResult timed_in(tbb::task_arena* arena, Match&& match) {
  const auto start = std::chrono::steady_clock::now();
  NdtResult result;
  if (arena)
    arena->execute([&] { result = match(); });
  else
    result = match();
  result.time_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start).count();
  return result;
}

// Runs the iteration from `guess` for a source of `source_size` points (not empty; the guess finite).
template <class Evaluate>
NdtResult newton_ascent(const NdtOptions& o, bool planar, std::size_t source_size, const Eigen::Isometry3d& guess,
                        Evaluate&& evaluate) {
  NdtResult r;
  r.pose = guess;
  r.source_points = source_size;
  auto stop = [&](StopReason reason, std::string_view message) {
    r.reason = reason;
    r.converged = reason == StopReason::Converged;
    r.message = message;
    return r;
  };
  const Mask mask = make_mask(planar);
  const std::size_t min_matched =
      std::min(source_size, std::max(o.min_overlap_points, static_cast<std::size_t>(o.min_overlap_ratio * source_size)));
  const Vector6d p0 = vector_from_pose(guess);
  Vector6d p = p0;

  NdtEvaluation ev = evaluate(p);
  auto finish = [&](StopReason reason, std::string_view message) {
    r.pose = pose_from_vector(p);
    r.matched_points = ev.matched;
    r.transform_probability = ev.score / static_cast<double>(source_size);
    r.nvtl = ev.matched ? ev.nvtl_sum / static_cast<double>(ev.matched) : 0.0;
    r.hessian = ev.hessian;
    fill_covariance(r, p, mask);
    return stop(reason, message);
  };
  if (ev.matched < min_matched) return finish(StopReason::NotEnoughOverlap, "too few source points fall on the map");

  Vector6d previous_step = Vector6d::Zero();
  int turning_back = 0, stalled = 0;
  for (r.iterations = 0; r.iterations < o.max_iterations;) {
    Vector6d dir = newton_step(ev, mask);
    if (!dir.allFinite()) return finish(StopReason::Diverged, "the Newton step is not finite");
    if (dir.dot(ev.gradient) < 0) dir = -dir;  // ascend the score
    const double norm = dir.norm();
    if (norm == 0) return finish(StopReason::Converged, "the gradient vanished");
    const Vector6d u = dir / norm;

    double step = std::min(norm, o.step_size);
    if (o.line_search) {
      // Minimise f(a) = −score(p + a u); f'(a) = −gradient · u.
      LineSearchOptions ls;
      ls.step_max = o.step_size;
      const LineSearchSample at0{-ev.score, -ev.gradient.dot(u)};
      NdtEvaluation trial;
      const LineSearchResult found = more_thuente(
          [&](double a) {
            trial = evaluate(p + a * u);
            return LineSearchSample{-trial.score, -trial.gradient.dot(u)};
          },
          step, at0, ls);
      step = found.step;
      ev = trial;  // more_thuente's last evaluation is at the returned step
    } else {
      ev = evaluate(p + step * u);
    }
    const Vector6d applied = step * u;
    p += applied;
    ++r.iterations;

    if (ev.matched < min_matched) return finish(StopReason::NotEnoughOverlap, "the pose left the map");
    if ((p.head<3>() - p0.head<3>()).norm() > o.max_correction)
      return finish(StopReason::Diverged, "the pose moved farther from the guess than max_correction");
    // Oscillation: long (clamped) steps that keep reversing. Short reversals near the optimum are the
    // score's voxel-border kinks, not a failure.
    const double prev = previous_step.head<3>().norm(), now = applied.head<3>().norm();
    const bool long_steps = prev > 0.5 * o.step_size && now > 0.5 * o.step_size;
    if (long_steps && previous_step.head<3>().dot(applied.head<3>()) < -0.9 * prev * now)
      ++turning_back, ++r.oscillations;
    else
      turning_back = 0;
    if (turning_back >= o.oscillation_limit) return finish(StopReason::Oscillation, "the steps keep turning back");
    previous_step = applied;
    // Converged when Newton's own step is short: a line search cut short by a poor direction is not.
    if (norm < o.trans_epsilon) return finish(StopReason::Converged, "the step fell below trans_epsilon");
    // Near the optimum the score is no longer quadratic at the scale of trans_epsilon (voxel-border
    // kinks, Direct7's neighbour switches): the Newton step stays a little longer than trans_epsilon
    // while the line search takes a tenth of it or less, and further iterations only creep by
    // fractions of a millimetre (seen on straight drives: 9 iterations where 3 reach the same pose,
    // and searches that crept for all max_iterations). Such a step is the optimum along the only
    // direction we have when Newton puts it within two trans_epsilon, or when it keeps recurring.
    stalled = applied.norm() < 0.1 * o.trans_epsilon ? stalled + 1 : 0;
    if (stalled > 0 && (norm < 2 * o.trans_epsilon || applied.norm() < 1e-3 * o.trans_epsilon))
      return finish(StopReason::Converged, "the line search stalled near the optimum");
    if (stalled >= 3) return finish(StopReason::Converged, "the line search made no progress for 3 iterations");
  }
  return finish(StopReason::MaxIterations, "max_iterations reached");
}

// The options of a level `step_scale` times the finest's: longer steps, a coarser epsilon.
inline NdtOptions scaled(NdtOptions o, double step_scale) {
  o.step_size *= step_scale;
  o.trans_epsilon *= step_scale;
  return o;
}

// What no iteration can start from - an empty source (`no_source`), a map without distributions
// (`no_map`), a guess that is not finite - gives a result with the reason and the guess as pose;
// anything else is newton_ascent's.
template <class Evaluate>
NdtResult checked_ascent(const NdtOptions& o, bool planar, std::size_t source_size, bool map_empty,
                         std::string_view no_source, std::string_view no_map, const Eigen::Isometry3d& guess,
                         Evaluate&& evaluate) {
  std::string_view invalid;
  if (source_size == 0) invalid = no_source;
  else if (map_empty) invalid = no_map;
  else if (!guess.matrix().allFinite()) invalid = "the initial guess is not finite";
  if (invalid.empty()) return newton_ascent(o, planar, source_size, guess, std::forward<Evaluate>(evaluate));
  NdtResult r;
  r.pose = guess;
  r.source_points = source_size;
  r.reason = StopReason::InvalidInput;
  r.message = invalid;
  return r;
}

}  // namespace ndtloc::detail
