#pragma once
// NTSMC: non-singular terminal sliding-mode control (Feng, Yu, Man 2002), the paper's
// baseline [51].
//
// Second order (n = 2):
//   s = e + (1/β)·sig(ė, r),                     r = p/q in (1, 2), β > 0
//   v = ÿd − β·(1/r)·sig(ė, 2 − r) − (ηd + η)·switch(s)
//   Then ṡ = −(r/β)·|ė|^(r−1)·(ηd + η)·switch(s): s reaches 0 in finite time.
// Third order (n = 3, the paper's hydraulic baseline), with r2 = p2/q2, r3 = p3/q3:
//   s = e + (1/β2)·sig(ė, r2) + (1/β3)·sig(ë, r3)
//   ṡ = ė + (r2/β2)|ė|^(r2−1)·ë + (r3/β3)|ë|^(r3−1)·e⃛
//   v = y⃛d − [ė + (r2/β2)|ė|^(r2−1)·ë] / max((r3/β3)|ë|^(r3−1), ε) − (ηd + η)·switch(s)
//   The coefficient (r3/β3)|ë|^(r3−1) vanishes at ë = 0: it is floored at ε (each use
//   of the floor counts as a guard hit); away from the floor
//   ṡ = −(r3/β3)|ë|^(r3−1)·(ηd + η)·switch(s).
// switch ∈ { sign(s), sat(s/φ), tanh(s/φ) }. The sign version (default, the paper's
// case) chatters; sat and tanh trade that for a boundary layer of width φ.
//
// Logged signals: s.
#include "syntune/core/controllers/channel_law.hpp"
#include "syntune/core/errors.hpp"

namespace syntune {

enum class SwitchFunction { sign, sat, tanh };

struct NtsmcGains {
  /// Third order: β2 and p2/q2 of the first (e, ė) surface, the paper's §3.2 values; for
  /// n = 3 they replace beta and p_over_q.
  static constexpr double default_beta2 = 0.21;
  static constexpr double default_p2_over_q2 = 1.25;

  double beta = 4.0;      ///< > 0
  double p_over_q = 1.5;  ///< in (1, 2)
  double eta = 1.0;       ///< switching gain, ≥ 0
  double eta_d = 0.0;     ///< disturbance bound ηd, ≥ 0
  SwitchFunction switching = SwitchFunction::sign;
  double phi = 0.05;         ///< boundary-layer width of sat / tanh, > 0
  double beta3 = 0.66;       ///< third order only, > 0
  double p3_over_q3 = 1.10;  ///< third order only, in (1, 2)
  double epsilon = 1e-3;     ///< third order: floor of (r3/β3)|ë|^(r3−1), > 0

  void validate(const Location& context) const;
};

class Ntsmc final : public ChannelLaw {
 public:
  /// order 2 or 3. @throws InputError otherwise or for gains out of range.
  explicit Ntsmc(NtsmcGains gains, int order = 2);
  std::string_view name() const override { return "ntsmc"; }
  std::span<const std::string_view> signal_names() const override;
  void check_order(int n) const override;
  double demand(const ChannelSignals& in, const double* z, double* zdot, double* signals,
                LawEvents& events) const override;
  const NtsmcGains& gains() const { return gains_; }

 private:
  NtsmcGains gains_;
  int order_;
};

}  // namespace syntune
