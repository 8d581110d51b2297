#include "syntune/core/simulator.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <sstream>

#include "syntune/core/errors.hpp"
#include "syntune/core/integrators/runge_kutta4.hpp"
#include "syntune/core/math/random.hpp"
#include "syntune/core/validation.hpp"

namespace syntune {

const char* to_string(RunStatus status) {
  switch (status) {
    case RunStatus::completed:
      return "completed";
    case RunStatus::diverged:
      return "diverged";
    case RunStatus::stopped:
      return "stopped";
  }
  return "?";
}

long Scenario::sample_count() const {
  return std::max<long>(1, std::lround(std::ceil(horizon / Ts - 1e-9)));
}

void Scenario::validate(const Plant& plant, const Location& context) const {
  require_in(horizon, Range::positive(), context, "horizon");
  require_in(Ts, Range::positive(), context, "Ts");
  if (Ts > horizon) {
    throw InputError(context.key("Ts"),
                     message_number(Ts) + " must not exceed the horizon " + message_number(horizon),
                     InputError::Form::equals);
  }
  require_in(integrator.substeps, Range::closed(1, 1e6), context, "integrator.substeps");
  require_in(integrator.dormand_prince.rtol, Range::positive(), context, "integrator.rtol");
  require_in(integrator.dormand_prince.atol, Range::positive(), context, "integrator.atol");
  const int m = plant.channel_count();
  if (initial_state.size() != plant.state_dim()) {
    throw InputError(context.key("initial_state"),
                     "has " + std::to_string(initial_state.size()) + " entries; plant '" +
                         std::string(plant.type_name()) + "' has " +
                         std::to_string(plant.state_dim()) + " states",
                     InputError::Form::phrase);
  }
  if (static_cast<int>(references.size()) != m) {
    throw InputError(context.key("reference"),
                     "has " + std::to_string(references.size()) + " channels; the plant has " +
                         std::to_string(m),
                     InputError::Form::phrase);
  }
  if (!disturbances.empty() && static_cast<int>(disturbances.size()) != m) {
    throw InputError(context.key("disturbance"),
                     "has " + std::to_string(disturbances.size()) + " channels; the plant has " +
                         std::to_string(m),
                     InputError::Form::phrase);
  }
  for (const Disturbance& d : disturbances) {
    if (d.noise_count() > 4)
      throw InputError(context.key("disturbance"), "at most 4 noise terms per channel");
  }
  if (measurement_noise.size() != 0 && measurement_noise.size() != plant.state_dim()) {
    throw InputError(context.key("measurement_noise"),
                     "has " + std::to_string(measurement_noise.size()) +
                         " entries; the plant has " + std::to_string(plant.state_dim()) + " states",
                     InputError::Form::phrase);
  }
  for (Eigen::Index i = 0; i < measurement_noise.size(); ++i) {
    require_in(measurement_noise[i], Range::non_negative(), context, "measurement_noise");
  }
  require_in(mu_input_noise[0], Range::non_negative(), context, "fuzzy_input_noise");
  require_in(mu_input_noise[1], Range::non_negative(), context, "fuzzy_input_noise");
}

namespace {

constexpr int kMaxNoisePerChannel = 4;

// All state of one run. Built and destroyed inside simulate().
class Run {
 public:
  Run(const ClosedLoop& loop, const Scenario& sc, const RunOptions& opt)
      : loop_(loop),
        sc_(sc),
        opt_(opt),
        plant_(*loop.plant),
        model_(*loop.model),
        laws_(loop.controller->laws),
        nx_(plant_.state_dim()),
        m_(plant_.channel_count()),
        nz_(loop.controller->state_count()),
        measurement_rng_(make_stream(sc.seed, 1)),
        disturbance_rng_(make_stream(sc.seed, 2)),
        mu_noise_rng_(make_stream(sc.seed, 3)) {
    int offset = 0;
    for (int j = 0; j < m_; ++j) {
      z_offset_[j] = offset;
      offset += laws_[j]->state_count();
      signal_count_[j] = static_cast<int>(laws_[j]->signal_names().size());
      order_[j] = plant_.channel_order(j);
      // channels that follow the same reference share one evaluation
      same_reference_as_[j] = j;
      for (int i = 0; i < j; ++i) {
        if (order_[i] == order_[j] && sc.references[i] == sc.references[j]) {
          same_reference_as_[j] = i;
          break;
        }
      }
    }
    has_measurement_noise_ = sc.measurement_noise.size() > 0 && sc.measurement_noise.maxCoeff() > 0;
    has_mu_noise_ = sc.mu_input_noise[0] > 0 || sc.mu_input_noise[1] > 0;
    has_disturbance_ = false;
    for (const Disturbance& d : sc.disturbances) has_disturbance_ |= !d.is_zero();
    for (auto& row : held_noise_) row.fill(0.0);
    u_held_ = ChannelVector::Zero(m_);
    d_ = ChannelVector::Zero(m_);
  }

