#pragma once
// Portfolio: the default tuning pipeline, global searches then local polishing, in one of
// two modes.
//
// Chain mode (race_share = 1, the default): chains side by side.
//  Stage 0  (a start given) the start is evaluated; it is the searches' start (chain
//           mode: known to every chain's cache, so a search that evaluates its start again
//           pays nothing for it; race mode: about one evaluation per search, counted).
//  Chains   every algorithm × seeds_per_algorithm is a chain, and the chains run
//           CONCURRENTLY on TBB, each with an equal share of the budget left (plan_chains).
//           A chain runs its search (seeded with search_seed(seed, i)) with
//           global_share of the chain (DIRECT, a local one) or population_share (CRS2,
//           ISRES, ESCH, MLSL), then polishes its own best exactly evaluated point (or
//           the start, when lower) with the rest, or with what its search left when a
//           local search converged, if that pays for the polish's minimum (polish_count 0:
//           no polish; chain mode ignores distinct_distance): polish_algorithm on the true cost
//           (LN_NELDERMEAD, its first simplex drawn from its seed, polish_step_jitter),
//           ceres_lbfgs (L-BFGS on the true cost) or ceres_lm. A chain is a pure function of its
//           plan and seed, so the chains need no synchronisation and keep both cores busy to the
//           end; a search its share cannot pay for is replaced by a local search from the
//           start (kStandIn), and where a chain affords direct_stalls_at · p evaluations,
//           DIRECT-L's chain runs another seed of a seeded population search; above
//           direct_max_parameters it runs the local search from the start instead. Each chain
//           evaluates through its own ExactEvaluationCache (exact_evaluation_cache.hpp), which
//           holds the warm start: a search or polish that starts at a point already evaluated
//           spends nothing on it, and no decision changes. Why (experiments/bench,
//           syntune_compare_optimisers on tune_fintsc.json): DIRECT-L finds the right basin early
//           and then stalls, Nelder–Mead from a good point descends fast, CRS2 needs its budget but
//           reaches the lowest basins, and its seed makes the chains explore differently per seed.
//
// Race mode (race_share < 1):
//  Stage 1  a race, then a continuation. Every search (each algorithm ×
//           seeds_per_algorithm) runs CONCURRENTLY on TBB with a FIXED, equal share of
//           race_share × global_share × budget decided in advance. Searches share
//           nothing: no bound, no best, no budget pool; search i is seeded with
//           search_seed(seed, i), and pruning keeps each search's path. Then the
//           race's winner (lowest best cost, ties to the lowest index) is run again with
//           its seed and the rest of the stage's budget: it replays its race from its
//           own memory at no simulation (the objective is a pure function), then goes
//           on.
//  Stage 2  the polish_count best DISTINCT candidates are polished concurrently with
//           the rest of the budget (what stage 0 and 1 did not use), split evenly.
//           Candidates are all exactly evaluated points of stage 1 (status ok or
//           diverged; pruned costs are only bounds, failed ones are penalties) and the
//           warm start, sorted by (cost, search index, sequence), the warm start first on
//           ties; a candidate is taken if its Euclidean distance in the box scaled to
//           [0, 1]^p from every candidate already taken exceeds distinct_distance.
//           Polish: polish_algorithm as above (ceres_lm: Levenberg–Marquardt on the
//           residuals, least_squares_polish.hpp, when the objective has a residual form,
//           else local_algorithm).
//
//  Best     the lowest cost over the start, every search's best and every polish's
//           best; ties go to the lowest (stage, search index).
//
// Determinism: the result is BIT-IDENTICAL whatever the number of TBB threads (set by
// the caller with tbb::global_control), given no deadline or stop fires: every search is
// a pure function of its options and seed (NLopt's generator is thread-local and each
// search seeds it on its own thread inside tbb::this_task_arena::isolate), results go to
// fixed slots, budgets are fixed in advance, and every choice across searches (the
// candidates, the overall best) is made after a stage ends, in index order.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "syntune/optimisers/evaluation_backend.hpp"
#include "syntune/optimisers/gradient_polish.hpp"
#include "syntune/optimisers/least_squares_polish.hpp"
#include "syntune/optimisers/nlopt_search.hpp"
#include "syntune/optimisers/objective.hpp"

