#pragma once
// FINTSC for one channel of any relative degree n ≥ 2 (paper section 2.1.2,
// eq. (12)-(15), as derived in the errata notes). With e^(k) the k-th error derivative:
//
//   αi chain:  αi = α(i−1)/(2 − α(i−1)),  every αi in (1, 2) for n ≥ 3 (section 2.1.2);
//              for n = 2 only α1 (eq. (4): α2 = α1/(2 − α1) may exceed 2)
//   w  = Σ_{i=1..n} ci·sig(e^(n−i), αi),        z = ∫ w dτ   (the law's state)
//   ψ = Ṡ·S,  target ψ̇* = −sig(ψ/µ, ϱ/ν),   S̈* = (ψ̇* − Ṡ²)/S_g  (S_g: |S| ≥ ε_S guard)
//   e^(n)* = (S̈* − A)/g,   v = y_d^(n) + e^(n)* − ηd
//
// Surface forms, each giving S̈ = A + g·e^(n):
//  exact (default)  S = e + z (eq. (12)), Ṡ = ė + w,
//                   A = [n ≥ 3]·ë + Σ_{i=2..n} ci·αi·|e^(n−i)|^(αi−1)·e^(n−i+1)
//                   g = [n = 2] + c1·α1·|e^(n−1)|^(α1−1), floored at ε_g: for n ≥ 3 it
//                   vanishes when e^(n−1) = 0, and the floor is then active (counted as
//                   a guard hit)
//  paper            eq. (15) as printed, its misprint fixed (ë outside the 1/S bracket):
//                   the exact A with g = c1·α1 (|e^(n−1)|^(α1−1) dropped). For n = 2 this
//                   is not eq. (7); use it to compare with the exact form for n ≥ 3.
//  nonsingular      S = e^(n−2) + z, Ṡ = e^(n−1) + w,
//                   A = Σ_{i=2..n} ci·αi·|e^(n−i)|^(αi−1)·e^(n−i+1),
//                   g = 1 + c1·α1·|e^(n−1)|^(α1−1) ≥ 1: never singular.
// For n = 2 exact and nonsingular are eq. (7), the law of fintsc.hpp.
//
// Linearised sliding dynamics Ṡ = 0 (design_polynomials()):
//   exact:        c1 r^(n−1) + … + c(n−2) r² + (c(n−1) + 1) r + cn      (n = 2: (1 + c1) r + c2)
//   nonsingular:  (1 + c1) r^(n−1) + c2 r^(n−2) + … + cn
//   paper's condition: r^n + c1 r^(n−1) + … + cn (not the manifold's polynomial).
//
// Logged signals: S, Sdot, psi, mu, psidot_target, guard, g.
#include <memory>
#include <vector>

#include "syntune/core/controllers/channel_law.hpp"
#include "syntune/core/controllers/mu_schedule.hpp"
#include "syntune/core/errors.hpp"

namespace syntune {

enum class SurfaceForm { exact, paper, nonsingular };

struct FintscNGains {
  /// The paper's printed c1..cn: the arm (n = 2: 11, 10.1, §3.1) and the hydraulic
  /// actuator (n = 3: 2.72, 0.24, 0.10, §3.2); empty for other orders.
  static std::vector<double> paper_coefficients(int order) {
    if (order == 2) return {11.0, 10.1};
    if (order == 3) return {2.72, 0.24, 0.10};
    return {};
  }

  std::vector<double> c;     ///< c1..cn, n = c.size() ≥ 2
  double alpha1 = 1.021;     ///< in (1, 2), and the whole αi chain must stay in (1, 2)
  double nu_over_rho = 1.2;  ///< in (1, 2)
  double eta_d = 0.0;
  double epsilon_s = 1e-6;  ///< guard |S| ≥ ε_S
  double epsilon_g = 1e-3;  ///< floor of the input coefficient g, > 0
  SurfaceForm form = SurfaceForm::exact;

  int order() const { return static_cast<int>(c.size()); }
  /// α1..αn. @throws InputError naming `context`.alpha1 if the chain leaves (1, 2).
  std::vector<double> alphas(const Location& context) const;
  void validate(const Location& context) const;
};

DesignPolynomials design_polynomials(const FintscNGains& gains);

class FintscN final : public ChannelLaw {
 public:
  FintscN(FintscNGains gains, std::shared_ptr<const MuSchedule> mu);

  std::string_view name() const override { return "fintsc"; }
  int state_count() const override { return 1; }
  std::span<const std::string_view> signal_names() const override;
  void check_order(int n) const override;
  std::optional<DesignPolynomials> design_polynomials() const override;
  double demand(const ChannelSignals& in, const double* z, double* zdot, double* signals,
                LawEvents& events) const override;
  const FintscNGains& gains() const { return gains_; }

 private:
  FintscNGains gains_;
  std::vector<double> alpha_;
  double q_;
  std::shared_ptr<const MuSchedule> mu_;
};

}  // namespace syntune
