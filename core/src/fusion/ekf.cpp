// The extended Kalman filter over robot_localization's state.
#include "kalman_steps.hpp"
#include "ndtloc/core/fusion/motion_model.hpp"

namespace ndtloc::fusion {

void ekf_predict(FilterState& s, double dt, const StateMatrix& q) {
  const StateMatrix f = motion_jacobian(s.x, dt);
  s.x = predict_state(s.x, dt);
  s.P = f * s.P * f.transpose() + q * dt;
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
}

CorrectResult ekf_correct(FilterState& s, const Measurement& m, double* squared_distance) {
  detail::Selection sel;
  if (!detail::select(m, sel)) return CorrectResult::Invalid;
  const int k = sel.size;
  if (k == 0) return CorrectResult::Empty;

  detail::GainMatrix pht(kStateSize, k);  // P H'
  detail::SubMatrix hpht(k, k);
  detail::SubVector innovation(k);
  for (int a = 0; a < k; ++a) {
    pht.col(a) = s.P.col(sel.index[a]);
    innovation(a) = sel.z(a) - s.x(sel.index[a]);
    if (is_angle(sel.index[a])) innovation(a) = wrap_angle(innovation(a));
  }
  for (int a = 0; a < k; ++a)
    for (int b = 0; b < k; ++b) hpht(a, b) = pht(sel.index[a], b);
  const Eigen::LLT<detail::SubMatrix> s_llt(hpht + sel.R);  // S = H P H' + R
  if (s_llt.info() != Eigen::Success) return CorrectResult::Invalid;

  const double d2 = innovation.dot(s_llt.solve(innovation));
  if (squared_distance) *squared_distance = d2;
  if (!m.gate.accepts(d2, k)) return CorrectResult::Rejected;

  const detail::GainMatrix gain = s_llt.solve(pht.transpose()).transpose();  // K = P H' S^-1
  s.x += gain * innovation;
  StateMatrix a = StateMatrix::Identity();  // I - K H
  for (int j = 0; j < k; ++j) a.col(sel.index[j]) -= gain.col(j);
  s.P = a * s.P * a.transpose() + gain * sel.R * gain.transpose();
  s.P = 0.5 * (s.P + s.P.transpose()).eval();
  wrap_angles(s.x);
  return CorrectResult::Fused;
}

}  // namespace ndtloc::fusion
