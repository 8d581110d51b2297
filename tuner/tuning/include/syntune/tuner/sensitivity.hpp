#pragma once
// How the tuned point holds up when its values drift: each tuned value p_i, one at a
// time, moved to p_i·(1 ± d) (p_i ± d·(max − min) when p_i = 0), clamped into its range,
// with the others kept; every training scenario run in full at each of the 2·n points.
// Reported per drift: the training cost (cost.hpp, so a rank when infeasible) and, per
// requirement, its worst margin over the training scenarios (requirement.hpp; −∞ when a
// scenario diverged). The drifts are independent runs, evaluated in parallel; the result
// does not depend on the thread count.
#include <cstddef>
#include <string>
#include <vector>

#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/requirement.hpp"

namespace syntune::tuner {

struct ParameterDrift {
  std::size_t parameter = 0;  ///< index into the tuned values
  double drift = 0.0;         ///< +d or −d (a fraction)
  double value = 0.0;         ///< the drifted value (physical), clamped
  bool clamped = false;       ///< the range stopped it
  double cost = 0.0;
  std::vector<double> worst_margins;  ///< one per requirement
  bool diverged = false;              ///< on some training scenario
  bool feasible = true;               ///< every hard requirement met, nothing diverged
};

struct Sensitivity {
  double drift = 0.05;
  double cost = 0.0;                   ///< at the tuned point
  std::vector<double> worst_margins;   ///< at the tuned point
  std::vector<ParameterDrift> drifts;  ///< parameter 0 −d, +d, parameter 1 −d, …
  long simulations = 0;                ///< run beyond the budget
};

/// The worst margin of each requirement over runs (−∞ if a run diverged).
std::vector<double> worst_margins(const std::vector<Requirement>& requirements,
                                  const std::vector<ScenarioRun>& runs);

/// The sensitivity of `training` at `tuned` (physical values) with ranges [min, max].
Sensitivity sensitivity_at(const ExperimentObjective& training,
                           const std::vector<Requirement>& requirements,
                           const std::vector<double>& tuned, const std::vector<double>& min,
                           const std::vector<double>& max, double drift = 0.05);

}  // namespace syntune::tuner
