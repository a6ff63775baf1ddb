// The unscented Kalman filter over robot_localization's state: 2n+1 sigma points (n = 15) through
// the process model; angles averaged as offsets from the centre point so that +-pi does not split them.
#include <Eigen/Eigenvalues>

#include "kalman_steps.hpp"
#include "ndtloc/core/fusion/motion_model.hpp"

namespace ndtloc::fusion {
namespace {

constexpr int kSigmaPoints = 2 * kStateSize + 1;
using SigmaPoints = Eigen::Matrix<double, kStateSize, kSigmaPoints>;

// a - b with angle components wrapped.
StateVector difference(const StateVector& a, const StateVector& b) {
  StateVector d = a - b;
  for (int i : {kRoll, kPitch, kYaw}) d(i) = wrap_angle(d(i));
  return d;
}

// x and x +- the columns of sqrt(spread2 P). Cholesky where P is positive definite; otherwise
// the square root of P's non-negative eigen-part, so that a P worn to semi-definite still works.
SigmaPoints sigma_points(const FilterState& s, const UkfWeights& w) {
  StateMatrix root;
  const Eigen::LLT<StateMatrix> llt(s.P * w.spread2);
  if (llt.info() == Eigen::Success) {
    root = llt.matrixL();
  } else {
    const Eigen::SelfAdjointEigenSolver<StateMatrix> eig(s.P * w.spread2);
    root = eig.eigenvectors() * eig.eigenvalues().cwiseMax(0.0).cwiseSqrt().asDiagonal();
  }
  SigmaPoints points;
  points.col(0) = s.x;
  for (int i = 0; i < kStateSize; ++i) {
    points.col(1 + i) = s.x + root.col(i);
    points.col(1 + kStateSize + i) = s.x - root.col(i);
  }
  return points;
}

StateVector weighted_mean(const SigmaPoints& points, const UkfWeights& w) {
  StateVector offset = StateVector::Zero();
  for (int i = 1; i < kSigmaPoints; ++i) offset += w.w * difference(points.col(i), points.col(0));
  StateVector mean = points.col(0) + offset;  // the weights sum to 1
  wrap_angles(mean);
  return mean;
}

}  // namespace

UkfWeights UkfWeights::from(const UkfParameters& p) {
  const double n = kStateSize;
  const double lambda = p.alpha * p.alpha * (n + p.kappa) - n;
  UkfWeights w;
  w.spread2 = n + lambda;
  w.mean0 = lambda / w.spread2;
  w.cov0 = w.mean0 + (1 - p.alpha * p.alpha + p.beta);
  w.w = 1 / (2 * w.spread2);
  return w;
}

void ukf_predict(FilterState& s, double dt, const StateMatrix& q, const UkfWeights& w) {
  SigmaPoints points = sigma_points(s, w);
  for (int i = 0; i < kSigmaPoints; ++i) points.col(i) = predict_state(points.col(i), dt);
  s.x = weighted_mean(points, w);
  StateMatrix p = q * dt;
  for (int i = 0; i < kSigmaPoints; ++i) {
    const StateVector d = difference(points.col(i), s.x);
    p.noalias() += (i == 0 ? w.cov0 : w.w) * d * d.transpose();
  }
  s.P = 0.5 * (p + p.transpose());
}

CorrectResult ukf_correct(FilterState& s, const Measurement& m, const UkfWeights& w, double* squared_distance) {
  detail::Selection sel;
  if (!detail::select(m, sel)) return CorrectResult::Invalid;
  const int k = sel.size;
  if (k == 0) return CorrectResult::Empty;

  // Sigma points of the current estimate, and the measurement each one predicts (H selects).
  const SigmaPoints points = sigma_points(s, w);
  detail::SubMatrix innovation_cov = sel.R;                // S
  detail::GainMatrix cross = detail::GainMatrix::Zero(kStateSize, k);  // Pxz
  detail::SubVector predicted(k), dz(k);
  for (int a = 0; a < k; ++a) predicted(a) = points(sel.index[a], 0);
  // z-hat as the centre plus weighted offsets (angles wrapped), as the state mean.
  detail::SubVector offset = detail::SubVector::Zero(k);
  for (int i = 1; i < kSigmaPoints; ++i)
    for (int a = 0; a < k; ++a) {
      const int j = sel.index[a];
      const double d = points(j, i) - points(j, 0);
      offset(a) += w.w * (is_angle(j) ? wrap_angle(d) : d);
    }
  predicted += offset;
  for (int i = 0; i < kSigmaPoints; ++i) {
    const double weight = i == 0 ? w.cov0 : w.w;
    for (int a = 0; a < k; ++a) {
      const int j = sel.index[a];
      dz(a) = points(j, i) - predicted(a);
      if (is_angle(j)) dz(a) = wrap_angle(dz(a));
    }
    innovation_cov.noalias() += weight * dz * dz.transpose();
    cross.noalias() += weight * difference(points.col(i), s.x) * dz.transpose();
  }
  detail::SubVector innovation = sel.z - predicted;
  for (int a = 0; a < k; ++a)
    if (is_angle(sel.index[a])) innovation(a) = wrap_angle(innovation(a));

  const Eigen::LLT<detail::SubMatrix> s_llt(innovation_cov);
  if (s_llt.info() != Eigen::Success) return CorrectResult::Invalid;
  const double d2 = innovation.dot(s_llt.solve(innovation));
  if (squared_distance) *squared_distance = d2;
  if (!m.gate.accepts(d2, k)) return CorrectResult::Rejected;

  const detail::GainMatrix gain = s_llt.solve(cross.transpose()).transpose();  // K = Pxz S^-1
  s.x += gain * innovation;
  s.P -= gain * innovation_cov * gain.transpose();
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
  wrap_angles(s.x);
  return CorrectResult::Fused;
}

}  // namespace ndtloc::fusion
