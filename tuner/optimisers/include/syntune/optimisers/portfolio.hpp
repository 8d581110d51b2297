#pragma once
// Portfolio: the default tuning pipeline, global searches then local polishing.
//
//  Stage 0  (warm start only) the given start is evaluated once and becomes a candidate.
//  Stage 1  a race, then a continuation. Every search (each algorithm ×
//           seeds_per_algorithm) runs CONCURRENTLY on TBB with a FIXED, equal share of
//           race_share × global_share × budget decided in advance. Searches share
//           nothing: no bound, no best, no budget pool; search i is seeded with
//           search_seed(seed, i), and pruning uses each search's own best. Then the
//           race's winner (lowest best cost, ties to the lowest index) is run again with
//           its seed and the rest of the stage's budget: it replays its race from its
//           own memory at no simulation (the objective is a pure function), then goes
//           on. So small budgets are not split thin among searches that lose; with
//           race_share = 1 there is no continuation.
//  Stage 2  the polish_count best DISTINCT candidates are polished concurrently with
//           the rest of the budget (what stage 0 and 1 did not use), split evenly.
//           Candidates are all exactly evaluated points of stage 1 (status ok or
//           diverged; pruned costs are only bounds, failed ones are penalties) and the
//           warm start, sorted by (cost, search index, sequence), the warm start first on
//           ties; a candidate is taken if its Euclidean distance in the box scaled to
//           [0, 1]^p from every candidate already taken exceeds distinct_distance.
//           Polish: Ceres Levenberg–Marquardt on the residuals (least_squares_polish.hpp)
//           when the objective has a residual form, else local_algorithm (LN_BOBYQA) by
//           NLopt from the candidate.
//  Best     the lowest cost over the warm start, every search's best and every polish's
//           best; ties go to the lowest (stage, search index).
//
// The default searches, and why (experiments/bench/results: the comparison at equal
// budgets on the arm's tuning files):
//   GN_DIRECT_L    deterministic space-covering; the best alone at small budgets in 5-D;
//   GN_CRS2_LM     population search; the best alone at large budgets in 5-D;
//   G_MLSL_LDS     Sobol multistart with BOBYQA local searches: exploits smoothness;
//   LN_NELDERMEAD  a local search from the start: the best alone in 13-D, where the
//                  global searches are still sampling at these budgets.
// GN_ISRES and GN_ESCH are accepted but not defaults: never the best in the comparison.
//
// Determinism: the result is BIT-IDENTICAL whatever the number of TBB threads (set by
// the caller with tbb::global_control), given no deadline or stop fires: every search is
// a pure function of its options and seed (NLopt's generator is thread-local and each
// search seeds it on its own thread inside tbb::this_task_arena::isolate), results go to
// fixed slots, budgets are fixed in advance, and every choice across searches (the
// candidates, the overall best) is made after a stage ends, in index order.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "syntune/optimisers/evaluation_backend.hpp"
#include "syntune/optimisers/least_squares_polish.hpp"
#include "syntune/optimisers/nlopt_search.hpp"
#include "syntune/optimisers/objective.hpp"

namespace syntune::optimisers {

struct PortfolioOptions {
  /// Stage 1 searches, NLopt names (global ones; a local name runs from the start point).
  std::vector<std::string> global_algorithms = {"LN_NELDERMEAD", "GN_DIRECT_L", "GN_CRS2_LM",
                                                "G_MLSL_LDS"};
  /// Independent runs of each algorithm (different seeds), ≥ 1.
  int seeds_per_algorithm = 1;
  /// Share of the budget for stage 1, in (0, 1].
  double global_share = 0.7;
  /// Share of stage 1 for the race, in (0, 1]; the rest continues the race's winner
  /// (1: no continuation, every search gets an equal share of the whole stage).
  double race_share = 0.5;
  /// Distinct candidates to polish, ≥ 0.
  int polish_count = 2;
  /// Minimal distance between polished candidates in the box scaled to [0, 1]^p, ≥ 0.
  double distinct_distance = 0.05;
  /// Total, in simulations, ≥ 0.
  std::int64_t budget = 20000;
  /// The job seed; search i is seeded with search_seed(seed, i).
  std::uint64_t seed = 0;
  std::optional<Clock::time_point> deadline;
  const std::atomic<bool>* stop = nullptr;
  /// Each search prunes against its own best so far. Off by default: a pruned candidate
  /// reports a lower bound, not its cost, and NLopt's algorithms act on the values they
  /// are told (DIRECT-L's rectangles, Nelder–Mead's reflections), so pruning changes
  /// their path. On, a job is faster in wall time and still deterministic, but not the
  /// search the algorithms would make.
  bool pruning = false;
  /// Warm start: evaluated first, a candidate, and the start of the searches.
  std::optional<std::vector<double>> start;
  /// The polish when the objective has no residual form (an LN_ name).
  std::string local_algorithm = "LN_BOBYQA";
  /// Finite-difference step of the least-squares polish (see least_squares_polish.hpp).
  double rel_step = 1e-3;
  /// NLopt tolerances of every search (see nlopt_search.hpp).
  double xtol_rel = 1e-8;
  double ftol_rel = 0.0;
  /// Sees every evaluation of every stage, from several threads at once: must be
  /// thread-safe. The warm start has search index SIZE_MAX.
  EvaluationObserver observer;

