#pragma once
// "cost": {"normalise": "start"}: every weighted term of J_s (cost.hpp) is divided by its
// value at the start, so that the weights are relative ("1 for tracking, 0.1 for effort"
// means a tenth as much as the start's effort weighs) and the start costs Σ weights.
//
// Term T (per channel RMSE(e), RMSE(ė), NMSE%, IAE, ITAE; the sums over channels of
// effort, TV(u) and max(0, max|u| − limit)) at the start: T₀ = Σ_s (w_s/W)·T_s over the
// training scenarios, every one run in full. Its weight becomes w/T₀. A term whose T₀ is
// 0 keeps its weight (and is listed as such). The start must complete on every training
// scenario: a diverged run's figures are partial and would scale nothing honestly.
//
// Deterministic (the same simulations give the same scales), so a job and an MPI job's
// workers, which each call it on the same spec, compute the same costs.
#include <string>
#include <utility>
#include <vector>

#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::tuner {

/// One term's scale: its name ("rmse_e[1]", "effort") and T₀ (0: left as it was).
using CostScale = std::pair<std::string, double>;

/// The spec with its cost normalised when "normalise" is "start" (else unchanged), and
/// the scales used. @throws InputError if the start diverges on a training scenario.
std::vector<CostScale> normalise_cost_at_start(TuningSpec& spec);

}  // namespace syntune::tuner
