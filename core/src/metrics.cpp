#include "syntune/core/metrics.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"

namespace syntune {

ChannelMetricsAccumulator::ChannelMetricsAccumulator(const MetricsOptions& options, double Ts,
                                                     const ChannelTarget& target)
    : options_(options), Ts_(Ts), target_(target) {
  require_in(options.convergence_band, Range::positive(), "outputs", "convergence_band");
  require_in(options.settling_percent, Range::positive(), "outputs", "settling_percent");
  if (options.steady_state_window) {
    require_in(*options.steady_state_window, Range::positive(), "outputs", "steady_state_window");
  }
  if (target.horizon_samples > 0) {
    const double horizon = static_cast<double>(target.horizon_samples) * Ts;
    const double window = options.steady_state_window.value_or(0.1 * horizon);
    steady_from_ = std::clamp<long>(std::lround(std::ceil((horizon - window) / Ts - 1e-9)), 0,
                                    target.horizon_samples - 1);
  }
  require_in(options.chatter_cutoff_hz, Range::open(0.0, 0.5 / Ts), "outputs", "chatter_cutoff_hz");
  require_in(options.chatter_from, Range::non_negative(), "outputs", "chatter_from");
  // 2nd-order Butterworth high- and low-pass by the bilinear transform with pre-warping.
  const double K = std::tan(std::numbers::pi * options.chatter_cutoff_hz * Ts);
  const double norm = 1.0 / (1.0 + std::numbers::sqrt2 * K + K * K);
  const double a1 = 2.0 * (K * K - 1.0) * norm;
  const double a2 = (1.0 - std::numbers::sqrt2 * K + K * K) * norm;
  high_ = Biquad{norm, -2.0 * norm, norm, a1, a2};
  low_ = Biquad{K * K * norm, 2.0 * K * K * norm, K * K * norm, a1, a2};
}

double ChannelMetricsAccumulator::Biquad::step(double x) {
  const double y = b0 * x + b1 * x1 + b2 * x2 - a1 * y1 - a2 * y2;
  x2 = x1;
  x1 = x;
  y2 = y1;
  y1 = y;
  return y;
}

void ChannelMetricsAccumulator::Biquad::rest_at(double x) {
  // steady state of a constant input: y = H(1)·x
  const double dc = (b0 + b1 + b2) / (1.0 + a1 + a2);
  x1 = x2 = x;
  y1 = y2 = dc * x;
}

void ChannelMetricsAccumulator::add(double t, double e, double de, double yd, double u,
                                    bool saturated) {
  const double y = e + yd;
  if (n_ == 0) {
    high_.rest_at(u);  // at rest on u_0: a constant input gives h = 0
    low_.rest_at(u);
    u_prev_ = u;
    start_time_domain(y);
  }
  const long k = n_;
  ++n_;
  sum_e2_ += e * e;
  sum_de2_ += de * de;
  sum_abs_e_ += std::abs(e);
  sum_t_abs_e_ += t * std::abs(e);
  sum_u2_ += u * u;
  const bool chatter_window = t >= options_.chatter_from;
  if (chatter_window) tv_ += std::abs(u - u_prev_);
  u_prev_ = u;
  max_abs_u_ = std::max(max_abs_u_, std::abs(u));
  saturated_ += saturated;

  const double h = high_.step(u), l = low_.step(u);
  if (chatter_window) {
    sum_h2_ += h * h;
    sum_l2_ += l * l;
    const double r = u - l;
    r_min_ = ripple_n_ == 0 ? r : std::min(r_min_, r);
    r_max_ = ripple_n_ == 0 ? r : std::max(r_max_, r);
    sum_r2_ += r * r;
    ++ripple_n_;
  }
  add_time_domain(k, t, e, y);

  if (n_ == 1) yd_first_ = yd;
  const double shifted = yd - yd_first_;
  yd_sum_ += shifted;
  yd_sum2_ += shifted * shifted;

  const bool outside = !(std::abs(e) <= options_.convergence_band);
  if (outside) last_outside_ = t;
  outside_at_end_ = outside;
}

void ChannelMetricsAccumulator::start_time_domain(double y0) {
  y0_ = y0;
  if (target_.step_target) {
    const double yf = *target_.step_target;
    delta_ = yf - y0;
    if (!(std::abs(delta_) > 1e-12 * std::max(1.0, std::abs(yf)))) delta_ = 0.0;
  }
  const double scale = target_.step_target ? std::abs(delta_) : target_.reference_scale;
  // R = 0 (a constant reference the output starts on: regulation): the absolute band
  settling_band_ =
      scale > 0.0 ? options_.settling_percent / 100.0 * scale : options_.convergence_band;
}

void ChannelMetricsAccumulator::add_time_domain(long k, double t, double e, double y) {
  if (delta_ != 0.0) {
    const double sigma = delta_ > 0 ? 1.0 : -1.0;
    peak_excess_ = std::max(peak_excess_, sigma * (y - *target_.step_target));
    const double progress = sigma * (y - y0_) / std::abs(delta_);  // 0 at y_0, 1 at y_f
    auto crossing = [&](double level) {
      if (k == 0 || !(progress > rise_prev_)) return t;
      return t_prev_ + (t - t_prev_) * (level - rise_prev_) / (progress - rise_prev_);
    };
    if (!t10_ && progress >= 0.1) t10_ = crossing(0.1);
    if (!t90_ && progress >= 0.9) t90_ = crossing(0.9);
    rise_prev_ = progress;
    t_prev_ = t;
  }
  if (settling_band_ > 0.0) {
    unsettled_at_end_ = !(std::abs(e) <= settling_band_);
    if (unsettled_at_end_) last_unsettled_ = t;
  }
  if (steady_from_ >= 0 && k >= steady_from_) {
    sum_steady_abs_e_ += std::abs(e);
    ++steady_n_;
  }
}

ChannelMetrics ChannelMetricsAccumulator::finish() const {
  ChannelMetrics m;
  m.samples = n_;
  if (n_ == 0) return m;
  const double n = static_cast<double>(n_);
  m.rmse_e = std::sqrt(sum_e2_ / n);
  m.rmse_de = std::sqrt(sum_de2_ / n);
  // Σ (y_d − mean)² from the shifted sums
  const double yd_m2 = yd_sum2_ - yd_sum_ * yd_sum_ / n;
  m.nmse_percent =
      yd_m2 > 1e-300 ? 100.0 * sum_e2_ / yd_m2 : std::numeric_limits<double>::quiet_NaN();
  m.iae = sum_abs_e_ * Ts_;
  m.itae = sum_t_abs_e_ * Ts_;
  m.effort = sum_u2_ * Ts_;
  m.total_variation = tv_;
  m.hf_power_share = sum_h2_ + sum_l2_ > 0.0 ? sum_h2_ / (sum_h2_ + sum_l2_) : 0.0;
  m.max_abs_u = max_abs_u_;
  m.time_saturated = static_cast<double>(saturated_) * Ts_;
  if (!outside_at_end_) m.convergence_time = last_outside_ < 0.0 ? 0.0 : last_outside_ + Ts_;

  m.saturation_share = static_cast<double>(saturated_) / n;
  if (ripple_n_ > 0) {
    m.ripple_rms = std::sqrt(sum_r2_ / static_cast<double>(ripple_n_));
    m.ripple_peak_to_peak = r_max_ - r_min_;
  }
  if (delta_ != 0.0) {
    m.overshoot_percent = 100.0 * peak_excess_ / std::abs(delta_);
    if (t10_ && t90_) m.rise_time = *t90_ - *t10_;
  }
  if (settling_band_ > 0.0 && !unsettled_at_end_)
    m.settling_time = last_unsettled_ < 0.0 ? 0.0 : last_unsettled_ + Ts_;
  if (steady_n_ > 0) m.steady_state_error = sum_steady_abs_e_ / static_cast<double>(steady_n_);
  return m;
}

}  // namespace syntune
