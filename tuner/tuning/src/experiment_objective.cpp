#include "syntune/tuner/experiment_objective.hpp"

#include <tbb/parallel_for.h>
#include <cmath>
#include <exception>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

using nlohmann::json;

ExperimentObjective::ExperimentObjective(const TuningSpec& spec,
                                         const std::vector<ScenarioSpec>& scenarios)
    : spec_(spec) {
  if (scenarios.empty()) throw InputError(Location(spec.source, ""), "no scenario to evaluate");
  for (const ScenarioSpec& s : scenarios) {
    Built b{s,
            spec.load(spec.scenario_document(s), spec.source + ": scenario '" + s.name + "'"),
            {},
            0};
    runs_.push_back(std::move(b));
    weights_.push_back(s.weight);
    total_weight_ += s.weight;
  }
  orders_ = runs_.front().experiment.plant->shape().channel_orders;
  for (std::size_t i = 0; i < spec.cost.requirements.size(); ++i) {
    const Requirement& q = spec.cost.requirements[i];
    if (!needs_step_reference(q.metric)) continue;
    for (const Built& b : runs_) {
      const Scenario& sc = b.experiment.scenario;
      if (q.channel < sc.references.size() && !sc.references[q.channel].step_target(sc.horizon)) {
        throw InputError(Location(spec.source, "requirements").index(i).key("metric"),
                         std::string(to_string(q.metric)) +
                             " needs a step-like reference (a constant or steps of one sign, "
                             "no sines); scenario '" +
                             b.spec.name + "' gives channel " + std::to_string(q.channel + 1) +
                             " another one");
      }
    }
  }
  // Residual form: e·√(w_s/W · w/N) for RMSE(e) (and NMSE, IAE, ITAE as surrogates),
  // ė·√(w_s/W · w/N), u·√(w_s/W · λ·Ts) for effort, Δu·√(w_s/W · λ_tv) for TV.
  for (Built& b : runs_) {
    const Scenario& sc = b.experiment.scenario;
    const long N = sc.sample_count();
    const double share = b.spec.weight / total_weight_;
    const std::size_t m = spec.cost.channels.size();
    std::vector<double> e(m), de(m), u(m), du(m);
    std::size_t terms = 0;
    for (std::size_t j = 0; j < m; ++j) {
      const ChannelCostWeights& w = spec.cost.channels[j];
      const double we = w.rmse_e + w.nmse_percent + w.iae + w.itae;
      e[j] = std::sqrt(share * we / static_cast<double>(N));
      de[j] = std::sqrt(share * w.rmse_de / static_cast<double>(N));
      u[j] = std::sqrt(share * spec.cost.effort * sc.Ts);
      du[j] = std::sqrt(share * spec.cost.total_variation);
      terms += (e[j] != 0) + (de[j] != 0) + (u[j] != 0) + (du[j] != 0);
    }
    b.residuals.e = e;
    b.residuals.de = de;
    b.residuals.u = u;
    b.residuals.du = du;
    b.residual_size = static_cast<std::size_t>(N) * terms;
    // a cut-short run: the missing entries carry the penalty, Σ fill² = share·P
    b.residuals.fill = terms == 0 ? 0.0
                                  : std::sqrt(share * spec.cost.divergence_penalty /
                                              static_cast<double>(b.residual_size));
    residual_count_ += b.residual_size;
  }
}

std::shared_ptr<const Controller> ExperimentObjective::controller(
    const std::vector<double>& values) const {
  json section = spec_.resolved["controller"];
  json doc = json::object();
  doc["controller"] = std::move(section);
  spec_.space.apply_values(values, doc);
  JsonObject c(doc["controller"], spec_.source, "controller");
  return load_controller(c, orders_);
}

PartResult ExperimentObjective::evaluate_part(std::span<const double> z, std::size_t k,
                                              double prune_above,
                                              std::span<const double> earlier) const {
  std::shared_ptr<const Controller> ctrl;
  try {
    ctrl = controller(spec_.space.to_physical(z));
  } catch (const std::exception&) {
    return {0.0, PartStatus::refused};
  }
  const CostSpec& cost = spec_.cost;
  // what the scenarios before this one contribute (mean, cvar) and the worst of them (max),
  // summed in their order
  double accumulated = 0.0, worst = 0.0;
  for (std::size_t j = 0; j < earlier.size(); ++j) {
    accumulated += runs_[j].spec.weight / total_weight_ * earlier[j];
    worst = std::max(worst, earlier[j]);
  }
  const Built& b = runs_[k];
  const double share = b.spec.weight / total_weight_;
  RunOptions options = b.experiment.run_options;
  options.record_trace = false;
  double bound = 0.0;
  bool interrupted = false;
  const bool prunes = std::isfinite(prune_above);
  if (prunes || interrupt_.armed()) {
    const long N = b.experiment.scenario.sample_count();
    const double Ts = b.experiment.scenario.Ts;
    options.stop_when = [&, N, Ts, share](std::span<const PartialSums> partial) {
      if (interrupt_.fired()) return interrupted = true;
      if (!prunes) return false;
      bound = std::min(cost.lower_bound(partial, N, Ts), cost.divergence_penalty);
      return cost.aggregation == Aggregation::max ? std::max(worst, bound) >= prune_above
                                                  : accumulated + share * bound >= prune_above;
    };
  }
  ClosedLoop loop = b.experiment.closed_loop();
  loop.controller = ctrl.get();
  try {
    const SimulationResult r = simulate(loop, b.experiment.scenario, options);
    // cut short by the interrupt: no cost at all (reported failed; every search discards it)
    if (interrupted) return {0.0, PartStatus::interrupted};
    if (r.status == RunStatus::stopped) return {bound, PartStatus::stopped};
    const CostSpec::ScenarioOutcome o = cost.outcome(r, b.experiment.scenario.horizon);
    return {o.cost, o.diverged ? PartStatus::diverged : PartStatus::completed, o.hard_violation};
  } catch (const std::exception&) {
    return {0.0, PartStatus::threw};
  }
}

