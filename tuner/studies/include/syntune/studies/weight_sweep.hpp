#pragma once
// The front a single-objective tuner makes for a Pareto job (pareto_job.hpp) by sweeping a
// weight: the baseline its NSGA-II front is measured against.
//
// For objectives f_1, f_2 (mean aggregation, objective_spec.hpp) and weight w, the
// scalarised job minimises
//
//   J_w = f_1 + w·f_2  =  Σ_s (w_s/W)·Σ_c [v1_c,s + w·v2_c,s]
//
// written as a tuning file with no cost weight and one soft requirement per objective
// channel (metric, channel, max 0, scale 1, weight 1 or w: weight·max(0, v) = weight·v for
// the figures, which are ≥ 0), the same hard requirements, scenarios, parameters, start and
// divergence penalty, and the default portfolio with the given budget and seed. Two limits
// of the identity: each scenario's cost is capped at the divergence penalty P (cost.hpp),
// and a settling or convergence time never reached counts as T + 1 scales in a soft
// requirement but as T in an objective (requirement.hpp). Each tuned
// point is then evaluated on the Pareto job's own objectives, on the training and the
// held-out set; the sweep's front is the non-dominated subset of those points.
#include <cstdint>
#include <filesystem>
#include <vector>

#include "syntune/optimisers/pareto_front.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::studies {

/// The scalarised tuning spec of a two-objective Pareto spec for weight w ≥ 0.
/// @throws InputError if the spec has not exactly 2 objectives, both "mean".
tuner::TuningSpec scalarised_spec(const tuner::TuningSpec& pareto, double weight,
                                  std::int64_t budget, std::uint64_t seed);

struct SweepPoint {
  double weight = 0.0;
  std::vector<double> values;            ///< the tuned parameters (physical)
  optimisers::ObjectiveVector training;  ///< empty: infeasible
  optimisers::ObjectiveVector holdout;   ///< empty: infeasible or no held-out set
  long simulations = 0;
};

/// Tunes scalarised_spec(pareto, w, budget_per_weight, seed) for each weight in turn (each
/// job on every core, its files in out_dir/w<k>/, no plots) and evaluates the results.
std::vector<SweepPoint> sweep_weights(const tuner::TuningSpec& pareto,
                                      const std::vector<double>& weights,
                                      std::int64_t budget_per_weight, std::uint64_t seed,
                                      const std::filesystem::path& out_dir);

/// w_k = lo·(hi/lo)^(k/(n−1)), k = 0 … n−1 (n ≥ 2, 0 < lo < hi).
std::vector<double> log_spaced(double lo, double hi, int n);

}  // namespace syntune::studies