namespace syntune::optimisers {

/// PortfolioOptions::polish_algorithm's name of the Ceres polish.
inline constexpr const char* kCeresPolish = "ceres_lm";
/// PortfolioOptions::polish_algorithm's name of Ceres' L-BFGS on the true cost.
inline constexpr const char* kGradientPolish = "ceres_lbfgs";
/// Chain mode's local search from the start, for a chain whose search its share cannot
/// pay for (plan_chains). COBYLA, as Nevergrad's NGOpt chooses it for a bounded continuous
/// problem of 5 to 30 dimensions with one worker and a budget below 30 evaluations per
/// dimension (NGOptBase, NGOpt4; NGOpt16 below 200); syntune uses it at any dimension (the
/// shipped files have 3 to 13). Measured in README.md's "The pipeline".
inline constexpr const char* kStandIn = "LN_COBYLA";
/// The stand-in where a chain cannot pay for p + 1 evaluations, a local search's first
/// simplex or linear model: quasi-random points (G_MLSL_LDS: the start, then a Sobol
/// sequence), which at least leave the start's neighbourhood.
inline constexpr const char* kSamplingStandIn = "G_MLSL_LDS";
/// Chain mode's default PortfolioOptions::direct_stalls_at: from this many evaluations per
/// dimension in a chain on, GN_DIRECT_L's chain runs another seed of the list's first seeded
/// population search (GN_CRS2_LM, GN_ISRES, GN_ESCH, PAGMO_CMAES; not MLSL, whose Sobol points are
/// the same for every seed) instead, if that search pays for its minimum (plan_chains). DIRECT-L is
/// deterministic and locally biased: it finds the right basin early and then stalls, so with a
/// large budget an independent population search (another chance at the lowest basin) is worth
/// more. Measured on the two 5-parameter files: at 40 evaluations per dimension a chain (budget
/// 400) the DIRECT-L and CRS2 chains do better than two CRS2 seeds (tune_fintsc.json median
/// 0.054894 against 0.055409, tune_requirements.json 0.14875 against 0.15023), at 160 (budget 1600)
/// two CRS2 seeds do better (0.054771 against 0.054952; 0.14509 against 0.14611); the threshold is
/// the geometric middle of the two.
inline constexpr std::int64_t kDirectStallsAt = 80;
/// Chain mode's default PortfolioOptions::direct_max_parameters: above this many parameters,
/// a GN_DIRECT_L chain that would run (it pays for its minimum and direct_stalls_at does not
/// replace it) is a local search from the start (kStandIn, with global_share of the chain,
/// then the polish) instead. DIRECT divides a rectangle along each of its longest sides, two
/// points a side, so the evaluations it spends before it refines anywhere grow with p.
/// Measured alone (syntune_compare_optimisers, medians of seeds 1-3): on the 8- and
/// 13-parameter files DIRECT-L is behind a local search from the start (LN_COBYLA or
/// LN_NELDERMEAD) at every budget, 12 cells of 12 (tune_duffing.json at 400 simulations:
/// 0.0351 against COBYLA's 0.0149). At 5 parameters and fewer the chain is kept: on
/// tune_fintsc.json it meets the file's targets at 100 and 400 simulations, where a local
/// search in its place does not (COBYLA 0.05717 and Nelder-Mead 0.05720 against 0.05627
/// at 100; target 0.05641), although on tune_ntsmc.json and tune_requirements.json at 400
/// Nelder-Mead in its place does better (0.06086 against 0.06133; 0.14666 against
/// 0.14875). 6 lies between the largest file where the chain pays (5 parameters) and the
/// smallest where it does not (8); the shipped files cannot place it more finely.
inline constexpr std::int64_t kDirectMaxParameters = 6;

struct PortfolioOptions {
  /// Stage 1 searches, NLopt names (global ones; a local name runs from the start point).
  std::vector<std::string> global_algorithms = {"GN_DIRECT_L", "GN_CRS2_LM"};
  /// Independent runs of each algorithm (different seeds), ≥ 1.
  int seeds_per_algorithm = 1;
  /// Race mode: the share of the budget for stage 1. Chain mode: the share of a chain's
  /// budget for its search when that search is DIRECT or a local one. In (0, 1].
  double global_share = 0.5;
  /// Chain mode: the share of a chain's budget for its search when that search keeps a
  /// population (GN_CRS2_LM, GN_ISRES, GN_ESCH, G_MLSL_LDS, PAGMO_CMAES), which needs its budget to
  /// leave its first random sample. In (0, 1].
  double population_share = 0.75;
  /// Chain mode: from this many evaluations per dimension in a chain on, a GN_DIRECT_L entry
  /// runs another seed of the list's first seeded population search instead
  /// (kDirectStallsAt); 0: never. In [0, 10^6].
  std::int64_t direct_stalls_at = kDirectStallsAt;
  /// Chain mode: above this many parameters a GN_DIRECT_L entry that would run is a local
  /// search from the start (kStandIn) instead (kDirectMaxParameters); 0: no limit. In
  /// [0, 10^6].
  std::int64_t direct_max_parameters = kDirectMaxParameters;
  /// 1 (the default): chain mode. Below 1: race mode, with this share of stage 1 for the
  /// race and the rest for the race's winner. In (0, 1].
  double race_share = 1.0;
  /// Race mode: distinct candidates to polish; chain mode: 0 no polish, else each chain
  /// polishes its own best. ≥ 0.
  int polish_count = 2;
  /// Minimal distance between polished candidates in the box scaled to [0, 1]^p, ≥ 0.
  double distinct_distance = 0.05;
  /// Total, in simulations, ≥ 0.
  std::int64_t budget = 20000;
  /// The job seed; search i is seeded with search_seed(seed, i).
  std::uint64_t seed = 0;
  std::optional<Clock::time_point> deadline;
  const std::atomic<bool>* stop = nullptr;
  /// Pruning that keeps every search's path (nlopt_search.hpp): GN_CRS2_LM's trials are
  /// pruned against its population's worst, LN_NELDERMEAD's (a search or the polish)
  /// against its simplex's worst vertex or its reflection; every other search's evaluations
  /// stay exact. Off by default; on, a pruned trial costs fewer simulations when there are
  /// several scenarios, so such a search goes further in its budget along the same path.
  bool pruning = false;
  /// Warm start: evaluated first, a candidate, and the start of the searches.
  std::optional<std::vector<double>> start;
  /// Stage 2's method: an LN_ name (NLopt on the true cost, the default),
  /// "ceres_lbfgs" (Ceres' L-BFGS on the true cost with finite-difference gradients,
  /// gradient_polish.hpp; chain mode polishes only where the rest pays for 3 gradients), or
  /// "ceres_lm" (Levenberg–Marquardt on the residuals, least_squares_polish.hpp; an
  /// objective without a residual form is polished with local_algorithm instead).
  std::string polish_algorithm = "LN_NELDERMEAD";
  /// The NLopt polish's initial_step_jitter (nlopt_search.hpp): its first simplex or trust
  /// region is drawn from its seed, so that seeds explore differently where the chains'
  /// searches are deterministic (DIRECT). ≥ 0.
  double polish_step_jitter = 1.0;
  /// G_MLSL_LDS's local searches, and the ceres_lm polish of an objective that has no
  /// residual form (an LN_ name).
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
  std::variant<LeastSquaresPolishResult, NloptSearchResult, GradientPolishResult> result;
  const SearchOutcome& outcome() const;
};

/// How busy one stage kept the machine: its wall time and the CPU time the process spent
/// meanwhile (every thread's: the searches, the objective's own parallel work, and TBB's
/// short spin-waits, which make it an upper bound; and the children it waited for, the
/// report's gnuplot). utilisation = cpu / (wall × threads).
struct StageTiming {
  std::string stage;  ///< "warm start", then "chains"; or "global" (or "race" and "continuation")
                      ///< and "polish"; the tuning job's "report" last
  double wall_seconds = 0.0;
  double cpu_seconds = 0.0;
  double utilisation(int threads) const {
    return wall_seconds > 0 && threads > 0 ? cpu_seconds / (wall_seconds * threads) : 0.0;
  }
};

/// The CPU time this process has spent so far, every thread's (CLOCK_PROCESS_CPUTIME_ID),
/// and that of the children it has waited for (getrusage RUSAGE_CHILDREN: any thread's,
/// so another part of a program that waits for its own children adds theirs), s.
double process_cpu_seconds();

/// A stage's wall and process CPU time, from construction to stop().
class StageClock {
 public:
  StageClock() : wall_(Clock::now()), cpu_(process_cpu_seconds()) {}
  StageTiming stop(std::string stage) const {
    return {std::move(stage), std::chrono::duration<double>(Clock::now() - wall_).count(),
            process_cpu_seconds() - cpu_};
  }

