// The two filters' predict and correct steps over the 15-state model (motion_model.hpp), as free
// functions on a FilterState: the EKF linearizes the model (analytic Jacobian), the UKF pushes 2n+1
// sigma points through it. A measurement observes a subset of the state directly (H selects it),
// as every robot_localization input does once it is in the filter's frames.
#pragma once

#include <cstdint>
#include <limits>

#include "ndtloc/core/fusion/chi_square.hpp"
#include "ndtloc/core/fusion/fusion_state.hpp"

namespace ndtloc::fusion {

enum class FilterType : std::uint8_t { Ekf, Ukf };

// One input's reading, in the filter's frames: the state variables `mask` selects, their covariance
// (the rows and columns of those variables), at `stamp`.
struct Measurement {
  double stamp = 0;
  StateVector z = StateVector::Zero();
  StateMatrix R = StateMatrix::Zero();
  UpdateMask mask{};
  MahalanobisGate gate = MahalanobisGate::from_sigmas(std::numeric_limits<double>::infinity());
  int source = 0;  // which input, for the estimator's counters
};

enum class CorrectResult : std::uint8_t {
  Fused,
  Rejected,  // outside the Mahalanobis gate
  Empty,     // no finite value among the selected ones
  Invalid,   // a covariance that is not finite, or an innovation covariance that is not positive definite
};

struct UkfParameters {
  double alpha = 0.001, kappa = 0.0, beta = 2.0;  // robot_localization's defaults
};
// The unscented transform's weights for the 15-state (Wan and van der Merwe's scaled sigma points).
struct UkfWeights {
  double spread2 = 0;             // n + lambda: sigma points at +-sqrt(spread2 P)
  double mean0 = 0, cov0 = 0, w = 0;  // centre weights (mean, covariance), the others' weight
  static UkfWeights from(const UkfParameters& p);
};

// P <- F P F' + Q dt; x <- f(x, dt). `q` is the process noise per second.
void ekf_predict(FilterState& s, double dt, const StateMatrix& q);
// Kalman gain K = P H' (H P H' + R)^-1, the Joseph-form covariance (I - K H) P (I - K H)' + K R K'.
// `squared_distance` (if given) receives the innovation's squared Mahalanobis distance.
CorrectResult ekf_correct(FilterState& s, const Measurement& m, double* squared_distance = nullptr);

void ukf_predict(FilterState& s, double dt, const StateMatrix& q, const UkfWeights& w);
CorrectResult ukf_correct(FilterState& s, const Measurement& m, const UkfWeights& w, double* squared_distance = nullptr);

}  // namespace ndtloc::fusion
