#include "syntune/core/controllers/fintsc_nth.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "syntune/core/controllers/synergetic_manifold.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/core/math/sig.hpp"
#include "syntune/core/validation.hpp"

namespace syntune {

std::vector<double> FintscNGains::alphas(const Location& context) const {
  std::vector<double> a{alpha1};
  for (int i = 1; i < order(); ++i) a.push_back(a.back() / (2.0 - a.back()));
  // eq. (4) asks only 1 < α1 < 2 of a second-order surface (α2 may exceed 2); section
  // 2.1.2 asks 1 < αi < 2 of every αi for n ≥ 3
  const std::size_t checked = order() == 2 ? 1 : a.size();
  for (std::size_t i = 0; i < checked; ++i) {
    if (!(a[i] > 1.0 && a[i] < 2.0)) {
      std::ostringstream os;
      os << alpha1 << " gives alpha" << i + 1 << " = " << a[i]
         << " outside (1, 2) (alpha_i = alpha_(i-1)/(2 - alpha_(i-1)), n = " << order()
         << "); choose alpha1 closer to 1";
      throw InputError(context.key("alpha1"), os.str(), InputError::Form::equals);
    }
  }
  return a;
}

void FintscNGains::validate(const Location& context) const {
  if (order() < 2 || order() > kMaxOrder) {
    throw InputError(context.key("c"),
                     "needs between 2 and " + std::to_string(kMaxOrder) + " coefficients, got " +
                         std::to_string(order()),
                     InputError::Form::phrase);
  }
  for (std::size_t i = 0; i < c.size(); ++i) {
    require_in(c[i], Range::non_negative(), context, "c[" + std::to_string(i) + "]");
  }
  require_in(c.back(), Range::positive(), context, "c[" + std::to_string(c.size() - 1) + "]");
  require_in(alpha1, Range::open(1.0, 2.0), context, "alpha1");
  alphas(context);
  require_in(nu_over_rho, Range::open(1.0, 2.0), context, "nu_over_rho");
  require_in(eta_d, Range{}, context, "eta_d");
  require_in(epsilon_s, Range::non_negative(), context, "epsilon_s");
  require_in(epsilon_g, Range::positive(), context, "epsilon_g");
}

DesignPolynomials design_polynomials(const FintscNGains& g) {
  const int n = g.order();
  DesignPolynomials p;
  p.paper.push_back(1.0);
  for (double ci : g.c) p.paper.push_back(ci);
  if (g.form == SurfaceForm::nonsingular) {
    p.manifold = g.c;  // (1 + c1) r^(n−1) + c2 r^(n−2) + … + cn
    p.manifold[0] += 1.0;
  } else {
    p.manifold = g.c;  // c1 r^(n−1) + … + (c(n−1) + 1) r + cn
    p.manifold[n - 2] += 1.0;
  }
  return p;
}

FintscN::FintscN(FintscNGains gains, std::shared_ptr<const MuSchedule> mu)
    : gains_(std::move(gains)), q_(1.0 / gains_.nu_over_rho), mu_(std::move(mu)) {
  gains_.validate("fintsc");
  alpha_ = gains_.alphas("fintsc");
  if (!mu_) throw InputError("fintsc: a mu schedule is required");
}

std::span<const std::string_view> FintscN::signal_names() const {
  static constexpr std::array<std::string_view, 7> names = {
      "S", "Sdot", "psi", "mu", "psidot_target", "guard", "g"};
  return names;
}

std::optional<DesignPolynomials> FintscN::design_polynomials() const {
  return syntune::design_polynomials(gains_);
}

void FintscN::check_order(int n) const {
  if (n != gains_.order()) {
    throw InputError("fintsc has " + std::to_string(gains_.order()) +
                     " coefficients c; the channel has relative degree " + std::to_string(n));
  }
}

double FintscN::demand(const ChannelSignals& in, const double* z, double* zdot, double* signals,
                       LawEvents& events) const {
  const FintscNGains& g = gains_;
  const int n = g.order();
  const double* e = in.e;  // e[k] = e^(k), k = 0..n−1
  // w and S̈'s state part A; term i uses e^(n−i)
  double w = 0.0, A = 0.0, pow_top = 0.0;
  for (int i = 1; i <= n; ++i) {
    const double x = e[n - i];
    const AbsPowers p = abs_pow_pair(x, alpha_[i - 1]);
    w += g.c[i - 1] * std::copysign(p.pow_a, x);
    if (i == 1) {
      pow_top = p.pow_a_minus_1;  // |e^(n−1)|^(α1−1)
    } else {
      A += g.c[i - 1] * alpha_[i - 1] * p.pow_a_minus_1 * e[n - i + 1];
    }
  }
  double S = 0.0, Sdot = 0.0, coef = 0.0;
  switch (g.form) {
    case SurfaceForm::exact:
      S = e[0] + z[0];
      Sdot = e[1] + w;
      if (n >= 3) A += e[2];
      coef = (n == 2 ? 1.0 : 0.0) + g.c[0] * g.alpha1 * pow_top;
      break;
    case SurfaceForm::paper:
      S = e[0] + z[0];
      Sdot = e[1] + w;
      if (n >= 3) A += e[2];
      coef = g.c[0] * g.alpha1;
      break;
    case SurfaceForm::nonsingular:
      S = e[n - 2] + z[0];
      Sdot = e[n - 1] + w;
      coef = 1.0 + g.c[0] * g.alpha1 * pow_top;
      break;
  }
  bool guarded = false;
  if (coef < g.epsilon_g) {
    coef = g.epsilon_g;
    guarded = true;
  }
  const ManifoldTarget target = synergetic_target(S, Sdot, *mu_, in, q_, g.epsilon_s, events);
  guarded |= target.guarded;
  events.guard_hits += guarded;
  const double en = (target.Sdd - A) / coef;
  zdot[0] = w;
  target.log(signals, S, Sdot, guarded);
  signals[6] = coef;
  return in.yd[n] + en - g.eta_d;
}

}  // namespace syntune