 private:
  Clock::time_point wall_;
  double cpu_;
};

struct PortfolioResult {
  std::optional<Evaluation> warm_start;   ///< stage 0
  std::vector<NloptSearchResult> global;  ///< stage 1, by search index
  std::vector<Candidate> candidates;      ///< chosen for stage 2, in order
  /// Stage 2. Race mode: search index global.size() + j. Chain mode: chain i's polish has
  /// index global.size() + i (a chain that does not polish leaves its index unused).
  std::vector<PolishRun> polish;
  std::vector<double> best_z;
  double best_cost = INFINITY;
  EvaluationStatus best_status = EvaluationStatus::ok;
  int best_stage = 0;  ///< 0 warm start, 1 global, 2 polish
  std::size_t best_search = Candidate::warm_start;
  std::int64_t evaluations = 0;
  std::int64_t simulations = 0;
  bool interrupted = false;          ///< a stop flag or deadline ended a search
  std::vector<StageTiming> timings;  ///< the stages that ran, in order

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

/// Chain mode's plan for one chain (search index i; its polish has index chains + i).
struct ChainPlan {
  std::string algorithm;    ///< its search: a global_algorithms entry, DIRECT-L's replacement
                            ///< (direct_stalls_at, direct_max_parameters), or the stand-in
                            ///< (kStandIn)
  std::int64_t budget = 0;  ///< the chain's, simulations
  std::int64_t search_budget = 0;  ///< of which its search's; the polish gets what it leaves
  /// The polish is planned (the rest pays for its minimum). A chain whose search stopped
  /// early (a local search converged, or NLopt gave up) also polishes with what it left,
  /// when that pays for the minimum.
  bool polishes = false;
};
/// Chain mode: every chain's plan (decided before any search runs). The budget left after
/// the warm start is split evenly among algorithms × seeds chains. Where a chain affords
/// direct_stalls_at · p evaluations, a GN_DIRECT_L entry runs another seed of the list's first
/// seeded population search, if that pays (its own search index, so its own seed). Otherwise,
/// above direct_max_parameters, the first GN_DIRECT_L entry that pays runs kStandIn from the
/// start with global_share (then the polish), and a further one that seeded population
/// search, if it pays (else it is dropped); then no stand-in below is added. Where that local
/// search is the only chain, it is the stand-in: the whole budget, and a polish only with
/// what it leaves when it converges (tune_duffing.json at 400 simulations: COBYLA alone's
/// 0.014911 instead of 0.014925 with half for a polish). A chain's
/// search gets population_share or global_share of it; the polish the rest, if it affords
/// its minimum (Nelder–Mead 2(p + 1) evaluations, ceres_lbfgs 3(2p + 1); else the search
/// gets it all). A search whose share cannot afford its
/// minimum (DIRECT: 2(2p + 1) evaluations, two of its iterations; a population: 6(p + 1),
/// a random sample dense enough to beat a local search from the start in 8-D (the
/// actuator's file) but not yet in 13-D (the arm's AFINTSC file, at 75 evaluations)) cannot leave
/// its first sample: the first such chain runs kStandIn from the start with its whole budget
/// (kSamplingStandIn where that budget is below p + 1 evaluations)
/// instead (when it stops early, its polish goes on from its best with what it left);
/// further ones are dropped and their budget shared (a local search from the start is
/// sequential, and two of them at half the depth each do worse than one: in 13-D at 25
/// evaluations, Nelder–Mead 0.119 against 0.0643 on tune_afintsc.json).
std::vector<ChainPlan> plan_chains(const Objective& objective, const PortfolioOptions& options,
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
