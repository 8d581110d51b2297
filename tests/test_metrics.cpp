// Metrics against values computed by hand on short signals; the plots' line envelope
// (line_envelope.hpp) against an exhaustive look at every sample.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/core/line_envelope.hpp"
#include "syntune/core/metrics.hpp"

using namespace syntune;

TEST(Metrics, HandComputedFiguresOnFourSamples) {
  // Ts = 0.5: t = 0, 0.5, 1, 1.5
  const double e[] = {1.0, -0.5, 0.25, 0.0};
  const double de[] = {0.0, 2.0, 0.0, -2.0};
  const double yd[] = {0.0, 1.0, 2.0, 3.0};
  const double u[] = {1.0, 3.0, -1.0, -1.0};
  MetricsOptions opt;
  opt.convergence_band = 0.3;
  opt.chatter_cutoff_hz = 0.25;
  ChannelMetricsAccumulator acc(opt, 0.5);
  for (int k = 0; k < 4; ++k) acc.add(0.5 * k, e[k], de[k], yd[k], u[k], k == 1);
  const ChannelMetrics m = acc.finish();
  EXPECT_DOUBLE_EQ(m.rmse_e, std::sqrt((1 + 0.25 + 0.0625) / 4));
  EXPECT_DOUBLE_EQ(m.rmse_de, std::sqrt(8.0 / 4));
  // Σ(yd − 1.5)² = 2.25 + 0.25 + 0.25 + 2.25 = 5
  EXPECT_DOUBLE_EQ(m.nmse_percent, 100 * 1.3125 / 5.0);
  EXPECT_DOUBLE_EQ(m.iae, (1 + 0.5 + 0.25) * 0.5);
  EXPECT_DOUBLE_EQ(m.itae, (0 * 1 + 0.5 * 0.5 + 1 * 0.25) * 0.5);
  EXPECT_DOUBLE_EQ(m.effort, (1 + 9 + 1 + 1) * 0.5);
  EXPECT_DOUBLE_EQ(m.total_variation, 2 + 4 + 0);
  EXPECT_DOUBLE_EQ(m.max_abs_u, 3.0);
  EXPECT_DOUBLE_EQ(m.time_saturated, 0.5);
  ASSERT_TRUE(m.convergence_time.has_value());
  EXPECT_DOUBLE_EQ(*m.convergence_time, 0.5 + 0.5);  // last outside at t = 0.5
  EXPECT_EQ(m.samples, 4);
}

TEST(Metrics, ConvergenceUnsetWhenOutsideAtTheEnd) {
  MetricsOptions opt;
  opt.chatter_cutoff_hz = 1.0;
  ChannelMetricsAccumulator acc(opt, 0.1);
  acc.add(0.0, 0.0, 0, 0, 0, false);
  acc.add(0.1, 1.0, 0, 0, 0, false);
  EXPECT_FALSE(acc.finish().convergence_time.has_value());
}

TEST(Metrics, NmseUndefinedForAConstantReference) {
  MetricsOptions opt;
  opt.chatter_cutoff_hz = 1.0;
  ChannelMetricsAccumulator acc(opt, 0.1);
  for (int k = 0; k < 5; ++k) acc.add(0.1 * k, 0.1, 0, 2.0, 0, false);
  EXPECT_TRUE(std::isnan(acc.finish().nmse_percent));
}

namespace {
double hf_share(double frequency_hz) {
  const double Ts = 1e-3;
  MetricsOptions opt;
  opt.chatter_cutoff_hz = 10.0;
  ChannelMetricsAccumulator acc(opt, Ts);
  for (int k = 0; k < 20000; ++k) {
    const double t = k * Ts;
    acc.add(t, 0, 0, 0, std::sin(2 * std::numbers::pi * frequency_hz * t), false);
  }
  return acc.finish().hf_power_share;
}
}  // namespace

TEST(Metrics, HighFrequencyShareSeparatesBySpectrum) {
  // A 2nd-order Butterworth high-pass: |H|² = (f/fc)⁴ / (1 + (f/fc)⁴).
  EXPECT_NEAR(hf_share(1.0), 1e-4 / (1 + 1e-4), 2e-4);
  EXPECT_NEAR(hf_share(10.0), 0.5, 0.02);
  EXPECT_NEAR(hf_share(100.0), 1.0, 0.02);
  // constant input: no high-frequency power (the filter starts at rest on u0)
  ChannelMetricsAccumulator acc({}, 1e-3);
  for (int k = 0; k < 100; ++k) acc.add(k * 1e-3, 0, 0, 0, 5.0, false);
  EXPECT_NEAR(acc.finish().hf_power_share, 0.0, 1e-20);
}

