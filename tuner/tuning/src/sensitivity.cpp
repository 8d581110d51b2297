#include "syntune/tuner/sensitivity.hpp"

#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>

namespace syntune::tuner {

std::vector<double> worst_margins(const std::vector<Requirement>& requirements,
                                  const std::vector<ScenarioRun>& runs) {
  std::vector<double> out;
  for (const Requirement& r : requirements) {
    double worst = std::numeric_limits<double>::infinity();
    for (const ScenarioRun& run : runs) {
      const double m = run.result.diverged() ? -std::numeric_limits<double>::infinity()
                                             : r.margin_on(run.result, run.result.end_time);
      worst = std::isnan(m) ? m : std::min(worst, m);
      if (std::isnan(worst)) break;
    }
    out.push_back(worst);
  }
  return out;
}

Sensitivity sensitivity_at(const ExperimentObjective& training,
                           const std::vector<Requirement>& requirements,
                           const std::vector<double>& tuned, const std::vector<double>& min,
                           const std::vector<double>& max, double drift) {
  Sensitivity s;
  s.drift = drift;
  s.worst_margins = worst_margins(requirements, training.report(tuned, &s.cost));
  s.drifts.resize(2 * tuned.size());
  tbb::parallel_for(std::size_t{0}, s.drifts.size(), [&](std::size_t k) {
    ParameterDrift& d = s.drifts[k];
    d.parameter = k / 2;
    d.drift = k % 2 ? drift : -drift;
    const std::size_t i = d.parameter;
    const double moved = tuned[i] != 0.0 ? tuned[i] * (1.0 + d.drift) : d.drift * (max[i] - min[i]);
    d.value = std::clamp(moved, min[i], max[i]);
    d.clamped = d.value != moved;
    std::vector<double> values = tuned;
    values[i] = d.value;
    try {
      const std::vector<ScenarioRun> runs = training.report(values, &d.cost);
      d.worst_margins = worst_margins(requirements, runs);
      for (const ScenarioRun& r : runs) d.diverged = d.diverged || r.result.diverged();
    } catch (const std::exception&) {  // the loader refuses the drifted value
      d.cost = std::numeric_limits<double>::quiet_NaN();
      d.worst_margins.assign(requirements.size(), std::numeric_limits<double>::quiet_NaN());
    }
    d.feasible = !d.diverged;
    for (std::size_t q = 0; q < requirements.size(); ++q) {
      if (requirements[q].hard && !(d.worst_margins[q] >= 0.0)) d.feasible = false;
    }
  });
  s.simulations = static_cast<long>((1 + s.drifts.size()) * training.scenario_count());
  return s;
}

}  // namespace syntune::tuner
