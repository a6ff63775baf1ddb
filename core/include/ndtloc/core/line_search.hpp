// More–Thuente line search (Moré & Thuente 1994, "Line search algorithms with guaranteed sufficient
// decrease"), in the form of MINPACK-2's dcsrch/dcstep: finds a step satisfying the strong Wolfe
// conditions f(a) <= f(0) + ftol a f'(0) and |f'(a)| <= gtol |f'(0)| for a function to minimise.
#pragma once

namespace ndtloc {

struct LineSearchOptions {
  double ftol = 1e-4;  // sufficient decrease (mu)
  double gtol = 0.9;   // curvature (nu)
  double xtol = 1e-6;  // relative width of the bracket below which the search gives up
  double step_min = 0.0;
  double step_max = 0.1;
  int max_evaluations = 10;
};

struct LineSearchSample {
  double f = 0;   // value at the step
  double df = 0;  // derivative along the search direction at the step
};

struct LineSearchResult {
  double step = 0;
  int evaluations = 0;
  bool wolfe = false;  // both conditions hold at `step`
};

// eval(a) returns f and f' at step a (and may remember whatever else it computed there). The search
// starts at `step`, given f(0) and f'(0) < 0. The last call of eval is always at the returned step.
template <class Eval>
LineSearchResult more_thuente(Eval&& eval, double step, LineSearchSample at0, const LineSearchOptions& o);

namespace detail {
// One safeguarded step of the interval update (dcstep): updates the bracket [stx, sty] with the
// trial (stp, fp, dp) and returns the next trial step.
double more_thuente_step(double& stx, double& fx, double& dx, double& sty, double& fy, double& dy, double stp,
                         double fp, double dp, bool& bracketed, double stpmin, double stpmax);
}  // namespace detail

template <class Eval>
LineSearchResult more_thuente(Eval&& eval, double step, LineSearchSample at0, const LineSearchOptions& o) {
  LineSearchResult r;
  const double finit = at0.f, ginit = at0.df, gtest = o.ftol * ginit;
  double width = o.step_max - o.step_min, width1 = 2 * width;
  bool bracketed = false;
  int stage = 1;
  double stx = 0, fx = finit, gx = ginit, sty = 0, fy = finit, gy = ginit;
  double stmin = 0, stmax = step + 4.0 * step;
  double stp = step < o.step_min ? o.step_min : (step > o.step_max ? o.step_max : step);
  double best_step = 0;
  for (;;) {
    const LineSearchSample s = eval(stp);
    ++r.evaluations;
    best_step = stp;
    const double f = s.f, g = s.df;
    const double ftest = finit + stp * gtest;
    if (stage == 1 && f <= ftest && g >= 0) stage = 2;
    if (f <= ftest && (g < 0 ? -g : g) <= o.gtol * -ginit) {
      r.wolfe = true;
      break;
    }
    if ((bracketed && (stp <= stmin || stp >= stmax)) || (bracketed && stmax - stmin <= o.xtol * stmax) ||
        (stp == o.step_max && f <= ftest && g <= gtest) || (stp == o.step_min && (f > ftest || g >= gtest)) ||
        r.evaluations >= o.max_evaluations)
      break;
    if (stage == 1 && f <= fx && f > ftest) {
      // The modified function psi(a) = f(a) - f(0) - ftol a f'(0) until a decrease step is found.
      double fm = f - stp * gtest, fxm = fx - stx * gtest, fym = fy - sty * gtest;
      double gm = g - gtest, gxm = gx - gtest, gym = gy - gtest;
      stp = detail::more_thuente_step(stx, fxm, gxm, sty, fym, gym, stp, fm, gm, bracketed, stmin, stmax);
      fx = fxm + stx * gtest, fy = fym + sty * gtest, gx = gxm + gtest, gy = gym + gtest;
    } else {
      stp = detail::more_thuente_step(stx, fx, gx, sty, fy, gy, stp, f, g, bracketed, stmin, stmax);
    }
    if (bracketed) {
      if ((sty > stx ? sty - stx : stx - sty) >= 0.66 * width1) stp = stx + 0.5 * (sty - stx);
      width1 = width;
      width = sty > stx ? sty - stx : stx - sty;
      stmin = stx < sty ? stx : sty;
      stmax = stx < sty ? sty : stx;
    } else {
      stmin = stp + 1.1 * (stp - stx);
      stmax = stp + 4.0 * (stp - stx);
    }
    stp = stp < o.step_min ? o.step_min : (stp > o.step_max ? o.step_max : stp);
    if ((bracketed && (stp <= stmin || stp >= stmax)) || (bracketed && stmax - stmin <= o.xtol * stmax)) stp = stx;
    if (stp == best_step) break;  // no progress possible; the last evaluation already is at stp
  }
  r.step = best_step;
  return r;
}

}  // namespace ndtloc
