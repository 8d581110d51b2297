#include "syntune/studies/weight_sweep.hpp"

#include <cmath>

#include "syntune/core/errors.hpp"
#include "syntune/tuner/pareto_objective.hpp"
#include "syntune/tuner/tuning_job.hpp"

namespace syntune::studies {

using namespace syntune::tuner;
using nlohmann::json;

TuningSpec scalarised_spec(const TuningSpec& pareto, double weight, std::int64_t budget,
                           std::uint64_t seed) {
  if (!(weight >= 0.0 && weight <= 1e12))
    throw InputError("weight sweep: a weight must be in [0, 1e12]");
  if (pareto.objectives.size() != 2)
    throw InputError(Location(pareto.source, "objectives"),
                     "a weight sweep needs exactly 2 objectives");
  json doc = pareto.document;
  doc.erase("objectives");
  doc.erase("experiment_patch");
  doc.erase("warm_start");
  doc["experiment"] = pareto.base;  // inline: no path to resolve
  doc["name"] = pareto.name + " (f1 + " + std::to_string(weight) + " f2)";
  json requirements = json::array();
  if (pareto.document.contains("requirements")) {
    for (const json& r : pareto.document["requirements"]) {
      if (r.value("kind", "hard") == "hard") requirements.push_back(r);
    }
  }
  for (std::size_t k = 0; k < 2; ++k) {
    const ObjectiveSpec& f = pareto.objectives[k];
    if (f.worst_case)
      throw InputError(Location(pareto.source, "objectives").index(k).key("aggregate"),
                       "a weight sweep sums mean objectives; \"max\" has no weighted-sum form");
    const double w = k == 0 ? 1.0 : weight;
    if (w == 0.0) continue;  // J = f_1: a soft requirement's weight is > 0
    for (std::size_t c : f.channels) {
      requirements.push_back({{"metric", to_string(f.metric)},
                              {"channel", c + 1},
                              {"max", 0},
                              {"kind", "soft"},
                              {"weight", w},
                              {"scale", 1}});
    }
  }
  doc["requirements"] = requirements;
  doc["cost"] = {{"channels", {{"rmse_e", 0}}},
                 {"aggregate", "mean"},
                 {"divergence_penalty", pareto.cost.divergence_penalty}};
  doc["optimiser"] = {{"budget", budget}, {"seed", seed}};
  TuningSpec out = load_tuning(doc, pareto.source + " (scalarised)", ".", pareto.plants);
  out.warm_start = pareto.warm_start;
  return out;
}

std::vector<SweepPoint> sweep_weights(const TuningSpec& pareto, const std::vector<double>& weights,
                                      std::int64_t budget_per_weight, std::uint64_t seed,
                                      const std::filesystem::path& out_dir) {
  const ParetoObjective training(pareto, pareto.scenarios);
  std::optional<ParetoObjective> holdout;
  if (!pareto.holdout.empty()) holdout.emplace(pareto, pareto.holdout);
  std::vector<SweepPoint> out;
  for (std::size_t k = 0; k < weights.size(); ++k) {
    const TuningSpec spec = scalarised_spec(pareto, weights[k], budget_per_weight, seed);
    TuningJobOptions options;
    options.out_dir = out_dir / ("w" + std::to_string(k + 1));
    options.plots = false;
    const TuningJobResult r = run_tuning_job(spec, options);
    SweepPoint p;
    p.weight = weights[k];
    p.values = r.summary.tuned_values();
    p.simulations = r.summary.simulations;
    const optimisers::VectorEvaluation t = training.values_of(p.values).evaluation;
    if (t.feasible) p.training = t.values;
    if (holdout) {
      const optimisers::VectorEvaluation h = holdout->values_of(p.values).evaluation;
      if (h.feasible) p.holdout = h.values;
    }
    out.push_back(std::move(p));
  }
  return out;
}

std::vector<double> log_spaced(double lo, double hi, int n) {
  std::vector<double> w;
  for (int k = 0; k < n; ++k) w.push_back(lo * std::pow(hi / lo, k / static_cast<double>(n - 1)));
  return w;
}

}  // namespace syntune::studies
