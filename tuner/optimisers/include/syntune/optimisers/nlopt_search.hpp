#pragma once
// NloptSearch: one NLopt algorithm run on an Objective, every evaluation through an
// EvaluationBackend. Also the records every optimiser of the tuner shares: the outcome
// of a search (SearchOutcome), its status counts and its history, and the per-evaluation
// observer.
//
// Algorithms (NLopt names; all derivative-free, all honour the box):
//   global  GN_DIRECT_L   deterministic, divides the box into rectangles (locally biased)
//           GN_CRS2_LM    controlled random search with local mutation (population)
//           GN_ISRES      improved stochastic ranking evolution strategy (population)
//           GN_ESCH       evolutionary algorithm of da Silva Santos et al. (population)
//           G_MLSL_LDS    multi-level single linkage on a Sobol sequence: local searches
//                         (local_algorithm, LN_BOBYQA by default) from promising samples;
//                         each local search may take local_budget_fraction of the budget
//           PAGMO_CMAES   pagmo2's CMA-ES (not NLopt's: cmaes_search.hpp), run here under
//                         the same contract
//   local   LN_BOBYQA     bounded quadratic-model trust region (Powell)
//           LN_SBPLX      Subplex (Nelder–Mead on subspaces)
//           LN_NELDERMEAD Nelder–Mead simplex with bound projection
//           LN_COBYLA     linear-model trust region (Powell)
//
// How a search runs:
//  - One nlopt_opt per search, owned by a std::unique_ptr (always destroyed), created and
//    run on the calling thread. Immediately before nlopt_optimize the search calls
//    nlopt_srand(seed) on that thread (NLopt's generator is thread-local), seed =
//    search_seed(job_seed, search_index). nlopt_optimize runs inside
//    tbb::this_task_arena::isolate, so a thread that waits on nested parallel work (the
//    backend's batch, an objective's scenarios) never runs another search's NLopt code
//    between the seeding and the end of this search.
//  - Budget in simulations actually run: the callback force-stops the search before an
//    evaluation that could take it past the budget (simulations so far +
//    simulations_per_evaluation() > budget), so simulations ≤ budget, and evaluations that
//    ran fewer simulations (pruned after a scenario, replayed) leave budget for more.
//  - The callback polls the stop flag and the deadline before each evaluation; when one
//    fires it calls nlopt_force_stop and returns the last cost without evaluating. An
//    evaluation the objective cut short when one fired (Evaluation::interrupted) is
//    discarded the same way: not counted, not observed, never a best.
//  - The search keeps its own best (lowest cost; ties go to the first seen), so the best
//    survives NLOPT_ROUNDOFF_LIMITED, NLOPT_FORCED_STOP, maxeval and every failure code:
//    run_nlopt_search never throws for those, it reports them in stop_reason. An
//    exception from the backend or the observer is caught in the callback (it must not
//    cross NLopt's C frames), stops the search, and is reported as "error: <what>".
//  - Tolerances: local algorithms stop once converged (xtol_rel); global ones run to their
//    budget unless asked otherwise (see global_tolerances for why).
//  - Pruning keeps the search's path: an evaluation is pruned only against a bound above
//    which the search would do the same with the exact value as with the lower bound it
//    is told (a pruned cost is ≥ its bound). Such a bound is known for two algorithms, each
//    replicated from the values the search was told (nlopt_search.cpp): GN_CRS2_LM, after
//    its first population, the population's worst, which a trial must beat to enter it;
//    LN_NELDERMEAD, the simplex's worst vertex for a reflection, the reflection's value for
//    an expansion, and the lower of the two for a contraction (its first simplex and a
//    shrink's vertices stay exact). Every other algorithm acts on each value (DIRECT's
//    rectangles, a model's interpolation points, a ranking, Subplex's subspaces), so its
//    evaluations are exact. With pruning on, a search's evaluations are those of the
//    unpruned search, in the same order; since the budget counts simulations actually run,
//    it then goes on further.
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "syntune/optimisers/evaluation_backend.hpp"
#include "syntune/optimisers/objective.hpp"
#include "syntune/optimisers/stop_reason.hpp"

namespace syntune::optimisers {

using Clock = std::chrono::steady_clock;

/// One step of a search's best-cost curve: after `simulations` simulations, the best cost
/// was `best_cost`. A point is appended whenever the best improves.
struct HistoryPoint {
  std::int64_t simulations = 0;
  double best_cost = INFINITY;
  bool operator==(const HistoryPoint&) const = default;
};

/// Evaluations per EvaluationStatus.
struct StatusCounts {
  std::int64_t ok = 0;
  std::int64_t diverged = 0;
  std::int64_t pruned = 0;
  std::int64_t failed = 0;

  void add(EvaluationStatus status);
  std::int64_t operator[](EvaluationStatus status) const;
  std::int64_t total() const { return ok + diverged + pruned + failed; }
  bool operator==(const StatusCounts&) const = default;
};

/// What an observer sees of one evaluation. z is valid during the observer call only.
struct EvaluationRecord {
  std::size_t search_index = 0;
  std::int64_t sequence = 0;  ///< 0, 1, 2, … within the search
  std::span<const double> z;
  Evaluation evaluation;
  double prune_above = INFINITY;  ///< the bound it was evaluated under (+inf: exact)
};

/// Called on the search's own thread after every evaluation; when searches run
/// concurrently, the caller makes it thread-safe. An exception from it stops the search.
using EvaluationObserver = std::function<void(const EvaluationRecord&)>;

/// A search's totals: what it was, what it spent, how far it got and why it stopped (a
/// job's summary keeps these of every search; the points stay with the outcome).
struct SearchTotals {
  std::string algorithm;
  std::size_t search_index = 0;
  double best_cost = INFINITY;   ///< +inf when nothing was evaluated
  std::int64_t evaluations = 0;  ///< objective calls (evaluate or residuals)
  std::int64_t simulations = 0;  ///< what the budget counts
  StatusCounts status_counts;
  /// Why it stopped (stop_reason.hpp): its text is "budget", "deadline", "interrupted",
  /// "xtol reached", "ftol reached", "xtol or ftol reached" (PAGMO_CMAES), "roundoff
  /// limited", "NLopt failure: …", "error: …",
  /// or the polish's own (see there).
  StopReason stop_reason;
};

/// What every search reports: its totals, its best point and its history.
struct SearchOutcome : SearchTotals {
  std::vector<double> best_z;
  EvaluationStatus best_status = EvaluationStatus::ok;
  std::vector<HistoryPoint> history;