  SimulationResult execute();

 private:
  struct ControlOutput {
    ChannelVector u_demanded, u;
    std::array<bool, kMaxChannels> saturated{};
    std::array<std::array<double, kMaxOrder>, kMaxChannels> e{};
    std::array<std::array<double, kMaxOrder + 1>, kMaxChannels> yd{};
    std::array<std::array<double, kMaxLawSignals>, kMaxChannels> signals{};
  };
  // A residual entry of every sample: weight, channel, kind (0 e, 1 ė, 2 u, 3 Δu).
  struct ResidualTerm {
    double weight;
    int channel, kind;
  };

  // The residual entries RunOptions::residuals asks for. @throws InputError for a weight
  // vector of the wrong size.
  std::vector<ResidualTerm> make_residual_terms() const;
  // Appends sample k's residual entries; u_previous holds the last sample's u (Δu).
  void record_residuals(const std::vector<ResidualTerm>& terms, const ControlOutput& out, long k,
                        std::array<double, kMaxChannels>& u_previous,
                        SimulationResult& result) const;
  // Integrates the plant (and, in continuous mode, the law states) from t to t_next under
  // the sample's control output, then enforces the plant's constraints. False when the
  // adaptive integrator failed (the run has diverged).
  bool advance_sample(StateVector& X, StateVector& z, const std::array<double, kMaxStates>& zdot,
                      const ControlOutput& out, double t, double t_next, ControlOutput& stage_out,
                      std::array<LawEvents, kMaxChannels>& scratch_events, StateVector& x_buffer,
                      SimulationResult& result);

  // Controller at time t on measured state xm and controller states z.
  void control(double t, const StateVector& xm, const double* z, double* zdot, ControlOutput& out,
               std::array<LawEvents, kMaxChannels>& events) const {
    OutputDerivatives y;
    model_.output_derivatives(xm, y);
    ChannelVector v(m_);
    for (int j = 0; j < m_; ++j) {
      const int n = order_[j];
      const int same = same_reference_as_[j];
      if (same == j)
        sc_.references[j].evaluate(t, n, out.yd[j].data());
      else
        out.yd[j] = out.yd[same];
      for (int k = 0; k < n; ++k) out.e[j][k] = y.y[j][k] - out.yd[j][k];
      ChannelSignals in{
          t, n, out.e[j].data(), out.yd[j].data(), {mu_noise_[j][0], mu_noise_[j][1]}};
      v[j] = laws_[j]->demand(in, z + z_offset_[j], zdot + z_offset_[j], out.signals[j].data(),
                              events[j]);
    }
    out.u_demanded.resize(m_);
    model_.inverse_input(t, xm, v, out.u_demanded);
    out.u = out.u_demanded.cwiseMax(loop_.limits.input_min).cwiseMin(loop_.limits.input_max);
    for (int j = 0; j < m_; ++j) out.saturated[j] = out.u[j] != out.u_demanded[j];
  }

