#pragma once
// Reference trajectory of one output channel, with analytic derivatives.
//
//   y_d(t) = offset + Σ_k A_k·sin(ω_k·t + φ_k) + Σ_j h_j·s((t − t0_j)/(t1_j − t0_j))
//
// A_k in output units, ω_k in rad/s, φ_k in rad; s is the quintic smooth step
// s(τ) = 10τ³ − 15τ⁴ + 6τ⁵ on [0, 1] (0 before, 1 after), so a step from y0 to y1
// between t0 and t1 is offset = y0 plus one step of height y1 − y0. A constant is an
// offset alone. Derivative k of a sine is A·ω^k·sin(ωt + φ + kπ/2).
#include <optional>
#include <vector>

namespace syntune {

class Reference {
 public:
  struct Sine {
    double amplitude = 0.0;
    double frequency = 1.0;  ///< rad/s
    double phase = 0.0;      ///< rad
    bool operator==(const Sine&) const = default;
  };
  struct SmoothStep {
    double t_start = 0.0;  ///< s
    double t_end = 1.0;    ///< s, > t_start
    double height = 1.0;   ///< output units
    bool operator==(const SmoothStep&) const = default;
  };

  Reference() = default;
  Reference(double offset, std::vector<Sine> sines, std::vector<SmoothStep> steps = {});

  static Reference constant(double value) { return Reference(value, {}); }

  /// d^k y_d / dt^k at time t (k ≥ 0).
  double derivative(double t, int k) const;
  /// out[0..n] = y_d, ẏ_d, …, y_d^(n).
  void evaluate(double t, int n, double* out) const;

  /// Step-like (no sine of nonzero amplitude, every step's height of one sign, so y_d is
  /// monotone): y_d at the horizon. Otherwise unset.
  std::optional<double> step_target(double horizon) const;
  /// Σ|A_k| + Σ|h_j| (output units): a bound on |y_d − offset|.
  double scale() const;

  bool operator==(const Reference&) const = default;

 private:
  double offset_ = 0.0;
  std::vector<Sine> sines_;
  std::vector<SmoothStep> steps_;
};

}  // namespace syntune
