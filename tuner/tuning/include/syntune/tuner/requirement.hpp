#pragma once
// A requirement on one channel's figure (core/metrics.hpp), checked on every scenario:
//
//   {"metric": "overshoot_percent", "channel": 1, "max": 5}                   hard
//   {"metric": "ripple_rms", "channel": 1, "max": 0.5, "kind": "soft", "weight": 2}
//
// With value v of the figure on a scenario, limit L and scale S (default |L|, or 1 for
// L = 0), the normalised violation is
//
//   max:  δ = max(0, v − L)/S          min:  δ = max(0, L − v)/S
//
// and the margin m = L − v (max) or v − L (min), in the figure's unit (≥ 0: met).
// A soft requirement adds weight·δ to the scenario's cost J_s (cost.hpp). A hard one is a
// constraint: the candidate is feasible when every hard δ is 0 on every scenario and no
// scenario diverged, and the cost (cost.hpp, "feasibility first") ranks every feasible
// candidate before every infeasible one, so no penalty weight has to be guessed.
//
// A figure the run does not define is priced by a bound: settling, convergence and rise
// time count as the horizon T when the run never settles (or never reaches 90 %) within
// it, and such a run violates the requirement whatever its limit, by
// δ = max(0, T − L)/S + 1 (the margin is −δ·S); overshoot and rise time count as 0 when
// the output starts on the step's target.
// Overshoot and rise time need a step-like reference (metrics.hpp) on every scenario: a
// tuning job refuses them otherwise.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "syntune/core/simulator.hpp"

namespace syntune::tuner {

enum class RequirementMetric {
  rmse_e,
  rmse_de,
  iae,
  itae,
  effort,
  total_variation,
  hf_power_share,
  max_abs_u,
  saturation_share,
  ripple_rms,
  ripple_peak_to_peak,
  overshoot_percent,
  rise_time,
  settling_time,
  convergence_time,
  steady_state_error,
};

/// The names the tuning file uses, in the order of the enum.
const std::vector<std::string>& requirement_metric_names();
const char* to_string(RequirementMetric m);
/// Whether the figure needs a step-like reference (overshoot, rise time).
bool needs_step_reference(RequirementMetric m);

struct Requirement {
  RequirementMetric metric = RequirementMetric::rmse_e;
  std::size_t channel = 0;  ///< 0-based (the file's "channel" is 1-based)
  bool upper = true;        ///< "max" (true) or "min"
  double limit = 0.0;
  bool hard = true;
  double weight = 1.0;  ///< soft only
  double scale = 1.0;   ///< S > 0

  /// The figure on a finished run (priced as above when undefined); NaN if the channel
  /// does not exist.
  double value(const SimulationResult& r, double horizon) const;
  /// m (≥ 0: met), in the figure's unit.
  double margin(double value) const { return upper ? limit - value : value - limit; }
  /// δ ≥ 0 (0: met), at most 1e100; NaN values count as one scale.
  double violation(double value) const;
  /// Whether the run defines the figure (false: a time it never reached in the horizon).
  bool defined(const SimulationResult& r) const;
  /// δ and the margin on a run, with an undefined figure priced as above.
  double violation_on(const SimulationResult& r, double horizon) const;
  double margin_on(const SimulationResult& r, double horizon) const;
  /// "overshoot_percent[1] <= 5" (channel 1-based)
  std::string label() const;
};

/// Σ weight·δ of the soft requirements on one run.
double soft_requirement_cost(const std::vector<Requirement>& rs, const SimulationResult& r,
                             double horizon);
/// Σ δ of the hard requirements on one run.
double hard_violation(const std::vector<Requirement>& rs, const SimulationResult& r,
                      double horizon);
bool has_hard_requirement(const std::vector<Requirement>& rs);

}  // namespace syntune::tuner
