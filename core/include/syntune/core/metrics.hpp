#pragma once
// Tracking and effort figures of one channel, accumulated sample by sample (no trace
// is needed, so a tuner's thousands of runs stay cheap). With N samples t_k = k·Ts,
// e = y − y_d, u the applied input of the channel:
//
//   RMSE(e)   = sqrt(Σ e_k² / N)                   RMSE(ė) likewise
//   NMSE%     = 100·Σ e_k² / Σ (y_d,k − mean y_d)² (MATLAB's goodnessOfFit 'NMSE'
//               convention; undefined, reported as NaN/null, for a constant y_d)
//   IAE       = Σ |e_k|·Ts          ITAE = Σ t_k·|e_k|·Ts
//   effort    = Σ u_k²·Ts                         (∫u² dt, input units² · s)
//   total variation TV = Σ |u_k − u_(k−1)|       (chattering index 1; TV and HF share
//               over t_k ≥ chatter_from only)
//   HF share  = Σ h_k² / (Σ h_k² + Σ l_k²)         (chattering index 2): h and l are u
//               through 2nd-order Butterworth high- and low-pass filters at the cut-off
//               f_c (bilinear transform, both started at rest on u_0). The pair is power
//               complementary, |H_h|² + |H_l|² = 1, so the share is in [0, 1] and is the
//               fraction of u's power above f_c.
//   max |u|, time in saturation (samples where the actuator clipped u, times Ts)
//   convergence time = first t after which |e| ≤ band at every later sample
//               (0 if never outside, unset if outside at the last sample)
//
// Time-domain figures. They need what the channel is asked to do (ChannelTarget): the
// horizon's sample count N and, for a step-like reference (monotone, no sines: a
// constant or steps of one sign), its value y_f at the last sample. With y_0 the output
// at t = 0,
// Δ = y_f − y_0 and σ = sign Δ (all unset when |Δ| ≤ 1e-12·max(1, |y_f|), or when the
// reference is not step-like):
//   overshoot %   = 100·max(0, max_k σ·(y_k − y_f)) / |Δ|
//   rise time     = t_90 − t_10, t_p the first time σ·(y − y_0) reaches p % of |Δ|
//                   (linear interpolation between samples; unset if 90 % is never reached)
// and for every reference, with the reference scale R = |Δ| (step-like) or
// Σ|A_k| + Σ|h_j| (its sines' amplitudes and steps' heights, see reference.hpp):
//   settling time = first t after which |e| ≤ (settling_percent/100)·R at every later
//                   sample (0 if never outside; unset if outside at the last sample). For
//                   R = 0 (regulation: a constant reference the output starts on) the band
//                   is the absolute convergence_band, so settling = convergence time.
//   steady-state error = mean |e_k| over the final window t_k ≥ (N·Ts − window)
//                   (window = steady_state_window s, or the last 10 % of the horizon)
//   saturation share = saturated samples / samples run, in [0, 1]
//   ripple: r = u − l, l the low-pass above (cut-off f_c); over t ≥ chatter_from,
//                   ripple RMS = sqrt(Σ r²/n), ripple peak-to-peak = max r − min r,
//                   in the input's unit: a sample-rate limit cycle u = c ± a gives RMS a
//                   and peak-to-peak 2a however small its share of the power.
#include <optional>