  void disturbance_at(double t) {
    if (!has_disturbance_) return;
    for (int j = 0; j < m_; ++j) d_[j] = sc_.disturbances[j].evaluate(t, held_noise_[j].data());
  }

  void draw_sample_noise() {
    if (has_mu_noise_) {
      for (int j = 0; j < m_; ++j) {
        mu_noise_[j][0] = mu_noise_rng_.symmetric(sc_.mu_input_noise[0]);
        mu_noise_[j][1] = mu_noise_rng_.symmetric(sc_.mu_input_noise[1]);
      }
    }
    if (has_measurement_noise_) {
      for (int i = 0; i < nx_; ++i)
        noise_[i] = measurement_rng_.symmetric(sc_.measurement_noise[i]);
    }
    if (has_disturbance_) {
      for (int j = 0; j < m_; ++j) {
        const auto& noises = sc_.disturbances[j].noises();
        for (std::size_t q = 0; q < noises.size(); ++q) {
          held_noise_[j][q] = disturbance_rng_.symmetric(noises[q].amplitude);
        }
      }
    }
  }

  StateVector measured(const StateVector& x) const {
    return has_measurement_noise_ ? StateVector(x + noise_.head(nx_)) : x;
  }

  // Integrates X over [t0, t1] with stage function f. Returns false if it could not.
  template <class F>
  bool advance(F&& f, StateVector& X, double t0, double t1, SimulationResult& result) {
    if (sc_.integrator.kind == IntegratorKind::rk4) {
      const int k = sc_.integrator.substeps;
      const double h = (t1 - t0) / k;
      for (int i = 0; i < k; ++i) rk4_step(f, t0 + i * h, h, X);
      return true;
    }
    return dormand_prince_advance(f, t0, t1, X, dp_step_, sc_.integrator.dormand_prince,
                                  result.integrator_steps);
  }

  // True if the plant state x[0..nx) is finite and within its bounds.
  bool state_ok(const double* x, double t, SimulationResult& result) const {
    for (int i = 0; i < nx_; ++i) {
      if (!std::isfinite(x[i])) {
        return diverge(result, t, "state " + plant_.shape().state_names[i] + " is not finite");
      }
      if (std::abs(x[i]) > loop_.limits.state_bound[i]) {
        std::ostringstream os;
        os << "|" << plant_.shape().state_names[i] << "| = " << std::abs(x[i])
           << " exceeds its bound " << loop_.limits.state_bound[i];
        return diverge(result, t, os.str());
      }
    }
    return true;
  }

  bool input_ok(const ChannelVector& u, double t, SimulationResult& result) const {
    for (int j = 0; j < m_; ++j) {
      if (!std::isfinite(u[j])) {
        return diverge(result, t, "demanded " + plant_.shape().input_names[j] + " is not finite");
      }
      if (std::abs(u[j]) > loop_.limits.input_hard_bound) {
        std::ostringstream os;
        os << "demanded |" << plant_.shape().input_names[j] << "| = " << std::abs(u[j])
           << " exceeds the hard bound " << loop_.limits.input_hard_bound;
        return diverge(result, t, os.str());
      }
    }
    return true;
  }

  static bool diverge(SimulationResult& result, double t, std::string reason) {
    result.status = RunStatus::diverged;
    result.end_time = t;
    result.reason = std::move(reason);
    return false;
  }

  std::vector<std::string> trace_columns() const;
  void log_sample(double t, const StateVector& x, const ControlOutput& out, Trace& trace) const;

