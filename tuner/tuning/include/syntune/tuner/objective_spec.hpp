#pragma once
// The objectives of a multi-objective tuning file (a Pareto front, pareto_job.hpp):
//
//   "objectives": [
//     {"name": "tracking", "metric": "rmse_e"},                  every channel, summed
//     {"name": "ripple", "metric": "ripple_rms", "channels": [1, 2], "aggregate": "mean",
//      "reference": 5}
//   ]
//
// Two or three objectives, each to be minimised. Objective k of a candidate on a set of
// scenarios s with weights w_s (W = Σ w_s) and channels C (1-based in the file):
//
//   g_s = Σ_{c ∈ C} v_c,s            v the figure `metric` of channel c on scenario s, as a
//                                    requirement reads it (requirement.hpp: a settling time
//                                    never reached counts as the horizon)
//   f_k = Σ_s w_s·g_s / W  (mean)    or  max_s g_s  (max)
//
// A candidate is feasible when no scenario diverged and every hard requirement holds on
// every scenario; only feasible candidates have objective values (the others are ranked by
// their feasibility-first cost, cost.hpp). `reference` (optional, all or none) fixes the
// hypervolume's reference point in the objective's unit; without it the job takes, per
// objective, the maximum over the front and the start plus 10 % of their range.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "syntune/core/simulator.hpp"
#include "syntune/tuner/requirement.hpp"

namespace syntune::tuner {

struct ObjectiveSpec {
  std::string name;
  RequirementMetric metric = RequirementMetric::rmse_e;
  std::vector<std::size_t> channels;  ///< 0-based, non-empty
  bool worst_case = false;            ///< "aggregate": "max" (else "mean")
  std::optional<double> reference;

  /// g_s on one finished run.
  double on_run(const SimulationResult& run, double horizon) const;
};

}  // namespace syntune::tuner
