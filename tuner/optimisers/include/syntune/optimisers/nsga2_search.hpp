#pragma once
// NSGA-II (Deb, Pratap, Agarwal & Meyarivan 2002) on a VectorObjective, by pagmo2's
// pagmo::nsga2, each generation evaluated as one batch on TBB.
//
//   population  N (a multiple of 4, ≥ 8): N − 1 uniform random points of the box and the
//               start (when given), evaluated as one batch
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
// Infeasible points reach NSGA-II as f_k = 1e150·(1 + rank/(1 + |rank|)) for every k: they
// are dominated by every feasible point and ordered among themselves by rank (feasibility
// first, as Deb's constrained tournament).
//
// Determinism: pagmo's generators are seeded from `seed` and the driver runs on one thread;
// only the evaluations of a batch run in parallel, into fixed slots, so the archive and the
// front are bit-identical whatever the thread count. The stop flag and the deadline are read
// between generations: the result is then the archive so far.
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
  const std::atomic<bool>* stop = nullptr;
  std::optional<std::chrono::steady_clock::time_point> deadline;
  /// After each batch: simulations so far (one thread, never concurrently).
  std::function<void(long simulations)> progress;
};

struct ParetoEvaluation {
  std::vector<double> z;
  VectorEvaluation evaluation;
  int generation = 0;  ///< 0: the first population
};

struct Nsga2Result {
  std::vector<ParetoEvaluation> archive;  ///< every evaluation, in order
  std::vector<std::size_t> front;         ///< archive indices of the feasible front
  int population = 0;
  int generations = 0;  ///< generations run
  long simulations = 0;
  StopReason stop;
};

/// N for `evaluations` (the rule above).
int nsga2_population(std::int64_t evaluations);

/// @throws std::invalid_argument when the budget cannot pay for N + N evaluations, N is
/// not a multiple of 4 ≥ 8, or the start has the wrong size.
Nsga2Result run_nsga2(const VectorObjective& objective, const Nsga2Options& options);

}  // namespace syntune::optimisers