TEST(Metrics, CutoffAboveNyquistIsAnInputError) {
  MetricsOptions opt;
  opt.chatter_cutoff_hz = 600.0;
  EXPECT_THROW(ChannelMetricsAccumulator(opt, 1e-3), InputError);
}

TEST(Metrics, ChatterWindowSkipsTheTransient) {
  // a large step at t = 0.5 s, then a constant: TV counts it only when the window includes it
  MetricsOptions opt;
  opt.chatter_from = 1.0;
  ChannelMetricsAccumulator late(opt, 0.01), all({}, 0.01);
  for (int k = 0; k < 300; ++k) {
    const double t = 0.01 * k, u = t < 0.5 ? 0.0 : 10.0 + (k % 2);  // then ±1 chattering
    late.add(t, 0, 0, 0, u, false);
    all.add(t, 0, 0, 0, u, false);
  }
  EXPECT_DOUBLE_EQ(late.finish().total_variation, 200.0);        // 200 alternations after 1 s
  EXPECT_DOUBLE_EQ(all.finish().total_variation, 10.0 + 249.0);  // the step, then 249 changes
}

// ---- time-domain figures against an analytic second-order step -------------------------

namespace {

// y(t) of ÿ + 2ζω ẏ + ω² y = ω²·Δ from rest at y0: the textbook underdamped step.
struct SecondOrderStep {
  double zeta = 0.3, omega = 2.0, y0 = 0.0, delta = 1.0;
  double wd() const { return omega * std::sqrt(1 - zeta * zeta); }
  double y(double t) const {
    const double s = zeta / std::sqrt(1 - zeta * zeta);
    return y0 + delta * (1 - std::exp(-zeta * omega * t) *
                                 (std::cos(wd() * t) + s * std::sin(wd() * t)));
  }
  double error(double t) const { return y(t) - (y0 + delta); }
  // first t in [0, π/ω_d] (y is monotone there) where (y − y0)/Δ = p, by bisection
  double crossing(double p) const {
    double lo = 0.0, hi = std::numbers::pi / wd();
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      ((y(mid) - y0) / delta < p ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
  // the last time |e| = band: |e| has its local maxima at t_k = kπ/ω_d; the last one
  // above the band, then bisection to the next one (|e| falls monotonically between)
  double last_exit(double band) const {
    int k = 1;
    while (std::abs(error((k + 1) * std::numbers::pi / wd())) > band) ++k;
    double lo = k * std::numbers::pi / wd(), hi = (k + 1) * std::numbers::pi / wd();
    // between two extrema |e| first falls to 0 then rises: find the fall through the band
    const double zero_guess = 0.5 * (lo + hi);
    hi = zero_guess;
    for (int i = 0; i < 200; ++i) {
      const double mid = 0.5 * (lo + hi);
      (std::abs(error(mid)) > band ? lo : hi) = mid;
    }
    return 0.5 * (lo + hi);
  }
};

ChannelMetrics run_step(const SecondOrderStep& s, double Ts, long N, MetricsOptions opt = {}) {
  opt.chatter_cutoff_hz = 10.0;
  ChannelMetricsAccumulator acc(opt, Ts, ChannelTarget{N, s.y0 + s.delta, 0.0});
  for (long k = 0; k < N; ++k) {
    const double t = static_cast<double>(k) * Ts;
    acc.add(t, s.error(t), 0.0, s.y0 + s.delta, 0.0, false);
  }
  return acc.finish();
}

}  // namespace

TEST(TimeDomainMetrics, SecondOrderStepHasItsAnalyticOvershootRiseAndSettling) {
  for (const SecondOrderStep s : {SecondOrderStep{0.3, 2.0, 0.0, 1.0},
                                  SecondOrderStep{0.5, 5.0, 2.0, -0.002},  // falling, 2 mm
                                  SecondOrderStep{0.7, 1.0, -1.0, 3.0}}) {
    const double Ts = 1e-3;
    const long N = 20000;
    const ChannelMetrics m = run_step(s, Ts, N);
    const double analytic_overshoot =
        100.0 * std::exp(-s.zeta * std::numbers::pi / std::sqrt(1 - s.zeta * s.zeta));
    ASSERT_TRUE(m.overshoot_percent && m.rise_time && m.settling_time && m.steady_state_error);
    // the sampled peak misses the true one by at most ½·|ÿ|·(Ts/2)² relative
    EXPECT_NEAR(*m.overshoot_percent, analytic_overshoot, 1e-4) << s.zeta;
    // linear interpolation between samples: error O(Ts²·|ÿ|/|ẏ|)
    EXPECT_NEAR(*m.rise_time, s.crossing(0.9) - s.crossing(0.1), 1e-5) << s.zeta;
    // settling is sample-based: within one sample of the exact last exit from the 2 % band
    const double exact = s.last_exit(0.02 * std::abs(s.delta));
    EXPECT_GE(*m.settling_time, exact - 1e-12) << s.zeta;
    EXPECT_LE(*m.settling_time, exact + Ts + 1e-12) << s.zeta;
    // steady-state error: mean |e| over the last 10 % (t ≥ 18 s), against Simpson's rule
    const int intervals = 20000;
    const double a = 18.0, b = 20.0, h = (b - a) / intervals;
    double integral = std::abs(s.error(a)) + std::abs(s.error(b));
    for (int i = 1; i < intervals; ++i) integral += (i % 2 ? 4 : 2) * std::abs(s.error(a + i * h));
    integral *= h / 3;
    EXPECT_NEAR(*m.steady_state_error, integral / (b - a), 2e-3 * integral / (b - a) + 1e-15);
  }
}

TEST(TimeDomainMetrics, ARelativeBandFollowsTheStepsSizeNotAnAbsoluteOne) {
  // a 2 mm step: the absolute convergence band of 0.01 is never left, the 2 % band is
  const SecondOrderStep s{0.3, 2.0, 0.0, 0.002};
  const ChannelMetrics m = run_step(s, 1e-3, 20000);
  ASSERT_TRUE(m.convergence_time && m.settling_time);
  EXPECT_EQ(*m.convergence_time, 0.0);
  EXPECT_GT(*m.settling_time, 1.0);
  MetricsOptions five;
  five.settling_percent = 5.0;
  const ChannelMetrics m5 = run_step(s, 1e-3, 20000, five);
  EXPECT_NEAR(*m5.settling_time, s.last_exit(0.05 * 0.002), 1e-3 + 1e-12);
}

TEST(TimeDomainMetrics, UnsetWhereUndefined) {
  MetricsOptions opt;
  opt.chatter_cutoff_hz = 1.0;
  // not step-like, scale 0: no overshoot, rise or settling; the window is never reached
  ChannelMetricsAccumulator acc(opt, 0.1, ChannelTarget{100, std::nullopt, 0.0});
  for (int k = 0; k < 50; ++k) acc.add(0.1 * k, 0.5, 0, std::sin(0.1 * k), 0, false);
  const ChannelMetrics m = acc.finish();
  EXPECT_FALSE(m.overshoot_percent || m.rise_time || m.settling_time || m.steady_state_error);
  // a step-like target the output already sits on: Δ = 0, no overshoot or rise
  ChannelMetricsAccumulator still(opt, 0.1, ChannelTarget{10, 1.0, 0.0});
  for (int k = 0; k < 10; ++k) still.add(0.1 * k, 0.0, 0, 1.0, 0, false);
  const ChannelMetrics s = still.finish();
  EXPECT_FALSE(s.overshoot_percent || s.rise_time);
  ASSERT_TRUE(s.steady_state_error);
  EXPECT_EQ(*s.steady_state_error, 0.0);
}

TEST(TimeDomainMetrics, RippleOfASampleRateLimitCycleIsItsAmplitude) {
  // u = c + a·(−1)^k: the low-pass has a zero at Nyquist, so r = u − l → ±a exactly; the HF
  // share a²/(c² + a²) is tiny for a small cycle on a large input, the ripple is not
  const double Ts = 1e-3, c = 100.0, a = 0.006;
  MetricsOptions opt;
  opt.chatter_from = 1.0;  // past the filter's transient
  ChannelMetricsAccumulator acc(opt, Ts);
  for (int k = 0; k < 4000; ++k) acc.add(k * Ts, 0, 0, 0, c + (k % 2 ? -a : a), false);
  const ChannelMetrics m = acc.finish();
  EXPECT_NEAR(m.ripple_rms, a, 1e-9);
  EXPECT_NEAR(m.ripple_peak_to_peak, 2 * a, 1e-9);
  EXPECT_LT(m.hf_power_share, 1e-8);
}

TEST(TimeDomainMetrics, RippleOfAFastSineAndNoneOfAConstant) {
  // 250 Hz, far above f_c = 10 Hz: l keeps the mean and (10/250)² of the sine
  const double Ts = 1e-3, a = 2.0;
  MetricsOptions opt;
  opt.chatter_from = 1.0;
  ChannelMetricsAccumulator acc(opt, Ts), flat(opt, Ts);
  for (int k = 0; k < 5000; ++k) {
    acc.add(k * Ts, 0, 0, 0, 3.0 + a * std::sin(2 * std::numbers::pi * 250 * k * Ts), false);
    flat.add(k * Ts, 0, 0, 0, 3.0, k % 4 == 0);
  }
  const ChannelMetrics m = acc.finish(), f = flat.finish();
  EXPECT_NEAR(m.ripple_rms, a / std::sqrt(2.0), 2e-3 * a);
  EXPECT_NEAR(m.ripple_peak_to_peak, 2 * a, 5e-3 * a);
  EXPECT_LT(f.ripple_rms, 1e-12);  // the filter's DC gain is 1 to rounding
  EXPECT_LT(f.ripple_peak_to_peak, 1e-12);
  EXPECT_DOUBLE_EQ(f.saturation_share, 0.25);
}

TEST(TimeDomainMetrics, RegulationSettlesIntoTheAbsoluteBand) {
  // a constant reference the output starts on (Δ = 0, R = 0): a disturbance pushes e to
  // 0.05 at t = 1 s, decaying as 0.05·exp(−(t − 1)); settling uses convergence_band 0.01,
  // left for the last time at t = 1 + ln 5
  MetricsOptions opt;
  opt.chatter_cutoff_hz = 1.0;
  const double Ts = 1e-3;
  ChannelMetricsAccumulator acc(opt, Ts, ChannelTarget{5000, 0.0, 0.0});
  for (int k = 0; k < 5000; ++k) {
    const double t = k * Ts, e = t < 1.0 ? 0.0 : 0.05 * std::exp(-(t - 1.0));
    acc.add(t, e, 0, 0.0, 0, false);
  }
  const ChannelMetrics m = acc.finish();
  ASSERT_TRUE(m.settling_time && m.convergence_time);
  EXPECT_NEAR(*m.settling_time, 1.0 + std::log(5.0), Ts + 1e-12);
  EXPECT_EQ(*m.settling_time, *m.convergence_time);
  EXPECT_FALSE(m.overshoot_percent);
}

// The line envelope (M4) against the whole series, bucket by bucket: the kept samples are a
// strictly increasing subset holding every bucket's first and last sample, and its least and
// largest value are those of all its samples (found here by looking at every one).
TEST(LineEnvelope, KeepsEveryBucketsEndsAndExtremes) {
  std::mt19937_64 rng(7);
  std::normal_distribution<double> noise(0.0, 1.0);
  std::uniform_int_distribution<int> hole(0, 40);
  for (const std::size_t n : {std::size_t{4001}, std::size_t{20001}, std::size_t{12345}}) {
    for (const std::size_t buckets : {std::size_t{1}, std::size_t{7}, std::size_t{1000}}) {
      std::vector<double> v(n);
      for (std::size_t i = 0; i < n; ++i) {  // a sine with chatter, spikes and NaN holes
        v[i] = std::sin(1e-3 * static_cast<double>(i)) + 0.2 * noise(rng);
        if (i % 997 == 0) v[i] = 50.0;
        if (hole(rng) == 0) v[i] = std::numeric_limits<double>::quiet_NaN();
      }
      const std::vector<std::size_t> keep = syntune::line_envelope(v, buckets);
      ASSERT_LE(keep.size(), 4 * buckets);
      ASSERT_TRUE(std::is_sorted(keep.begin(), keep.end()));
      ASSERT_EQ(std::adjacent_find(keep.begin(), keep.end()), keep.end());
      for (std::size_t b = 0; b < buckets; ++b) {
        const std::size_t first = b * n / buckets, end = (b + 1) * n / buckets;
        double lo = INFINITY, hi = -INFINITY, kept_lo = INFINITY, kept_hi = -INFINITY;
        for (std::size_t i = first; i < end; ++i) {
          if (std::isnan(v[i])) continue;
          lo = std::min(lo, v[i]);
          hi = std::max(hi, v[i]);
        }
        bool has_first = false, has_last = false;
        for (const std::size_t i : keep) {
          if (i < first || i >= end) continue;
          has_first = has_first || i == first;
          has_last = has_last || i == end - 1;
          if (std::isnan(v[i])) continue;
          kept_lo = std::min(kept_lo, v[i]);
          kept_hi = std::max(kept_hi, v[i]);
        }
        EXPECT_TRUE(has_first && has_last) << "n " << n << " bucket " << b;
        EXPECT_EQ(kept_lo, lo) << "n " << n << " bucket " << b;
        EXPECT_EQ(kept_hi, hi) << "n " << n << " bucket " << b;
      }
    }
  }
}

TEST(LineEnvelope, AShortSeriesIsKeptWhole) {
  const std::vector<double> v = {3.0, -1.0, 2.0, 5.0, 4.0, 0.0, 1.0, 9.0};
  const std::vector<std::size_t> all = {0, 1, 2, 3, 4, 5, 6, 7};
  EXPECT_EQ(syntune::line_envelope(v, 2), all);  // 8 <= 4 * 2
  EXPECT_EQ(syntune::line_envelope(v, 0), all);
  // one bucket over 8 samples: first, least (-1 at 1), largest (9 at 7), last
  EXPECT_EQ(syntune::line_envelope(v, 1), (std::vector<std::size_t>{0, 1, 7}));
  EXPECT_TRUE(syntune::line_envelope({}, 5).empty());
}
