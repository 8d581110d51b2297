#pragma once
// A control law for one output channel of relative degree n.
//
// Every law computes the demanded highest derivative v = y^(n)_demanded of its channel;
// the plant's inverse input map turns the vector v into u (for the arm that is the
// computed-torque form τ = D(θ)(v − f(θ, θ̇))). So one implementation of a law serves
// every plant.
//
// A law is a const definition. Its internal integrator states z (e.g. the integral of
// eq. (4)) live in the run: the law returns ż, and the simulator integrates it (by
// forward Euler at the sample rate, or together with the plant in continuous mode).
#include <optional>
#include <span>
#include <string>
#include <string_view>

#include "syntune/core/design_checks.hpp"
#include "syntune/core/types.hpp"

namespace syntune {

/// Maximum number of internal signals one law logs.
inline constexpr int kMaxLawSignals = 8;

/// What a law sees of its channel at one instant.
struct ChannelSignals {
  double t = 0.0;
  int order = 2;               ///< n
  const double* e = nullptr;   ///< e^(0..n−1), e = y − y_d (measured)
  const double* yd = nullptr;  ///< y_d^(0..n)
  /// Bounded noise added to the µ schedule's inputs |e| and |ė| (paper Figs. 8, 14).
  double mu_input_noise[2] = {0.0, 0.0};
};

/// Rare events a law reports; the simulator sums them into the run's result.
struct LawEvents {
  long guard_hits = 0;       ///< samples where a singularity guard replaced a value
  long fuzzy_fallbacks = 0;  ///< samples where a fuzzy system had no firing rule
};

class ChannelLaw {
 public:
  virtual ~ChannelLaw() = default;

  virtual std::string_view name() const = 0;
  /// Number of internal integrator states z.
  virtual int state_count() const { return 0; }
  /// Names of the logged internal signals (at most kMaxLawSignals).
  virtual std::span<const std::string_view> signal_names() const = 0;
  /// Orders this law supports. @throws InputError otherwise.
  virtual void check_order(int n) const = 0;
  /// The polynomials whose Hurwitz test is this law's design check (the FINTSC laws);
  /// nullopt for a law without one. Reports show them per channel.
  virtual std::optional<DesignPolynomials> design_polynomials() const { return std::nullopt; }

  /// The demanded y^(n). Writes ż[0..state_count()) and signals[0..signal_names().size()).
  virtual double demand(const ChannelSignals& in, const double* z, double* zdot, double* signals,
                        LawEvents& events) const = 0;
};

}  // namespace syntune
