#pragma once
// NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002) on a VectorObjective, by pagmo2's
// pagmo::nsga2, each generation evaluated as one batch on TBB.
//
//   population  N (a multiple of 4, ≥ 8): N − 1 uniform random points of the box, evaluated
//               as one batch, and the start (when given), evaluated on its own
//   generation  N offspring by binary tournament, simulated binary crossover (probability
//               crossover, index eta_c) and polynomial mutation (probability mutation per
//               coordinate, 0: 1/p; index eta_m), evaluated as one batch; the next
//               population is the best N of parents and offspring by non-dominated rank,
//               then crowding distance
//   budget      E = ⌊budget / simulations_per_evaluation⌋ evaluations pay for
//               G = ⌊E/N⌋ − 1 generations; N = 0 picks N = 4·⌊E/100⌋ clamped to [8, 200]
//   archive     every evaluation, in order; the result's front is the non-dominated subset
//               of the feasible ones (pareto_front.hpp), so no point found is lost when the
//               population moves on
//
// Polish (polish_share > 0): NSGA-II gets ⌊(1 − polish_share)·budget⌋ simulations and the
// rest goes to m + 1 Nelder–Mead searches (NLopt), run side by side, each from a point of
// the front so far and each on a scalarisation of the objectives normalised by the front's
// ideal I and nadir N (s_k = (f_k − I_k)/(N_k − I_k)):
//
//   end k      from the front point with the lowest f_k:  s_k + 0.05·Σ_{j≠k} s_j
//   knee       from the knee (pareto_front.hpp):          Σ_k s_k
//
// (an infeasible point costs 1e6·(1 + rank/(1 + |rank|))). The ends stretch the front where
// a population thins out, the knee pulls its middle in; every evaluation joins the archive.
// Why: NSGA-II's crowding keeps the ends alive but refines them slowly; on the arm's
// tracking-against-ripple front the single-objective tuner's weight sweep found better ends
// than the population at equal budget (README, Pareto fronts).
//
// Infeasible points reach NSGA-II as f_k = 1e150·(1 + rank/(1 + |rank|)) for every k: they
// are dominated by every feasible point and ordered among themselves by rank (feasibility
// first, as Deb's constrained tournament).
//
// Determinism: pagmo's generators are seeded from `seed` and the driver runs on one thread;
// only the evaluations of a batch run in parallel, into fixed slots, so the archive and the
// front are bit-identical whatever the thread count. The stop flag and the deadline are read
// between generations: the result is then the archive so far. A batch the objective cut short
// when they fired (VectorEvaluation::interrupted) adds only its evaluations that completed
// (in the archive with that generation's number); the generation does not count in
// `generations`, and the search stops.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

#include "syntune/optimisers/stop_reason.hpp"
#include "syntune/optimisers/vector_objective.hpp"

namespace syntune::optimisers {

struct Nsga2Options {
  std::int64_t budget = 2000;  ///< simulations
  int population = 0;          ///< N; 0: from the budget (above)
  std::uint64_t seed = 1;
  std::optional<std::vector<double>> start;  ///< internal coordinates
  double crossover = 0.9;
  double eta_c = 20.0;
  double mutation = 0.0;  ///< per coordinate; 0: 1/p
  double eta_m = 20.0;
  /// The share of the budget for the polish (above), in [0, 0.9]; 0: none.
  double polish_share = 0.0;
  const std::atomic<bool>* stop = nullptr;
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// After each batch: simulations so far (one thread, never concurrently).
  std::function<void(long simulations)> progress;
};

struct ParetoEvaluation {
  std::vector<double> z;
  VectorEvaluation evaluation;
  int generation = 0;  ///< 0: the first population
  int polish = 0;      ///< 0: NSGA-II; k ≥ 1: the k-th polish (ends 1 … m, then the knee)
};

struct Nsga2Result {
  std::vector<ParetoEvaluation> archive;  ///< every evaluation, in order
  std::vector<std::size_t> front;         ///< archive indices of the feasible front
  int population = 0;
  int generations = 0;  ///< generations run
  int polishes = 0;     ///< polish searches that evaluated something
  long polish_simulations = 0;
  long simulations = 0;
  StopReason stop;
};

/// N for `evaluations` (the rule above).
int nsga2_population(std::int64_t evaluations);

/// The smallest budget (simulations) that pays for the first population and one generation
/// with population N (0: the rule above), s simulations per evaluation and the polish share.
std::int64_t nsga2_minimum_budget(int population, int simulations_per_evaluation,
                                  double polish_share);

/// @throws std::invalid_argument when NSGA-II's part of the budget cannot pay for N + N
/// evaluations, N is not a multiple of 4 ≥ 8, polish_share is outside [0, 0.9], or the start
/// has the wrong size. The objective never throws (its contract); NLopt's errors in a polish
/// end that polish (stop_reason.hpp), not the search.
Nsga2Result run_nsga2(const VectorObjective& objective, const Nsga2Options& options);

}  // namespace syntune::optimisers
