#include "syntune/core/signals/reference.hpp"

#include <cmath>
#include <numbers>

namespace syntune {

Reference::Reference(double offset, std::vector<Sine> sines, std::vector<SmoothStep> steps)
    : offset_(offset), sines_(std::move(sines)), steps_(std::move(steps)) {}

namespace {

// k-th derivative of h·s(τ), τ = (t − t0)/T, with s(τ) = 10τ³ − 15τ⁴ + 6τ⁵.
double smooth_step_derivative(const Reference::SmoothStep& step, double t, int k) {
  const double T = step.t_end - step.t_start;
  if (t <= step.t_start) return 0.0;
  if (t >= step.t_end) return k == 0 ? step.height : 0.0;
  const double tau = (t - step.t_start) / T;
  const double t2 = tau * tau, t3 = t2 * tau, t4 = t3 * tau, t5 = t4 * tau;
  double ds = 0.0;
  switch (k) {
    case 0:
      ds = 10 * t3 - 15 * t4 + 6 * t5;
      break;
    case 1:
      ds = 30 * t2 - 60 * t3 + 30 * t4;
      break;
    case 2:
      ds = 60 * tau - 180 * t2 + 120 * t3;
      break;
    case 3:
      ds = 60 - 360 * tau + 360 * t2;
      break;
    case 4:
      ds = -360 + 720 * tau;
      break;
    case 5:
      ds = 720;
      break;
    default:
      ds = 0.0;
  }
  return step.height * ds / std::pow(T, k);
}

}  // namespace

double Reference::derivative(double t, int k) const {
  double y = k == 0 ? offset_ : 0.0;
  for (const Sine& s : sines_) {
    y += s.amplitude * std::pow(s.frequency, k) *
         std::sin(s.frequency * t + s.phase + k * std::numbers::pi / 2);
  }
  for (const SmoothStep& step : steps_) y += smooth_step_derivative(step, t, k);
  return y;
}

void Reference::evaluate(double t, int n, double* out) const {
  for (int k = 0; k <= n; ++k) out[k] = 0.0;
  out[0] = offset_;
  for (const Sine& s : sines_) {
    const double arg = s.frequency * t + s.phase;
    const double sn = std::sin(arg), cs = std::cos(arg);
    double scale = s.amplitude;
    // sin, cos, −sin, −cos, … times ω^k
    for (int k = 0; k <= n; ++k) {
      const int phase = k % 4;
      const double v = phase == 0 ? sn : phase == 1 ? cs : phase == 2 ? -sn : -cs;
      out[k] += scale * v;
      scale *= s.frequency;
    }
  }
  for (const SmoothStep& step : steps_) {
    for (int k = 0; k <= n; ++k) out[k] += smooth_step_derivative(step, t, k);
  }
}

std::optional<double> Reference::step_target(double horizon) const {
  bool rising = false, falling = false;
  for (const Sine& s : sines_) {
    if (s.amplitude != 0.0) return std::nullopt;
  }
  for (const SmoothStep& step : steps_) {
    rising = rising || step.height > 0.0;
    falling = falling || step.height < 0.0;
  }
  if (rising && falling) return std::nullopt;
  return derivative(horizon, 0);
}

double Reference::scale() const {
  double r = 0.0;
  for (const Sine& s : sines_) r += std::abs(s.amplitude);
  for (const SmoothStep& step : steps_) r += std::abs(step.height);
  return r;
}

}  // namespace syntune
