#pragma once
// Adaptive Dormand–Prince 5(4) (Dormand & Prince 1980; Hairer, Nørsett, Wanner,
// "Solving ODEs I", Table II.5.2) over one interval [t0, t1].
//
// The 5th-order solution is propagated; the embedded 4th-order one estimates the error
//   err = sqrt( mean_i ( (x5_i − x4_i) / (atol + rtol·max(|x_i|, |x5_i|)) )² ),
// a step is accepted when err ≤ 1, and the next step is h·clamp(0.9·err^(−1/5), 0.2, 5).
#include <algorithm>
#include <cmath>

#include "syntune/core/types.hpp"

namespace syntune {

struct DormandPrinceOptions {
  double rtol = 1e-8;       ///< relative tolerance, > 0
  double atol = 1e-10;      ///< absolute tolerance, > 0
  long max_steps = 100000;  ///< per interval; more means the run is stuck
};

/// Why dormand_prince_advance could not reach t1 (for the divergence reason).
enum class DormandPrinceFailure { none, max_steps, non_finite_error, step_collapsed };

struct DormandPrinceStats {
  long accepted = 0;
  long rejected = 0;
  DormandPrinceFailure failure = DormandPrinceFailure::none;
};

/// Advances x from t0 to t1. `h` is the first trial step (updated to the last good
/// one, for the next interval). Returns false if max_steps was exceeded or the step
/// became non-finite or smaller than 1e-14·(t1 − t0).
template <class F>
bool dormand_prince_advance(F&& f, double t0, double t1, StateVector& x, double& h,
                            const DormandPrinceOptions& opt, DormandPrinceStats& stats) {
  constexpr double a21 = 1.0 / 5;
  constexpr double a31 = 3.0 / 40, a32 = 9.0 / 40;
  constexpr double a41 = 44.0 / 45, a42 = -56.0 / 15, a43 = 32.0 / 9;
  constexpr double a51 = 19372.0 / 6561, a52 = -25360.0 / 2187, a53 = 64448.0 / 6561,
                   a54 = -212.0 / 729;
  constexpr double a61 = 9017.0 / 3168, a62 = -355.0 / 33, a63 = 46732.0 / 5247, a64 = 49.0 / 176,
                   a65 = -5103.0 / 18656;
  constexpr double b1 = 35.0 / 384, b3 = 500.0 / 1113, b4 = 125.0 / 192, b5 = -2187.0 / 6784,
                   b6 = 11.0 / 84;
  // b − b* (5th minus 4th order weights)
  constexpr double e1 = 71.0 / 57600, e3 = -71.0 / 16695, e4 = 71.0 / 1920, e5 = -17253.0 / 339200,
                   e6 = 22.0 / 525, e7 = -1.0 / 40;

  const Eigen::Index n = x.size();
  StateVector k1(n), k2(n), k3(n), k4(n), k5(n), k6(n), k7(n), xs(n), x5(n);
  const double span = t1 - t0;
  double t = t0;
  if (!(h > 0.0) || !std::isfinite(h)) h = span;
  f(t, x, k1);
  long steps = 0;
  while (t < t1) {
    if (++steps > opt.max_steps) {
      stats.failure = DormandPrinceFailure::max_steps;
      return false;
    }
    const bool last = t + h >= t1 - 1e-12 * span;
    const double hs = last ? t1 - t : h;
    xs = x + hs * a21 * k1;
    f(t + hs / 5, xs, k2);
    xs = x + hs * (a31 * k1 + a32 * k2);
    f(t + 3 * hs / 10, xs, k3);
    xs = x + hs * (a41 * k1 + a42 * k2 + a43 * k3);
    f(t + 4 * hs / 5, xs, k4);
    xs = x + hs * (a51 * k1 + a52 * k2 + a53 * k3 + a54 * k4);
    f(t + 8 * hs / 9, xs, k5);
    xs = x + hs * (a61 * k1 + a62 * k2 + a63 * k3 + a64 * k4 + a65 * k5);
    f(t + hs, xs, k6);
    x5 = x + hs * (b1 * k1 + b3 * k3 + b4 * k4 + b5 * k5 + b6 * k6);
    f(t + hs, x5, k7);
    double err2 = 0.0;
    for (Eigen::Index i = 0; i < n; ++i) {
      const double d =
          hs * (e1 * k1[i] + e3 * k3[i] + e4 * k4[i] + e5 * k5[i] + e6 * k6[i] + e7 * k7[i]);
      const double scale = opt.atol + opt.rtol * std::max(std::abs(x[i]), std::abs(x5[i]));
      err2 += (d / scale) * (d / scale);
    }
    const double err = std::sqrt(err2 / static_cast<double>(std::max<Eigen::Index>(n, 1)));
    if (!std::isfinite(err)) {
      stats.failure = DormandPrinceFailure::non_finite_error;
      return false;
    }
    const double factor = std::clamp(0.9 * std::pow(std::max(err, 1e-10), -0.2), 0.2, 5.0);
    if (err <= 1.0) {
      t = last ? t1 : t + hs;
      x = x5;
      k1 = k7;  // first-same-as-last
      ++stats.accepted;
      if (!last)
        h = hs * factor;
      else
        h = std::max(h, hs * factor);
    } else {
      ++stats.rejected;
      h = hs * factor;
      if (h < 1e-14 * span) {
        stats.failure = DormandPrinceFailure::step_collapsed;
        return false;
      }
    }
  }
  return true;
}

}  // namespace syntune
