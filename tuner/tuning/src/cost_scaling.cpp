#include "syntune/tuner/cost_scaling.hpp"

#include <cmath>

#include "syntune/core/errors.hpp"
#include "syntune/tuner/experiment_objective.hpp"

namespace syntune::tuner {

std::vector<CostScale> normalise_cost_at_start(TuningSpec& spec) {
  std::vector<CostScale> scales;
  if (!spec.cost.normalise_at_start) return scales;
  const std::vector<double> start = spec.warm_start ? *spec.warm_start : spec.space.start_values();
  std::vector<ScenarioRun> runs;
  {
    const ExperimentObjective training(spec, spec.scenarios);
    runs = training.report(start, nullptr);
  }
  double W = 0.0;
  for (const ScenarioRun& r : runs) {
    W += r.weight;
    if (r.result.diverged()) {
      throw InputError(Location(spec.source, "cost.normalise"),
                       "'start' needs a start that completes, and it diverges on scenario '" +
                           r.name + "' at t = " + std::to_string(r.result.end_time) +
                           " s: its figures cannot scale the cost");
    }
  }
  // T₀ of a term from its per-scenario value
  const auto mean_of = [&](auto term) {
    double t = 0.0;
    for (const ScenarioRun& r : runs) t += r.weight / W * term(r.result);
    return t;
  };
  const auto scale = [&](double& weight, const std::string& name, double t0) {
    if (weight == 0.0) return;
    scales.emplace_back(name, std::isfinite(t0) && t0 > 0.0 ? t0 : 0.0);
    if (scales.back().second > 0.0) weight /= t0;
  };
  CostSpec& c = spec.cost;
  for (std::size_t j = 0; j < c.channels.size(); ++j) {
    ChannelCostWeights& w = c.channels[j];
    const std::string at = "[" + std::to_string(j + 1) + "]";
    const auto channel = [&](double ChannelMetrics::*field) {
      return mean_of([&](const SimulationResult& r) { return r.channels.at(j).*field; });
    };
    scale(w.rmse_e, "rmse_e" + at, channel(&ChannelMetrics::rmse_e));
    scale(w.rmse_de, "rmse_de" + at, channel(&ChannelMetrics::rmse_de));
    scale(w.nmse_percent, "nmse_percent" + at, channel(&ChannelMetrics::nmse_percent));
    scale(w.iae, "iae" + at, channel(&ChannelMetrics::iae));
    scale(w.itae, "itae" + at, channel(&ChannelMetrics::itae));
  }
  const auto summed = [&](auto per_channel) {
    return mean_of([&](const SimulationResult& r) {
      double t = 0.0;
      for (const ChannelMetrics& m : r.channels) t += per_channel(m);
      return t;
    });
  };
  scale(c.effort, "effort", summed([](const ChannelMetrics& m) { return m.effort; }));
  scale(c.total_variation, "total_variation",
        summed([](const ChannelMetrics& m) { return m.total_variation; }));
  const double limit = c.max_u_limit;
  scale(c.max_u_weight, "max_u",
        summed([&](const ChannelMetrics& m) { return std::max(0.0, m.max_abs_u - limit); }));
  return scales;
}

}  // namespace syntune::tuner