  const ClosedLoop& loop_;
  const Scenario& sc_;
  const RunOptions& opt_;
  const Plant& plant_;
  const Plant& model_;
  const std::vector<std::shared_ptr<const ChannelLaw>>& laws_;
  const int nx_, m_, nz_;
  std::array<int, kMaxChannels> z_offset_{}, signal_count_{}, order_{}, same_reference_as_{};
  SplitMix64 measurement_rng_, disturbance_rng_, mu_noise_rng_;
  bool has_measurement_noise_ = false, has_disturbance_ = false, has_mu_noise_ = false;
  std::array<std::array<double, 2>, kMaxChannels> mu_noise_{};
  StateVector noise_ = StateVector::Zero(kMaxStates);
  std::array<std::array<double, kMaxNoisePerChannel>, kMaxChannels> held_noise_{};
  ChannelVector u_held_, d_;
  double dp_step_ = 0.0;
};

std::vector<std::string> Run::trace_columns() const {
  const PlantShape& shape = plant_.shape();
  std::vector<std::string> cols{"t"};
  for (const auto& s : shape.state_names) cols.push_back(s);
  for (int j = 0; j < m_; ++j) {
    const std::string& y = shape.output_names[j];
    cols.push_back(y + "_ref");
    cols.push_back(y + "_e");
    cols.push_back(y + "_de");
    cols.push_back(shape.input_names[j]);
    cols.push_back(shape.input_names[j] + "_demanded");
    for (std::string_view s : laws_[j]->signal_names()) cols.push_back(y + "_" + std::string(s));
  }
  return cols;
}

void Run::log_sample(double t, const StateVector& x, const ControlOutput& out, Trace& trace) const {
  std::array<double, 256> row{};
  std::size_t c = 0;
  row[c++] = t;
  for (int i = 0; i < nx_; ++i) row[c++] = x[i];
  for (int j = 0; j < m_; ++j) {
    row[c++] = out.yd[j][0];
    row[c++] = out.e[j][0];
    row[c++] = out.e[j][1];
    row[c++] = out.u[j];
    row[c++] = out.u_demanded[j];
    for (int s = 0; s < signal_count_[j]; ++s) row[c++] = out.signals[j][s];
  }
  trace.append_row(std::span<const double>(row.data(), c));
}

SimulationResult Run::execute() {
  SimulationResult result;
  const double Ts = sc_.Ts;
  const long N = sc_.sample_count();
  const bool continuous = sc_.mode == ControlMode::continuous;

  std::vector<ChannelMetricsAccumulator> metrics;
  metrics.reserve(static_cast<std::size_t>(m_));
  for (int j = 0; j < m_; ++j) {
    const Reference& ref = sc_.references[static_cast<std::size_t>(j)];
    metrics.emplace_back(
        opt_.metrics, Ts,
        ChannelTarget{N, ref.step_target(static_cast<double>(N - 1) * Ts), ref.scale()});
  }
  result.events.assign(m_, LawEvents{});
  result.saturated_samples.assign(m_, 0);
  result.plant_events.assign(plant_.event_names().size(), 0);
  std::array<LawEvents, kMaxChannels> events{}, scratch_events{};
  result.horizon_samples = N;
  const std::vector<ResidualTerm> residual_terms = make_residual_terms();
  result.residuals.reserve(static_cast<std::size_t>(N) * residual_terms.size());
  std::array<double, kMaxChannels> u_previous{};
  std::vector<PartialSums> partial(opt_.stop_when ? m_ : 0);
  if (opt_.record_trace) {
    result.trace = Trace(trace_columns());
    result.trace.reserve_rows(static_cast<std::size_t>(N / opt_.trace_every + 1));
  }

  // X = [x; z] in continuous mode, x alone in sampled mode.
  StateVector X(continuous ? nx_ + nz_ : nx_);
  X.head(nx_) = sc_.initial_state;
  if (continuous) X.tail(nz_).setZero();
  StateVector z = StateVector::Zero(nz_);
  std::array<double, kMaxStates> zdot{};
  ControlOutput out, stage_out;
  StateVector x_buffer(nx_), x_measured(nx_);
  OutputDerivatives y_true;

  result.end_time = sc_.horizon;
  if (!state_ok(X.data(), 0.0, result)) {
    result.final_state = X.head(nx_);
    return result;
  }

  for (long k = 0; k < N; ++k) {
    const double t = static_cast<double>(k) * Ts;
    const double t_next = static_cast<double>(k + 1) * Ts;
    draw_sample_noise();
    if (continuous) x_buffer = X.head(nx_);
    const StateVector& x = continuous ? x_buffer : X;
    const double* zk = continuous ? X.data() + nx_ : z.data();
    if (has_measurement_noise_) x_measured = x + noise_.head(nx_);
    control(t, has_measurement_noise_ ? x_measured : x, zk, zdot.data(), out, events);
    if (!input_ok(out.u_demanded, t, result)) break;

    // Metrics and trace use the true error.
    if (has_measurement_noise_) {
      plant_.output_derivatives(x, y_true);
      for (int j = 0; j < m_; ++j)
        for (int q = 0; q < 2; ++q) out.e[j][q] = y_true.y[j][q] - out.yd[j][q];
    }
    for (int j = 0; j < m_; ++j) {
      metrics[j].add(t, out.e[j][0], out.e[j][1], out.yd[j][0], out.u[j], out.saturated[j]);
      result.saturated_samples[j] += out.saturated[j];
    }
    if (opt_.record_trace && k % opt_.trace_every == 0) log_sample(t, x, out, result.trace);
    if (!residual_terms.empty()) record_residuals(residual_terms, out, k, u_previous, result);
    result.samples = k + 1;
    if (opt_.stop_when && (k + 1) % opt_.stop_check_every == 0 && k + 1 < N) {
      for (int j = 0; j < m_; ++j) partial[j] = metrics[j].partial();
      if (opt_.stop_when(std::span<const PartialSums>(partial))) {
        result.status = RunStatus::stopped;
        result.end_time = t_next;
        result.reason = "stopped early by RunOptions::stop_when";
        break;
      }
    }

    if (!advance_sample(X, z, zdot, out, t, t_next, stage_out, scratch_events, x_buffer, result))
      break;
    if (!state_ok(X.data(), t_next, result)) break;
  }

  for (int j = 0; j < m_; ++j) {
    result.channels.push_back(metrics[j].finish());
    result.events[j] = events[j];
  }
  result.final_state = X.head(nx_);
  if (!residual_terms.empty()) {
    result.residuals.resize(static_cast<std::size_t>(N) * residual_terms.size(),
                            opt_.residuals.fill);
  }
  return result;
}

std::vector<Run::ResidualTerm> Run::make_residual_terms() const {
  std::vector<ResidualTerm> terms;
  if (!opt_.residuals.enabled()) return terms;
  const std::vector<double>* w[4] = {&opt_.residuals.e, &opt_.residuals.de, &opt_.residuals.u,
                                     &opt_.residuals.du};
  for (int q = 0; q < 4; ++q) {
    if (!w[q]->empty() && static_cast<int>(w[q]->size()) != m_) {
      throw InputError("RunOptions::residuals: a weight vector needs one weight per channel");
    }
  }
  for (int j = 0; j < m_; ++j)
    for (int q = 0; q < 4; ++q)
      if (!w[q]->empty() && (*w[q])[j] != 0.0) terms.push_back({(*w[q])[j], j, q});
  return terms;
}

void Run::record_residuals(const std::vector<ResidualTerm>& terms, const ControlOutput& out, long k,
                           std::array<double, kMaxChannels>& u_previous,
                           SimulationResult& result) const {
  if (k == 0)
    for (int j = 0; j < m_; ++j) u_previous[j] = out.u[j];
  for (const ResidualTerm& r : terms) {
    const int j = r.channel;
    const double v = r.kind == 0   ? out.e[j][0]
                     : r.kind == 1 ? out.e[j][1]
                     : r.kind == 2 ? out.u[j]
                                   : out.u[j] - u_previous[j];
    result.residuals.push_back(r.weight * v);
  }
  for (int j = 0; j < m_; ++j) u_previous[j] = out.u[j];
}

bool Run::advance_sample(StateVector& X, StateVector& z, const std::array<double, kMaxStates>& zdot,
                         const ControlOutput& out, double t, double t_next,
                         ControlOutput& stage_out,
                         std::array<LawEvents, kMaxChannels>& scratch_events, StateVector& x_buffer,
                         SimulationResult& result) {
  const bool continuous = sc_.mode == ControlMode::continuous;
  const double Ts = sc_.Ts;
  bool advanced = false;
  if (continuous) {
    auto f = [&](double tau, const StateVector& Xs, StateVector& Xd) {
      const StateVector xs = Xs.head(nx_);
      std::array<double, kMaxStates> zd{};
      control(tau, measured(xs), Xs.data() + nx_, zd.data(), stage_out, scratch_events);
      disturbance_at(tau);
      StateVector xd(nx_);
      plant_.dynamics(tau, xs, stage_out.u, d_, xd);
      Xd.resize(Xs.size());
      Xd.head(nx_) = xd;
      for (int i = 0; i < nz_; ++i) Xd[nx_ + i] = zd[i];
    };
    advanced = advance(f, X, t, t_next, result);
  } else {
    u_held_ = out.u;
    auto f = [&](double tau, const StateVector& xs, StateVector& xd) {
      disturbance_at(tau);
      xd.resize(nx_);
      plant_.dynamics(tau, xs, u_held_, d_, xd);
    };
    advanced = advance(f, X, t, t_next, result);
    for (int i = 0; i < nz_; ++i) z[i] += Ts * zdot[i];
  }
  if (!advanced) {
    const DormandPrinceFailure why = result.integrator_steps.failure;
    diverge(result, t_next,
            why == DormandPrinceFailure::max_steps
                ? "the adaptive integrator reached max_steps = " +
                      std::to_string(sc_.integrator.dormand_prince.max_steps) +
                      " in one sample interval (scenario.integrator.max_steps)"
            : why == DormandPrinceFailure::non_finite_error
                ? std::string("the adaptive integrator's error estimate is not finite")
                : std::string("the adaptive integrator's step size collapsed below 1e-14 Ts"));
    return false;
  }
  if (!result.plant_events.empty()) {
    if (continuous) {
      x_buffer = X.head(nx_);
      plant_.enforce_constraints(x_buffer, result.plant_events.data());
      X.head(nx_) = x_buffer;
    } else {
      plant_.enforce_constraints(X, result.plant_events.data());
    }
  }
  return true;
}

}  // namespace

void require_trace_fits(const Plant& plant, const Scenario& scenario, int trace_every) {
  const double rows = std::ceil(scenario.horizon / scenario.Ts) / trace_every;
  const double values =
      rows * (1.0 + plant.state_dim() + plant.channel_count() * (5 + kMaxLawSignals));
  if (values > 2e8) {
    throw InputError(Location("outputs.trace_every"),
                     std::to_string(trace_every) + ": the trace would hold " +
                         std::to_string(static_cast<long>(rows)) +
                         " rows; raise trace_every, or set outputs.trace and outputs.plot to false",
                     InputError::Form::equals);
  }
}

SimulationResult simulate(const ClosedLoop& loop, const Scenario& scenario,
                          const RunOptions& options) {
  SYNTUNE_DEMAND(loop.plant && loop.model && loop.controller);
  const Plant& plant = *loop.plant;
  if (loop.model->channel_count() != plant.channel_count() ||
      loop.model->state_dim() != plant.state_dim()) {
    throw InputError("the controller's model and the plant differ in shape");
  }
  if (loop.controller->channel_count() != plant.channel_count()) {
    throw InputError("controller has " + std::to_string(loop.controller->channel_count()) +
                     " channel laws; the plant has " + std::to_string(plant.channel_count()) +
                     " channels");
  }
  for (int j = 0; j < plant.channel_count(); ++j) {
    loop.controller->laws[j]->check_order(plant.channel_order(j));
  }
  if (options.trace_every < 1) throw InputError("trace_every must be >= 1");
  scenario.validate(plant, "scenario");
  if (options.record_trace) require_trace_fits(plant, scenario, options.trace_every);
  Run run(loop, scenario, options);
  return run.execute();
}

}  // namespace syntune
