#pragma once
// The cost of a candidate controller on one scenario, and over several.
//
// One scenario s (N samples, channel metrics as in core/metrics.hpp):
//
//   J_s = Σ_j [ w_rmse_e,j·RMSE(e_j) + w_rmse_de,j·RMSE(ė_j) + w_nmse,j·NMSE%_j
//               + w_iae,j·IAE_j + w_itae,j·ITAE_j ]
//         + λ_effort·Σ_j effort_j + λ_tv·Σ_j TV(u_j) + w_umax·Σ_j max(0, max|u_j| − u_limit)
//         + Σ_soft weight_r·δ_r                  (soft requirements, requirement.hpp)
//
// All weights are ≥ 0. A completed run costs min(J_s, P), with P the divergence penalty
// (default 1000). A diverged run costs
//
//   J_s = P·(2 − t_survived/T)        ∈ (P, 2P]: above every completed run, finite, and
//                                      decreasing with the time survived,
//
// whatever its partial metrics (a run cut short never looks better). A run that threw or
// gave NaN costs 2P and is counted as failed.
//
// Over the scenarios, with weights w_s > 0 and W = Σ w_s:
//   mean:  Σ w_s·J_s / W;   max:  max J_s;
//   cvar(α): the weighted mean of the worst α-fraction of the weight (the conditional
//            value at risk; cvar(1) = mean, cvar(→0) = max).
//
// Feasibility first. With hard requirements (requirement.hpp), V = Σ_s (w_s/W)·Σ_hard δ
// and the candidate's cost is
//   aggregate(J_s)                          ∈ [0, P]    feasible: no δ > 0, nothing diverged
//   P·(1 + V/(1 + V))                       ∈ (P, 2P)   completed everywhere, some δ > 0
//   P·(2 + Σ_s (w_s/W)·(1 − t_s/T)·[s diverged]) ∈ [2P, 3P)  some scenario diverged
//   3P                                                  failed (threw, NaN, refused)
// so every feasible candidate beats every infeasible one, infeasible ones are ranked by
// their total normalised violation, and no penalty weight is involved. Without hard
// requirements the cost is aggregate(J_s), and a failure costs 2P. Either way a scenario
// whose J_s is not finite fails the whole candidate.
//
// Early stop (pruning): each term is non-decreasing in the samples run, so at any sample
// k the partial sums give an exact lower bound B_s(k) ≤ J_s (the NMSE and max|u| terms
// are bounded below by 0). Scenarios are evaluated in order; once
// A + (w_s/W)·min(B_s(k), P) ≥ best (mean, cvar) or min(B_s(k), P) ≥ best (max), where A
// is what the scenarios before s already contribute, the candidate cannot beat the best
// and the run stops. Its reported cost is the aggregate with B in place of the J not
// computed: a valid lower bound, and ≥ best. With hard requirements it stays one: every
// infeasible candidate costs more than P ≥ any aggregate of capped J_s.
#include <span>
#include <string>
#include <vector>

#include "syntune/core/metrics.hpp"
#include "syntune/core/simulator.hpp"
#include "syntune/tuner/requirement.hpp"

namespace syntune::tuner {

struct ChannelCostWeights {
  double rmse_e = 0.0;
  double rmse_de = 0.0;
  double nmse_percent = 0.0;
  double iae = 0.0;
  double itae = 0.0;
};

enum class Aggregation { mean, max, cvar };

struct CostSpec {
  std::vector<ChannelCostWeights> channels;  ///< one per channel
  double effort = 0.0;                       ///< λ_effort
  double total_variation = 0.0;              ///< λ_tv
  double max_u_limit = 0.0;                  ///< u_limit (input units)
  double max_u_weight = 0.0;                 ///< w_umax; 0 for no term
  Aggregation aggregation = Aggregation::mean;
  double cvar_alpha = 0.2;             ///< in (0, 1]
  double divergence_penalty = 1000.0;  ///< P > 0
  std::vector<Requirement> requirements;
  /// "normalise": "start" (cost_scaling.hpp): the job divides each weight by its term's
  /// value at the start before any search
  bool normalise_at_start = false;

  /// J_s of a finished run (completed or diverged), P-capped, as documented above.
  double scenario_cost(const SimulationResult& result, double horizon) const;
  /// Σ_j of the channel terms and the effort/TV terms from partial sums (N samples).
  double lower_bound(std::span<const PartialSums> partial, long horizon_samples, double Ts) const;
  /// The aggregate of per-scenario costs with their weights.
  double aggregate(std::span<const double> costs, std::span<const double> weights) const;
  double failed_cost() const {
    return (has_hard_requirement(requirements) ? 3.0 : 2.0) * divergence_penalty;
  }

  /// One scenario's part in a candidate's cost.
  struct ScenarioOutcome {
    double cost = 0.0;            ///< J_s (scenario_cost)
    double hard_violation = 0.0;  ///< Σ_hard δ on the scenario (hard_violation)
    bool diverged = false;
    bool failed = false;  ///< J_s not finite: the candidate costs failed_cost()
  };
  ScenarioOutcome outcome(const SimulationResult& result, double horizon) const;
  /// The candidate's cost from every scenario's outcome: feasibility first (above).
  double candidate_cost(std::span<const ScenarioOutcome> outcomes,
                        std::span<const double> weights) const;
};

const char* to_string(Aggregation a);

}  // namespace syntune::tuner
