// The control laws of core/controllers: FINTSC, NTSMC, conventional synergetic, and
// the manual µ schedule. Equations are in the headers.
#include <algorithm>
#include <array>
#include <cmath>

#include "syntune/core/controllers/controller.hpp"
#include "syntune/core/controllers/fintsc.hpp"
#include "syntune/core/controllers/fintsc_nth.hpp"
#include "syntune/core/controllers/mu_schedule.hpp"
#include "syntune/core/controllers/ntsmc.hpp"
#include "syntune/core/controllers/synergetic.hpp"
#include "syntune/core/controllers/synergetic_manifold.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/core/math/sig.hpp"
#include "syntune/core/validation.hpp"

namespace syntune {

int Controller::state_count() const {
  int n = 0;
  for (const auto& law : laws) n += law->state_count();
  return n;
}

ManualMu::ManualMu(double value) : value_(value) {
  require_in(value, Range::positive(), "mu", "value");
}

// ---------------------------------------------------------------- FINTSC
void FintscGains::validate(const Location& context) const {
  require_in(c1, Range::non_negative(), context, "c1");
  require_in(c2, Range::positive(), context, "c2");
  require_in(alpha1, Range::open(1.0, 2.0), context, "alpha1");
  require_in(nu_over_rho, Range::open(1.0, 2.0), context, "nu_over_rho");
  require_in(eta_d, Range{}, context, "eta_d");
  require_in(epsilon_s, Range::non_negative(), context, "epsilon_s");
}

Fintsc::Fintsc(FintscGains gains, std::shared_ptr<const MuSchedule> mu)
    : gains_(gains), alpha2_(gains.alpha2()), q_(1.0 / gains.nu_over_rho), mu_(std::move(mu)) {
  gains_.validate("fintsc");
  if (!mu_) throw InputError("fintsc: a mu schedule is required");
}

std::span<const std::string_view> Fintsc::signal_names() const {
  static constexpr std::array<std::string_view, 6> names = {"S",  "Sdot",          "psi",
                                                            "mu", "psidot_target", "guard"};
  return names;
}

std::optional<DesignPolynomials> Fintsc::design_polynomials() const {
  FintscNGains g;
  g.c = {gains_.c1, gains_.c2};
  return syntune::design_polynomials(g);
}

void Fintsc::check_order(int n) const {
  if (n != 2) {
    throw InputError("fintsc (eq. (7)) is defined for channels of relative degree 2, got " +
                     std::to_string(n));
  }
}

double Fintsc::demand(const ChannelSignals& in, const double* z, double* zdot, double* signals,
                      LawEvents& events) const {
  const double e = in.e[0], de = in.e[1];
  const FintscGains& g = gains_;
  const AbsPowers pe = abs_pow_pair(e, alpha2_);     // |e|^α2, |e|^(α2−1)
  const AbsPowers pde = abs_pow_pair(de, g.alpha1);  // |ė|^α1, |ė|^(α1−1)
  const double w = g.c1 * std::copysign(pde.pow_a, de) + g.c2 * std::copysign(pe.pow_a, e);
  const double S = e + z[0];
  const double Sdot = de + w;
  const ManifoldTarget target = synergetic_target(S, Sdot, *mu_, in, q_, g.epsilon_s, events);
  events.guard_hits += target.guarded;
  // S̈ = (1 + c1α1|ė|^(α1−1))·ë + c2α2|e|^(α2−1)·ė  solved for ë
  const double edd = (target.Sdd - g.c2 * alpha2_ * pe.pow_a_minus_1 * de) /
                     (1.0 + g.c1 * g.alpha1 * pde.pow_a_minus_1);
  zdot[0] = w;
  target.log(signals, S, Sdot, target.guarded);
  return in.yd[2] + edd - g.eta_d;
}

// ---------------------------------------------------------------- NTSMC
void NtsmcGains::validate(const Location& context) const {
  require_in(beta, Range::positive(), context, "beta");
  require_in(p_over_q, Range::open(1.0, 2.0), context, "p_over_q");
  require_in(eta, Range::non_negative(), context, "eta");
  require_in(eta_d, Range::non_negative(), context, "eta_d");
  require_in(phi, Range::positive(), context, "phi");
  require_in(beta3, Range::positive(), context, "beta3");
  require_in(p3_over_q3, Range::open(1.0, 2.0), context, "p3_over_q3");
  require_in(epsilon, Range::positive(), context, "epsilon");
}

Ntsmc::Ntsmc(NtsmcGains gains, int order) : gains_(gains), order_(order) {
  gains_.validate("ntsmc");
  check_order(order);
}

std::span<const std::string_view> Ntsmc::signal_names() const {
  static constexpr std::array<std::string_view, 1> names = {"s"};
  return names;
}

void Ntsmc::check_order(int n) const {
  if (n != 2 && n != 3) {
    throw InputError("ntsmc is defined for channels of relative degree 2 or 3, got " +
                     std::to_string(n));
  }
  if (n != order_) {
    throw InputError("ntsmc was built for relative degree " + std::to_string(order_) +
                     ", the channel has " + std::to_string(n));
  }
}

double Ntsmc::demand(const ChannelSignals& in, const double*, double*, double* signals,
                     LawEvents& events) const {
  const NtsmcGains& g = gains_;
  const double e = in.e[0], de = in.e[1];
  const double r = g.p_over_q;
  double s = e + sig(de, r) / g.beta;
  if (order_ == 3) s += sig(in.e[2], g.p3_over_q3) / g.beta3;
  double sw = 0.0;
  switch (g.switching) {
    case SwitchFunction::sign:
      sw = sign(s);
      break;
    case SwitchFunction::sat:
      sw = sat(s / g.phi);
      break;
    case SwitchFunction::tanh:
      sw = std::tanh(s / g.phi);
      break;
  }
  signals[0] = s;
  if (order_ == 2) return in.yd[2] - g.beta / r * sig(de, 2.0 - r) - (g.eta_d + g.eta) * sw;
  const double dde = in.e[2], r3 = g.p3_over_q3;
  double coef = r3 / g.beta3 * std::pow(std::abs(dde), r3 - 1.0);
  if (coef < g.epsilon) {
    coef = g.epsilon;
    ++events.guard_hits;
  }
  const double drift = de + r / g.beta * std::pow(std::abs(de), r - 1.0) * dde;
  return in.yd[3] - drift / coef - (g.eta_d + g.eta) * sw;
}

// ---------------------------------------------------------------- synergetic
void SynergeticGains::validate(const Location& context) const {
  require_in(lambda, Range::positive(), context, "lambda");
  require_in(T, Range::positive(), context, "T");
}

Synergetic::Synergetic(SynergeticGains gains, int order) : gains_(gains), order_(order) {
  gains_.validate("synergetic");
  if (order < 1 || order > kMaxOrder) {
    throw InputError("synergetic: relative degree " + std::to_string(order) + " not supported");
  }
  // binomial weights of (d/dt + λ)^(n−1)
  const int m = order - 1;
  double binom = 1.0;
  weights_.assign(order, 0.0);
  for (int k = 0; k <= m; ++k) {
    weights_[k] = binom * std::pow(gains_.lambda, m - k);
    binom = binom * (m - k) / (k + 1);
  }
}

std::span<const std::string_view> Synergetic::signal_names() const {
  static constexpr std::array<std::string_view, 1> names = {"psi"};
  return names;
}

void Synergetic::check_order(int n) const {
  if (n != order_) {
    throw InputError("synergetic was built for relative degree " + std::to_string(order_) +
                     ", the channel has " + std::to_string(n));
  }
}

double Synergetic::demand(const ChannelSignals& in, const double*, double*, double* signals,
                          LawEvents&) const {
  const int n = order_;
  double psi = 0.0, drift = 0.0;
  for (int k = 0; k < n; ++k) psi += weights_[k] * in.e[k];
  for (int k = 0; k + 1 < n; ++k) drift += weights_[k] * in.e[k + 1];
  signals[0] = psi;
  return in.yd[n] - drift - psi / gains_.T;
}

}  // namespace syntune