  /// Counts one evaluation (evaluations, simulations, status).
  void count(const Evaluation& evaluation);
  /// Offers a point as the best: taken if its cost is strictly lower than the best so far
  /// (ties keep the first seen); appends a history point then. Returns whether taken.
  bool offer(std::span<const double> z, const Evaluation& evaluation);
};

/// The seed of search `search_index` of a job: SplitMix64(SplitMix64(job_seed) +
/// search_index), folded to 32 bits (x ^ x >> 32) because NLopt's Mersenne Twister keeps
/// only the low 32 bits of its seed. Fixed per index, whatever runs where.
std::uint64_t search_seed(std::uint64_t job_seed, std::size_t search_index);

/// The algorithm names run_nlopt_search accepts, global ones first.
const std::vector<std::string>& nlopt_algorithm_names();
bool is_global_algorithm(std::string_view name);

/// A local search's least first step in a coordinate, as a share of the coordinate's range.
/// NLopt's default step towards the nearer bound is 0.75 of the distance to it, so from a
/// start within rounding of a bound (where a search's best often ends) Nelder–Mead's first
/// simplex is flat in that coordinate and NLopt fails at once ("starting step size led to
/// simplex that was too small"), spending nothing of the budget it was given. A step below
/// this share is replaced by the one NLopt takes from a start exactly on the bound: a
/// quarter of the range (a trial point out of the box turns back in).
inline constexpr double kLeastInitialStep = 1e-6;

struct NloptSearchOptions {
  /// One of nlopt_algorithm_names().
  std::string algorithm = "LN_BOBYQA";
  /// Where the search starts (local algorithms; CRS, ISRES, ESCH and MLSL take it as
  /// their first point, DIRECT ignores it); empty: the box centre. Must lie in the box.
  std::optional<std::vector<double>> start;
  /// In simulations; maxeval = budget / simulations_per_evaluation(). ≥ 0 (0: nothing
  /// is evaluated).
  std::int64_t budget = 1000;
  std::optional<Clock::time_point> deadline;
  /// Interrupt: polled before each evaluation; may be null.
  const std::atomic<bool>* stop = nullptr;
  bool pruning = false;
  /// Local algorithms (and MLSL's local searches) stop when a step changes every z_i by
  /// less than xtol_rel·|z_i|, i.e. once converged, well past the accuracy a tuning
  /// problem needs; 0 disables.
  double xtol_rel = 1e-8;
  /// … and when the cost changes by less than ftol_rel·|cost|; 0 (the default) disables:
  /// NLopt also stops on two EQUAL costs, which a penalised plateau gives at once.
  double ftol_rel = 0.0;
  /// Whether the global algorithms get xtol_rel/ftol_rel too. Off by default: their
  /// tests fire on one small step (CRS2 stops when two successive bests are closer than
  /// xtol_rel·|z|, which happens deep in a curved valley long before convergence), so
  /// by default a global search runs to its budget.
  bool global_tolerances = false;
  /// G_MLSL_LDS only: the local algorithm (an LN_ name) and the share of the search's
  /// maxeval each local search may use (at least 2p + 3 evaluations), in (0, 1].
  std::string local_algorithm = "LN_BOBYQA";
  double local_budget_fraction = 0.1;
  /// Local algorithms: 0 keeps NLopt's initial step (the first simplex, trust region),
  /// except where it is below kLeastInitialStep of a coordinate's range; j > 0 scales each
  /// coordinate's step by 2^u, u uniform in [−j, j] drawn from the search's seed, so a local
  /// search explores differently per seed (and the same for a given one). ≥ 0.
  double initial_step_jitter = 0.0;
  /// Population of CRS2, ISRES, ESCH, samples per MLSL iteration, CMA-ES's λ (at least 5);
  /// 0: the algorithm's default.
  int population = 0;
  std::uint64_t job_seed = 0;
  std::size_t search_index = 0;
  /// The index the seed is derived from, when not search_index (a continued search
  /// replays the search it continues, so it takes that search's seed).
  std::optional<std::size_t> seed_index;
  EvaluationObserver observer;

  /// @throws std::invalid_argument naming the option and its allowed values (an unknown
  ///         algorithm lists the allowed names).
  void validate(const Objective& objective) const;
  /// OwnStop::interrupted once the stop flag is set, OwnStop::deadline once the deadline
  /// has passed, else OwnStop::none (as PolishOptions::fired).
  OwnStop fired() const;
};

struct NloptSearchResult : SearchOutcome {
  std::uint64_t seed = 0;  ///< passed to nlopt_srand
  int nlopt_code = 0;      ///< nlopt_result of nlopt_optimize
};

/// Runs one NLopt search on the calling thread.
/// @throws std::invalid_argument from options.validate(); never for NLopt's own codes.
NloptSearchResult run_nlopt_search(const Objective& objective, EvaluationBackend& backend,
                                   const NloptSearchOptions& options);

/// The centre of the box.
std::vector<double> box_centre(const Box& box);

}  // namespace syntune::optimisers
