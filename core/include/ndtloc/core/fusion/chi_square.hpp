// The Mahalanobis gate's threshold. robot_localization states `*_rejection_threshold` in sigmas and
// compares the squared distance with sigmas^2 whatever the dimension, which rejects far too much of
// a good 6-D pose (3 sigma: 35 % of them, against 0.27 % in 1-D). Here n sigmas means the 1-D
// two-sided probability of n sigmas, and the squared distance of a k-dimensional innovation is
// compared with the chi-square quantile of that probability for k degrees of freedom.
#pragma once

namespace ndtloc::fusion {

// P(X <= x) for X ~ chi-square with `dof` degrees of freedom.
double chi_square_cdf(double x, int dof);

// The x with chi_square_cdf(x, dof) = p, 0 <= p < 1; infinity for p >= 1.
double chi_square_quantile(double p, int dof);

// The probability of |N(0,1)| < sigmas: 0.6827 for 1, 0.9973 for 3; 1 for infinity.
double sigma_probability(double sigmas);

// Squared-distance thresholds for 1..15 dimensions from a threshold in sigmas (infinite: no gate).
struct MahalanobisGate {
  double squared[16] = {};
  static MahalanobisGate from_sigmas(double sigmas);
  bool accepts(double squared_distance, int dimension) const { return squared_distance < squared[dimension]; }
};

}  // namespace ndtloc::fusion
