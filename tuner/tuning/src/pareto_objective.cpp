#include "syntune/tuner/pareto_objective.hpp"

#include <algorithm>
#include <cmath>
#include <exception>

namespace syntune::tuner {

using namespace syntune::optimisers;

ParetoObjective::ParetoObjective(const TuningSpec& spec, const std::vector<ScenarioSpec>& scenarios)
    : spec_(spec), scenarios_(spec, scenarios) {}

VectorEvaluation ParetoObjective::evaluate(std::span<const double> z) const {
  return values_of(spec_.space.to_physical(z), interrupt_).evaluation;
}

ObjectiveValues ParetoObjective::values_of(const std::vector<double>& values,
                                           const SimulationInterrupt& cut) const {
  ObjectiveValues out;
  VectorEvaluation& e = out.evaluation;
  const CostSpec& cost = spec_.cost;
  const auto failed = [&] {
    e.feasible = false;
    e.values.clear();
    e.rank = cost.failed_cost();
    e.status = EvaluationStatus::failed;
  };
  double rank = 0.0;
  try {
    out.runs = scenarios_.report(values, &rank, cut);
  } catch (const std::exception&) {
    failed();
    return out;
  }
  // a run the interrupt ended: no values at all (the searches discard it)
  if (cut.armed() && std::any_of(out.runs.begin(), out.runs.end(), [](const ScenarioRun& r) {
        return r.result.status == RunStatus::stopped;
      })) {
    failed();
    e.interrupted = true;
    return out;
  }
  e.simulations = static_cast<int>(out.runs.size());
  bool feasible = true;
  for (std::size_t s = 0; s < out.runs.size(); ++s) {
    const SimulationResult& r = out.runs[s].result;
    const double horizon = scenarios_.experiment(s).scenario.horizon;
    if (r.diverged()) {
      e.status = EvaluationStatus::diverged;
      feasible = false;
    } else if (hard_violation(cost.requirements, r, horizon) > 0.0) {
      feasible = false;
    }
  }
  if (!std::isfinite(rank) || rank >= cost.failed_cost()) {
    failed();
    return out;
  }
  if (!feasible) {
    e.rank = rank;
    return out;
  }
  double W = 0.0;
  for (const ScenarioRun& run : out.runs) W += run.weight;
  for (const ObjectiveSpec& f : spec_.objectives) {
    double v = 0.0;
    for (std::size_t s = 0; s < out.runs.size(); ++s) {
      const double g = f.on_run(out.runs[s].result, scenarios_.experiment(s).scenario.horizon);
      v = f.worst_case ? (s == 0 ? g : std::max(v, g)) : v + out.runs[s].weight * g / W;
    }
    if (!std::isfinite(v) || std::abs(v) > 1e100) {
      failed();
      return out;
    }
    e.values.push_back(v);
  }
  e.feasible = true;
  return out;
}

}  // namespace syntune::tuner
