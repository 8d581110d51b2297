#pragma once
// Closed-loop simulation: signals → controller → plant → integrator → metrics.
//
// Sampled mode (default): the controller runs every Ts on the measured state
// x̂ = x + noise and its u is held (zero-order hold) while the plant is integrated over
// the sample by RK4 (k sub-steps) or adaptive Dormand–Prince 5(4); the controller's
// own states z (e.g. the integral of eq. (4)) advance by forward Euler, z ← z + Ts·ż,
// as on an embedded controller.
//
// Continuous mode: the controller is evaluated at every integrator stage and z is
// integrated together with the plant, [ẋ; ż] = [F(t, x, u(t, x, z), d); ż(t, x, z)];
// this is the paper's continuous-time design, and the mode in which the closed loop
// follows the analytic ψ(t) curve.
//
// A run stops as diverged, with the time and the reason, when a state or input is
// non-finite, a state exceeds its bound, a demanded |u| exceeds the hard bound, or the
// adaptive integrator cannot advance. It never throws for that.
//
// simulate() is a pure function of its arguments: plants and controller definitions
// are shared const objects, all run state lives inside the call, noise streams come
// from Scenario::seed. So any number of runs may execute on parallel threads.
#include <array>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "syntune/core/controllers/controller.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/core/integrators/dormand_prince.hpp"
#include "syntune/core/metrics.hpp"
#include "syntune/core/plant.hpp"
#include "syntune/core/signals/disturbance.hpp"
#include "syntune/core/signals/reference.hpp"
#include "syntune/core/trace.hpp"

namespace syntune {

enum class IntegratorKind { rk4, dormand_prince };
enum class ControlMode { sampled, continuous };

struct IntegratorOptions {
  IntegratorKind kind = IntegratorKind::rk4;
  int substeps = 1;  ///< RK4 steps per sample interval, ≥ 1
  DormandPrinceOptions dormand_prince;
};

struct Scenario {
  double horizon = 20.0;  ///< s, > 0
  double Ts = 1e-3;       ///< controller sample time, s, > 0
  ControlMode mode = ControlMode::sampled;
  IntegratorOptions integrator;
  StateVector initial_state;
  std::vector<Reference> references;      ///< one per channel
  std::vector<Disturbance> disturbances;  ///< empty (none) or one per channel
  /// Bound a_i of uniform noise U[−a_i, a_i] on each measured state; empty for none.
  StateVector measurement_noise;
  /// Bounds (a_e, a_ė) of uniform noise added to every channel's µ-schedule inputs |e|,
  /// |ė|, drawn per sample (the paper's Figs. 8 and 14); zero for none.
  std::array<double, 2> mu_input_noise{0.0, 0.0};
  std::uint64_t seed = 1;

  /// @throws InputError if the sizes do not fit the plant or a value is out of range.
  void validate(const class Plant& plant, const Location& context) const;
  /// The samples of a run, N = ceil(horizon/Ts) and at least 1; a horizon within 1e-9
  /// samples of a whole number counts that number (20 s at 1 ms is 20 000 samples, though
  /// 20/0.001 is 19999.999999999996 in doubles).
  long sample_count() const;
};

/// The loop to simulate. The pointed-to objects must outlive the call.
struct ClosedLoop {
  const Plant* plant = nullptr;  ///< true dynamics
  const Plant* model = nullptr;  ///< the controller's model (nominal parameters)
  const Controller* controller = nullptr;
  PlantLimits limits;
};

/// Least-squares residuals recorded sample by sample without a trace, for Gauss–Newton
/// tuners. Per sample k and channel j, in this order, each entry whose weight is not 0:
///   e[j]·e_j,k,   de[j]·ė_j,k,   u[j]·u_j,k,   du[j]·(u_j,k − u_j,k−1)   (u_j,−1 = u_j,0)
/// With e[j] = √(w/N), Σ r² = w·RMSE(e)²; with u[j] = √(λ·Ts), Σ r² = λ·effort. A weight
/// vector is empty (no entries) or has one weight per channel. The vector always has
/// N·(entries per sample) values: when a run diverges or stops early, the samples it did
/// not reach are filled with `fill` (a large error: a cut-short run never looks better).
struct ResidualOptions {
  std::vector<double> e, de, u, du;
  double fill = 1e3;
  bool enabled() const { return !e.empty() || !de.empty() || !u.empty() || !du.empty(); }
};

struct RunOptions {
  bool record_trace = false;
  int trace_every = 1;  ///< log every k-th sample, ≥ 1
  MetricsOptions metrics;
  ResidualOptions residuals;
  /// Early stop (a tuner's pruning): called every `stop_check_every` samples with the
  /// partial sums of every channel; returning true ends the run with status `stopped`.
  /// Must be cheap and must not throw.
  std::function<bool(std::span<const PartialSums>)> stop_when;
  int stop_check_every = 64;
};

/// completed: ran to the horizon; diverged: see SimulationResult::reason; stopped: ended
/// early by RunOptions::stop_when (the metrics cover the samples run).
enum class RunStatus { completed, diverged, stopped };

struct SimulationResult {
  RunStatus status = RunStatus::completed;
  double end_time = 0.0;  ///< horizon, or the time of divergence
  std::string reason;     ///< empty when completed
  std::vector<ChannelMetrics> channels;
  std::vector<LawEvents> events;        ///< per channel
  std::vector<long> saturated_samples;  ///< per input
  std::vector<long> plant_events;       ///< per Plant::event_names() entry: samples active
  DormandPrinceStats integrator_steps;  ///< adaptive integrator only
  StateVector final_state;
  Trace trace;                    ///< empty unless RunOptions::record_trace
  std::vector<double> residuals;  ///< empty unless RunOptions::residuals is enabled
  long samples = 0;               ///< samples run (N when completed)
  long horizon_samples = 0;       ///< N = ⌈horizon/Ts⌉

  bool diverged() const { return status == RunStatus::diverged; }
};

/// Refuses a trace too large for memory (about 1.6 GB of values: N/trace_every rows of t,
/// the state and each channel's signals).
/// @throws InputError at outputs.trace_every, naming the rows it would hold.
void require_trace_fits(const Plant& plant, const Scenario& scenario, int trace_every);

/// @throws InputError for inconsistent inputs (sizes, orders); never for divergence.
SimulationResult simulate(const ClosedLoop& loop, const Scenario& scenario,
                          const RunOptions& options);

const char* to_string(RunStatus status);

}  // namespace syntune
