#pragma once
// Conventional synergetic control (Kolesnikov) for a channel of relative degree n.
//
//   ψ = (d/dt + λ)^(n−1) e = Σ_{k=0}^{n−1} C(n−1, k)·λ^(n−1−k)·e^(k),   λ > 0
//   T·ψ̇ + ψ = 0,   T > 0                (eq. (1) with µ = T)
//     ⇒ v = y_d^(n) − Σ_{k=0}^{n−2} C(n−1, k)·λ^(n−1−k)·e^(k+1) − ψ/T
//
// n = 2: ψ = ė + λe, v = ÿd − λė − ψ/T. The error then obeys ψ(t) = ψ0·e^(−t/T) and
// the manifold ψ = 0 has the (n−1)-fold pole −λ: exponential, not finite-time,
// convergence.
//
// Logged signals: psi.
#include <vector>

#include "syntune/core/controllers/channel_law.hpp"
#include "syntune/core/errors.hpp"

namespace syntune {

struct SynergeticGains {
  double lambda = 5.0;  ///< 1/s, > 0
  double T = 0.05;      ///< s, > 0
  void validate(const Location& context) const;
};

class Synergetic final : public ChannelLaw {
 public:
  explicit Synergetic(SynergeticGains gains, int order = 2);
  std::string_view name() const override { return "synergetic"; }
  std::span<const std::string_view> signal_names() const override;
  void check_order(int n) const override;
  double demand(const ChannelSignals& in, const double* z, double* zdot, double* signals,
                LawEvents& events) const override;
  const SynergeticGains& gains() const { return gains_; }

 private:
  SynergeticGains gains_;
  int order_;
  std::vector<double> weights_;  // C(n−1, k)·λ^(n−1−k), k = 0..n−1
};

}  // namespace syntune
