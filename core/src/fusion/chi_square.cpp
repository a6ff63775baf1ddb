#include "ndtloc/core/fusion/chi_square.hpp"

#include <cmath>
#include <limits>

namespace ndtloc::fusion {
namespace {

// The regularized lower incomplete gamma function P(a, x): its power series below a + 1, the
// continued fraction of Q = 1 - P above (Lentz's method), each converging fast on its side.
double gamma_p(double a, double x) {
  if (x <= 0) return 0;
  const double log_prefix = a * std::log(x) - x - std::lgamma(a);
  if (x < a + 1) {
    double term = 1 / a, sum = term;
    for (int n = 1; n < 500 && std::abs(term) > std::abs(sum) * 1e-16; ++n) sum += term *= x / (a + n);
    return sum * std::exp(log_prefix);
  }
  constexpr double tiny = 1e-300;
  double b = x + 1 - a, c = 1 / tiny, d = 1 / b, h = d;
  for (int n = 1; n < 500; ++n) {
    const double an = -n * (n - a);
    b += 2;
    d = an * d + b;
    if (std::abs(d) < tiny) d = tiny;
    c = b + an / c;
    if (std::abs(c) < tiny) c = tiny;
    d = 1 / d;
    const double step = d * c;
    h *= step;
    if (std::abs(step - 1) < 1e-16) break;
  }
  return 1 - std::exp(log_prefix) * h;
}

}  // namespace

double chi_square_cdf(double x, int dof) { return gamma_p(0.5 * dof, 0.5 * x); }

double chi_square_quantile(double p, int dof) {
  if (p <= 0) return 0;
  if (p >= 1) return std::numeric_limits<double>::infinity();
  // Bisection on a bracket that doubles until it holds p: the CDF is monotone, and this runs when
  // a filter is configured, not per measurement.
  double lo = 0, hi = dof + 10.0;
  while (chi_square_cdf(hi, dof) < p && hi < 1e12) lo = hi, hi *= 2;
  for (int i = 0; i < 200 && hi - lo > 1e-12 * hi; ++i) {
    const double mid = 0.5 * (lo + hi);
    (chi_square_cdf(mid, dof) < p ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

double sigma_probability(double sigmas) {
  if (!(sigmas > 0)) return 0;
  return std::isinf(sigmas) ? 1.0 : std::erf(sigmas / std::sqrt(2.0));
}

MahalanobisGate MahalanobisGate::from_sigmas(double sigmas) {
  MahalanobisGate gate;
  const double p = sigma_probability(sigmas);
  // robot_localization's default threshold is the largest double: no gate. So is any threshold
  // whose probability rounds to 1 (over ~8.3 sigmas).
  gate.squared[0] = std::numeric_limits<double>::infinity();
  for (int k = 1; k <= 15; ++k) gate.squared[k] = chi_square_quantile(p, k);
  return gate;
}

}  // namespace ndtloc::fusion