Evaluation ExperimentObjective::combine(std::span<const PartResult> parts,
                                        double prune_above) const {
  const CostSpec& cost = spec_.cost;
  Evaluation out;
  std::vector<double> costs(runs_.size(), 0.0);  // scenarios not run contribute their bound 0
  std::vector<CostSpec::ScenarioOutcome> outcomes(runs_.size());
  bool diverged = false, pruned = false;
  for (std::size_t s = 0; s < parts.size(); ++s) {
    const PartResult& p = parts[s];
    if (p.status == PartStatus::refused) {  // the candidate's controller cannot be built
      out.cost = cost.failed_cost();
      out.status = EvaluationStatus::failed;
      return out;
    }
    ++out.simulations;
    if (p.status == PartStatus::threw || p.status == PartStatus::interrupted) {
      out.cost = cost.failed_cost();
      out.status = EvaluationStatus::failed;
      out.interrupted = p.status == PartStatus::interrupted;
      return out;
    }
    costs[s] = p.cost;
    outcomes[s] = {p.cost, p.violation, p.status == PartStatus::diverged,
                   p.status == PartStatus::completed && p.cost >= cost.failed_cost()};
    pruned |= p.status == PartStatus::stopped;
    diverged |= p.status == PartStatus::diverged;
  }
  // pruned: the aggregate with bounds is a lower bound of every case of candidate_cost
  out.cost = pruned ? cost.aggregate(costs, weights_) : cost.candidate_cost(outcomes, weights_);
  if (!std::isfinite(out.cost) || (!pruned && out.cost >= cost.failed_cost())) {
    out.cost = cost.failed_cost();
    out.status = EvaluationStatus::failed;
  } else if (pruned) {
    out.status = EvaluationStatus::pruned;
    out.cost = std::max(out.cost, prune_above);
  } else if (diverged) {
    out.status = EvaluationStatus::diverged;
  }
  return out;
}

Evaluation ExperimentObjective::residuals(std::span<const double> z, std::span<double> r) const {
  Evaluation out;
  std::shared_ptr<const Controller> ctrl;
  const auto fail = [&] {
    std::fill(r.begin(), r.end(), 0.0);
    out.cost = spec_.cost.failed_cost();
    out.status = EvaluationStatus::failed;
    return out;
  };
  if (r.size() != residual_count_) return fail();
  try {
    ctrl = controller(spec_.space.to_physical(z));
  } catch (const std::exception&) {
    return fail();
  }
  std::vector<CostSpec::ScenarioOutcome> outcomes(runs_.size());
  std::size_t offset = 0;
  bool diverged = false;
  for (std::size_t s = 0; s < runs_.size(); ++s) {
    const Built& b = runs_[s];
    RunOptions options = b.experiment.run_options;
    options.record_trace = false;
    options.residuals = b.residuals;
    bool interrupted = false;
    if (interrupt_.armed())
      options.stop_when = [&](std::span<const PartialSums>) {
        return interrupted = interrupt_.fired();
      };
    ClosedLoop loop = b.experiment.closed_loop();
    loop.controller = ctrl.get();
    ++out.simulations;
    try {
      const SimulationResult res = simulate(loop, b.experiment.scenario, options);
      if (interrupted) {  // cut short by the interrupt (see the header)
        fail();
        out.interrupted = true;
        return out;
      }
      if (res.residuals.size() != b.residual_size) return fail();
      for (std::size_t i = 0; i < res.residuals.size(); ++i) {
        const double v = res.residuals[i];
        r[offset + i] = std::isfinite(v) ? v : b.residuals.fill;
      }
      outcomes[s] = spec_.cost.outcome(res, b.experiment.scenario.horizon);
      diverged |= res.diverged();
    } catch (const std::exception&) {
      return fail();
    }
    offset += b.residual_size;
  }
  out.cost = spec_.cost.candidate_cost(outcomes, weights_);
  // as evaluate() judges the same point: a cost at the failure cost is a failure
  if (!std::isfinite(out.cost) || out.cost >= spec_.cost.failed_cost()) return fail();
  if (diverged) out.status = EvaluationStatus::diverged;
  return out;
}

std::vector<ScenarioRun> ExperimentObjective::report(const std::vector<double>& values,
                                                     double* aggregate,
                                                     const SimulationInterrupt& cut) const {
  const std::shared_ptr<const Controller> ctrl = controller(values);
  // one run per scenario, side by side; each writes only its own slot
  std::vector<ScenarioRun> out(runs_.size());
  std::vector<CostSpec::ScenarioOutcome> outcomes(runs_.size());
  tbb::parallel_for(std::size_t{0}, runs_.size(), [&](std::size_t k) {
    const Built& b = runs_[k];
    RunOptions options = b.experiment.run_options;
    options.record_trace = false;
    if (cut.armed())
      options.stop_when = [&cut](std::span<const PartialSums>) { return cut.fired(); };
    ClosedLoop loop = b.experiment.closed_loop();
    loop.controller = ctrl.get();
    out[k] = ScenarioRun{b.spec.name, b.spec.weight, 0.0,
                         simulate(loop, b.experiment.scenario, options)};
    outcomes[k] = spec_.cost.outcome(out[k].result, b.experiment.scenario.horizon);
    out[k].cost = outcomes[k].cost;
  });
  if (aggregate) *aggregate = spec_.cost.candidate_cost(outcomes, weights_);
  return out;
}

}  // namespace syntune::tuner
