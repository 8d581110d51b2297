#pragma once
// FINTSC for a second-order channel: finite integral non-singular terminal synergetic
// control, eq. (4)-(7) of the paper as derived in the errata notes.
//
//   w  = c1·sig(ė, α1) + c2·sig(e, α2),          α2 = α1/(2 − α1),  1 < α1 < 2
//   S  = e + ∫₀ᵗ w dτ                            (eq. (4); the integral is the state z)
//   Ṡ  = ė + w,    ψ = Ṡ·S                       (eq. (5))
//   manifold µ·sig(ψ̇, ν/ϱ) + ψ = 0               (eq. (2)),  1 < ν/ϱ < 2
//     ⇒ ψ̇* = −sig(ψ/µ, ϱ/ν)
//   ψ̇ = S̈·S + Ṡ²,  S̈ = (1 + c1α1|ė|^(α1−1))·ë + c2α2|e|^(α2−1)·ė, so
//   ë* = [ (ψ̇* − Ṡ²)/S_g − c2α2|e|^(α2−1)·ė ] / (1 + c1α1|ė|^(α1−1))
//   v  = ÿd + ë* − ηd                            (eq. (7): u = B⁻¹(v − f))
//
// S_g = S unless |S| < ε_S, where S_g = ±ε_S (sign of S, + at 0): the law is singular
// when S → 0 while Ṡ ≠ 0 (see the notes); each replacement counts as a guard hit.
// ηd is the paper's constant robust term (default 0). With an exact model and the
// guard inactive, the closed loop obeys ψ̇ = −sig(ψ/µ, ϱ/ν) exactly, reaching ψ = 0 at
// T = µ^q·|ψ0|^(1−q)/(1−q), q = ϱ/ν.
//
// Logged signals: S, Sdot, psi, mu, psidot_target, guard.
#include <memory>

#include "syntune/core/controllers/channel_law.hpp"
#include "syntune/core/controllers/mu_schedule.hpp"
#include "syntune/core/errors.hpp"

namespace syntune {

struct FintscGains {
  double c1 = 11.0;
  double c2 = 10.1;
  double alpha1 = 1.1064;    ///< in (1, 2)
  double nu_over_rho = 1.2;  ///< ν/ϱ in (1, 2)
  double eta_d = 0.0;        ///< constant robust term ηd of eq. (7)
  double epsilon_s = 1e-6;   ///< guard |S| ≥ ε_S, ≥ 0

  double alpha2() const { return alpha1 / (2.0 - alpha1); }
  /// @throws InputError naming `context` and the key when a gain is out of range.
  void validate(const Location& context) const;
};

class Fintsc final : public ChannelLaw {
 public:
  Fintsc(FintscGains gains, std::shared_ptr<const MuSchedule> mu);

  std::string_view name() const override { return "fintsc"; }
  int state_count() const override { return 1; }
  std::span<const std::string_view> signal_names() const override;
  void check_order(int n) const override;
  /// r² + c1 r + c2 and the linearised manifold (1 + c1) r + c2 of the nth-order law at n = 2.
  std::optional<DesignPolynomials> design_polynomials() const override;
  double demand(const ChannelSignals& in, const double* z, double* zdot, double* signals,
                LawEvents& events) const override;

  const FintscGains& gains() const { return gains_; }
  const MuSchedule& mu_schedule() const { return *mu_; }

 private:
  FintscGains gains_;
  double alpha2_;
  double q_;  ///< ϱ/ν
  std::shared_ptr<const MuSchedule> mu_;
};

}  // namespace syntune