namespace syntune {

struct MetricsOptions {
  double convergence_band = 0.01;   ///< output units, > 0
  double chatter_cutoff_hz = 10.0;  ///< Hz, in (0, Nyquist)
  /// TV and HF share count only samples with t ≥ chatter_from (s, ≥ 0), so that a
  /// reaching transient does not hide steady-state chattering. The filters still run
  /// from t = 0.
  double chatter_from = 0.0;
  /// settling band in % of the reference scale R (see above), > 0
  double settling_percent = 2.0;
  /// s, > 0; unset: the last 10 % of the horizon
  std::optional<double> steady_state_window;
};

/// What a channel is asked to do, for the time-domain figures (see above).
struct ChannelTarget {
  long horizon_samples = 0;           ///< N; 0: unknown (no steady-state error)
  std::optional<double> step_target;  ///< y_f of a step-like reference, else unset
  double reference_scale = 0.0;       ///< R of a non-step-like reference (output units)
};

struct ChannelMetrics {
  double rmse_e = 0.0;
  double rmse_de = 0.0;
  double nmse_percent = 0.0;
  double iae = 0.0;
  double itae = 0.0;
  double effort = 0.0;
  double total_variation = 0.0;
  double hf_power_share = 0.0;
  double max_abs_u = 0.0;
  double time_saturated = 0.0;
  std::optional<double> convergence_time;
  std::optional<double> overshoot_percent;
  std::optional<double> rise_time;
  std::optional<double> settling_time;
  std::optional<double> steady_state_error;
  double saturation_share = 0.0;
  double ripple_rms = 0.0;
  double ripple_peak_to_peak = 0.0;
  long samples = 0;
};

/// The running sums of one channel after k samples. Each is non-decreasing in k, so a
/// cost built from them with non-negative weights is bounded below by its value at any
/// k (what a tuner's early stop relies on).
struct PartialSums {
  long samples = 0;
  double sum_e2 = 0.0;       ///< Σ e²
  double sum_de2 = 0.0;      ///< Σ ė²
  double sum_abs_e = 0.0;    ///< Σ |e|        (IAE = Ts·Σ|e|)
  double sum_t_abs_e = 0.0;  ///< Σ t·|e|      (ITAE = Ts·Σ t|e|)
  double sum_u2 = 0.0;       ///< Σ u²         (effort = Ts·Σu²)
  double total_variation = 0.0;
};

class ChannelMetricsAccumulator {
 public:
  /// @throws InputError if the cut-off is not below the Nyquist frequency 1/(2·Ts).
  ChannelMetricsAccumulator(const MetricsOptions& options, double Ts,
                            const ChannelTarget& target = {});

  void add(double t, double e, double de, double yd, double u, bool saturated);
  ChannelMetrics finish() const;
  PartialSums partial() const {
    return {n_, sum_e2_, sum_de2_, sum_abs_e_, sum_t_abs_e_, sum_u2_, tv_};
  }

 private:
  void start_time_domain(double y0);
  void add_time_domain(long k, double t, double e, double y);

  MetricsOptions options_;
  double Ts_;
  struct Biquad {
    double b0, b1, b2, a1, a2;
    double x1 = 0, x2 = 0, y1 = 0, y2 = 0;
    double step(double x);
    void rest_at(double x);  ///< state of a long constant input x
  };
  Biquad high_, low_;
  // sums
  long n_ = 0;
  double sum_e2_ = 0, sum_de2_ = 0, sum_abs_e_ = 0, sum_t_abs_e_ = 0, sum_u2_ = 0, sum_h2_ = 0,
         sum_l2_ = 0;
  double tv_ = 0, max_abs_u_ = 0, u_prev_ = 0;
  long saturated_ = 0;
  double yd_first_ = 0, yd_sum_ = 0, yd_sum2_ = 0;  // shifted by the first y_d: no cancellation
  double last_outside_ = -1.0;
  bool outside_at_end_ = false;
  // time-domain figures
  ChannelTarget target_;
  long steady_from_ = -1;  ///< first sample of the steady-state window; −1: none
  double y0_ = 0, delta_ = 0, peak_excess_ = 0, t_prev_ = 0, rise_prev_ = 0;
  std::optional<double> t10_, t90_;
  double settling_band_ = 0, last_unsettled_ = -1.0;
  bool unsettled_at_end_ = false;
  double sum_steady_abs_e_ = 0;
  long steady_n_ = 0;
  double sum_r2_ = 0, r_min_ = 0, r_max_ = 0;
  long ripple_n_ = 0;
};

}  // namespace syntune
