#pragma once
// Finite-difference stencils in a box, shared by the Ceres polishes (least_squares_polish,
// gradient_polish). Private to the optimiser library.
//
// For coordinate i with step h = rel_step·max(|z_i|, 1), the probes are taken at z + a·e_i
// and z + b·e_i:
//   central      a = −h, b = h                         when z ± h fits in the box,
//   one-sided    a = h, b = 2h (or −h, −2h)            near a bound,
//   shrunk       a = r/2, b = r                        the box narrower than that (r the
//                                                      room on the wider side),
//   none         the box has no width there.
// The derivative at 0 of the parabola through (0, f0), (a, fa), (b, fb) is
//   f'(0) ≈ c0·f0 + ca·fa + cb·fb,  c0 = −(a + b)/(ab), ca = b/(a(b − a)), cb = −a/(b(b − a)),
// second order for each stencil (the central one gives (fb − fa)/2h). With one probe
// unusable (its run failed or diverged), the secant to the centre: f'(0) ≈ (fo − f0)/o.
#include <algorithm>
#include <cmath>

namespace syntune::optimisers::detail {

struct Stencil {
  bool has_probes = false;
  double a = 0.0;
  double b = 0.0;
};

inline Stencil stencil(double z, double lower, double upper, double rel_step) {
  const double h = rel_step * std::max(std::abs(z), 1.0);
  const double room_below = std::max(0.0, z - lower);
  const double room_above = std::max(0.0, upper - z);
  if (room_below >= h && room_above >= h) return {true, -h, h};
  if (room_above >= 2.0 * h) return {true, h, 2.0 * h};
  if (room_below >= 2.0 * h) return {true, -h, -2.0 * h};
  const double room = std::max(room_below, room_above);
  if (!(room > 0.0)) return {};
  const double hh = 0.5 * room;
  return room_above >= room_below ? Stencil{true, hh, 2.0 * hh} : Stencil{true, -hh, -2.0 * hh};
}

/// f'(0) ≈ c0·f0 + ca·fa + cb·fb for the probes usable (both, one, or none: all zero).
struct DerivativeWeights {
  double c0 = 0.0;
  double ca = 0.0;  ///< weight of the probe at a (or of the one usable probe)
  double cb = 0.0;
  bool uses_a = false;
  bool uses_b = false;
};

inline DerivativeWeights derivative_weights(const Stencil& s, bool a_usable, bool b_usable) {
  if (!s.has_probes) return {};
  if (a_usable && b_usable)
    return {-(s.a + s.b) / (s.a * s.b), s.b / (s.a * (s.b - s.a)), -s.a / (s.b * (s.b - s.a)), true,
            true};
  if (a_usable) return {-1.0 / s.a, 1.0 / s.a, 0.0, true, false};
  if (b_usable) return {-1.0 / s.b, 0.0, 1.0 / s.b, false, true};
  return {};
}

}  // namespace syntune::optimisers::detail