  /// @throws std::invalid_argument naming the option and its allowed values.
  void validate(const Objective& objective) const;
};

/// A point a polish may start from.
struct Candidate {
  static constexpr std::size_t warm_start = static_cast<std::size_t>(-1);
  std::vector<double> z;
  double cost = INFINITY;
  std::size_t search_index = warm_start;  ///< the stage 1 search that found it
  std::int64_t sequence = 0;              ///< its evaluation number in that search
};

/// One stage 2 run: Ceres on the residuals, or an NLopt local search.
struct PolishRun {
  Candidate candidate;
  std::variant<LeastSquaresPolishResult, NloptSearchResult> result;
  const SearchOutcome& outcome() const;
};

struct PortfolioResult {
  std::optional<Evaluation> warm_start;   ///< stage 0
  std::vector<NloptSearchResult> global;  ///< stage 1, by search index
  std::vector<Candidate> candidates;      ///< chosen for stage 2, in order
  std::vector<PolishRun> polish;          ///< stage 2; search index global.size() + j
  std::vector<double> best_z;
  double best_cost = INFINITY;
  EvaluationStatus best_status = EvaluationStatus::ok;
  int best_stage = 0;  ///< 0 warm start, 1 global, 2 polish
  std::size_t best_search = Candidate::warm_start;
  std::int64_t evaluations = 0;
  std::int64_t simulations = 0;
  bool interrupted = false;  ///< a stop flag or deadline ended a search

  /// One line per search and the overall best.
  std::string brief_report() const;
};

/// How run_portfolio splits a budget (decided before any search runs):
///  - global_budget: global_share × budget, or all of what is left when not even one
///    polish can afford a Jacobian and a step ((2p + 2) evaluations);
///  - polish_count: at most options.polish_count, only as many as can afford that;
///  - racers: the first entries of the algorithm list (× seeds) that can each afford
///    p + 1 evaluations of the race's share, at least one;
///  - per_racer: the race's share split evenly among them.
/// Search indices: racers 0..racers−1, the continuation `racers` (when continues), then
/// the polishes.
struct PortfolioPlan {
  std::int64_t global_budget = 0;
  int polish_count = 0;
  std::size_t racers = 0;
  std::int64_t per_racer = 0;
  bool continues = false;
};
PortfolioPlan plan_portfolio(const Objective& objective, const PortfolioOptions& options,
                             std::int64_t used);

/// Runs the pipeline; searches and polishes run on the calling thread's task arena.
/// @throws std::invalid_argument from options.validate().
PortfolioResult run_portfolio(const Objective& objective, EvaluationBackend& backend,
                              const PortfolioOptions& options);

/// For benchmarks: ONE NLopt algorithm alone with the whole options.budget, from
/// options.start (or the box centre), seeded as search 0 of options.seed, with the
/// portfolio's pruning, tolerances, deadline, stop flag and observer.
/// @throws std::invalid_argument for an unknown algorithm or invalid options.
NloptSearchResult run_single_algorithm(const Objective& objective, EvaluationBackend& backend,
                                       const std::string& algorithm,
                                       const PortfolioOptions& options);

}  // namespace syntune::optimisers
