#include "syntune/optimisers/portfolio.hpp"

#include <sys/resource.h>

#include "syntune/optimisers/cmaes_search.hpp"
#include "syntune/optimisers/exact_evaluation_cache.hpp"
#include "syntune/optimisers/stop_reason.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string_view>
#include <tuple>
#include <unordered_map>

#include <tbb/task_arena.h>
#include <tbb/task_group.h>

namespace syntune::optimisers {

namespace {

std::string join(const std::vector<std::string>& names, bool local_only) {
  std::string list;
  for (const auto& name : names) {
    if (local_only && is_global_algorithm(name)) continue;
    if (!list.empty()) list += ", ";
    list += name;
  }
  return list;
}

bool known_algorithm(const std::string& name) {
  const auto& names = nlopt_algorithm_names();
  return std::find(names.begin(), names.end(), name) != names.end();
}

// An exactly evaluated point of a stage 1 search.
struct PoolEntry {
  double cost;
  std::int64_t sequence;
  std::vector<double> z;
};

double scaled_distance(const Box& box, const std::vector<double>& a, const std::vector<double>& b) {
  double sum = 0.0;
  for (std::size_t i = 0; i < box.size(); ++i) {
    const double width = box.upper[i] - box.lower[i];
    if (!(width > 0.0)) continue;
    const double d = (a[i] - b[i]) / width;
    sum += d * d;
  }
  return std::sqrt(sum);
}

bool fired(const PortfolioOptions& options) {
  return outside_stop(options.stop, options.deadline) != OwnStop::none;
}

bool stopped_early(const SearchOutcome& outcome) {
  return outcome.stop_reason.from_outside();
}

NloptSearchOptions search_options(const PortfolioOptions& options, const std::string& algorithm,
                                  std::size_t search_index, std::int64_t budget) {
  NloptSearchOptions search;
  search.algorithm = algorithm;
  search.start = options.start;
  search.budget = budget;
  search.deadline = options.deadline;
  search.stop = options.stop;
  search.pruning = options.pruning;
  search.xtol_rel = options.xtol_rel;
  search.ftol_rel = options.ftol_rel;
  search.local_algorithm = options.local_algorithm;
  search.job_seed = options.seed;
  search.search_index = search_index;
  search.observer = options.observer;
  return search;
}

// A search's memory of its own evaluations, keyed by (z, prune bound). While racing it
// records; when the search is continued with a larger budget it is replayed from the
// start with the same seed, and the calls it made before are answered from here at no
// simulation (the objective is a pure function, so the replay follows the same path).
class MemoObjective final : public ForwardingObjective {
 public:
  using ForwardingObjective::ForwardingObjective;
  Evaluation evaluate(std::span<const double> z, double prune_above) const override {
    std::string key = evaluation_key(z, prune_above);
    {
      std::lock_guard lock(mutex_);
      auto it = memo_.find(key);
      if (it != memo_.end()) {
        Evaluation replayed = it->second;
        replayed.simulations = 0;
        return replayed;
      }
    }
    const Evaluation e = inner_.evaluate(z, prune_above);
    if (e.interrupted) return e;  // no result (objective.hpp): never to be replayed
    std::lock_guard lock(mutex_);
    memo_.emplace(std::move(key), e);
    return e;
  }

 private:
  mutable std::mutex mutex_;
  mutable std::unordered_map<std::string, Evaluation> memo_;
};

// "none" for a search that evaluated nothing (its best cost is +inf)
std::string format_cost(double cost) {
  if (!std::isfinite(cost)) return "none";
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.6g", cost);
  return buffer;
}

}  // namespace

double process_cpu_seconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  rusage children{};
  ::getrusage(RUSAGE_CHILDREN, &children);
  double seconds = static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  for (const timeval& c : {children.ru_utime, children.ru_stime})
    seconds += static_cast<double>(c.tv_sec) + 1e-6 * static_cast<double>(c.tv_usec);
  return seconds;
}

PortfolioPlan plan_portfolio(const Objective& objective, const PortfolioOptions& options,
                             std::int64_t used) {
  PortfolioPlan plan;
  const auto spe = static_cast<std::int64_t>(objective.simulations_per_evaluation());
  const auto p = static_cast<std::int64_t>(objective.dimension());
  const std::int64_t left = std::max<std::int64_t>(options.budget - used, 0);
  plan.global_budget = std::min<std::int64_t>(
      static_cast<std::int64_t>(
          std::floor(options.global_share * static_cast<double>(options.budget))),
      left);
  // a polish needs at least one Jacobian (2p + 1 evaluations) and a step; the budget of
  // polishes that cannot afford one goes to the global stage
  const std::int64_t polish_left = left - plan.global_budget;
  const std::int64_t per_polish_minimum = (2 * p + 2) * spe;
  plan.polish_count = static_cast<int>(std::min<std::int64_t>(
      options.polish_count, per_polish_minimum > 0 ? polish_left / per_polish_minimum : 0));
  if (plan.polish_count == 0) plan.global_budget = left;
  // a racer needs p + 1 evaluations to be judged; the racers that a small budget cannot
  // afford are dropped from the end of the list
  const std::size_t listed =
      options.global_algorithms.size() * static_cast<std::size_t>(options.seeds_per_algorithm);
  plan.continues = options.race_share < 1.0;
  const double race_budget =
      (plan.continues ? options.race_share : 1.0) * static_cast<double>(plan.global_budget);
  const auto affordable = static_cast<std::size_t>(
      std::floor(race_budget / static_cast<double>(std::max<std::int64_t>((p + 1) * spe, 1))));
  plan.racers = std::clamp<std::size_t>(affordable, 1, listed);
  plan.per_racer =
      static_cast<std::int64_t>(std::floor(race_budget / static_cast<double>(plan.racers)));
  return plan;
}

namespace {

// A population search whose sample its seed draws (G_MLSL_LDS's Sobol points are the same
// for every seed, so a second MLSL chain would repeat the first).
bool seeded_population(std::string_view algorithm) {
  return algorithm == "GN_CRS2_LM" || algorithm == "GN_ISRES" || algorithm == "GN_ESCH" ||
         algorithm == kCmaesAlgorithm;
}

bool keeps_population(std::string_view algorithm) {
  return seeded_population(algorithm) || algorithm == "G_MLSL_LDS";
}

// The evaluations a chain's polish needs: Nelder–Mead its simplex and a step, L-BFGS 3
// gradients (2p + 1 each).
std::int64_t polish_minimum(const PortfolioOptions& options, std::int64_t p) {
  return options.polish_algorithm == kGradientPolish ? 3 * (2 * p + 1) : 2 * (p + 1);
}

// The evaluations a search needs to leave its first sample (see plan_chains).
std::int64_t minimum_evaluations(const std::string& algorithm, std::int64_t p) {
  if (!is_global_algorithm(algorithm)) return p + 1;
  return keeps_population(algorithm) ? 6 * (p + 1) : 2 * (2 * p + 1);
}

}  // namespace

std::vector<ChainPlan> plan_chains(const Objective& objective, const PortfolioOptions& options,
                                   std::int64_t used) {
  const auto spe = static_cast<std::int64_t>(objective.simulations_per_evaluation());
  const auto p = static_cast<std::int64_t>(objective.dimension());
  const std::int64_t left = std::max<std::int64_t>(options.budget - used, 0);
  std::vector<std::string> listed;
  for (const std::string& a : options.global_algorithms)
    for (int k = 0; k < options.seeds_per_algorithm; ++k) listed.push_back(a);
  // one at most: see portfolio.hpp
  const auto stand_in = [&](std::int64_t budget) {
    return std::string(budget < (p + 1) * spe ? kSamplingStandIn : kStandIn);
  };
  std::vector<ChainPlan> chains;
  // the searches that can pay for their share first (in the list's order), then at most
  // one stand-in in a slot left; dropping a chain gives the others more, so plan again
  // with as many chains as were placed until every one is kept
  for (std::size_t count = listed.size(); count > 0;) {
    chains.clear();
    const std::int64_t per_chain = left / static_cast<std::int64_t>(count);
    const auto plan_of = [&](const std::string& algorithm) {
      const double share =
          keeps_population(algorithm) ? options.population_share : options.global_share;
      return ChainPlan{
          algorithm, per_chain,
          static_cast<std::int64_t>(std::floor(share * static_cast<double>(per_chain)))};
    };
    const auto pays = [&](const ChainPlan& c) {
      return c.search_budget >= minimum_evaluations(c.algorithm, p) * spe;
    };
    // where DIRECT-L would stall, another seed of the list's first seeded population search
    // runs in its place, if it pays (see PortfolioOptions::direct_stalls_at)
    const auto population = std::find_if(listed.begin(), listed.end(), seeded_population);
    const bool direct_stalls =
        population != listed.end() && options.direct_stalls_at > 0 &&
        per_chain >= options.direct_stalls_at * std::max<std::int64_t>(p, 1) * spe &&
        pays(plan_of(*population));
    // above direct_max_parameters, a DIRECT-L chain that would run is the local search from
    // the start; one at most, as the stand-in below (a second would repeat the first): a
    // further one runs what a stalling DIRECT-L runs, if that pays, so that the count of
    // chains, and with it the share that decides direct_stalls, stays
    const bool direct_too_many =
        options.direct_max_parameters > 0 && p > options.direct_max_parameters;
    bool local_from_start = false;
    bool some_cannot_pay = false;
    for (const std::string& listed_algorithm : listed) {
      const std::string& algorithm =
          direct_stalls && listed_algorithm == "GN_DIRECT_L" ? *population : listed_algorithm;
      ChainPlan c = plan_of(algorithm);
      if (!pays(c)) {
        some_cannot_pay = true;
      } else if (chains.size() < count) {
        if (algorithm == "GN_DIRECT_L" && direct_too_many) {
          if (local_from_start) {
            if (population == listed.end() || !pays(plan_of(*population)))
              continue;  // dropped: its share goes to the others
            c = plan_of(*population);
          } else {
            c = plan_of(kStandIn);
            local_from_start = true;
          }
        }
        chains.push_back(std::move(c));
      }
    }
    if (some_cannot_pay && chains.size() < count && !local_from_start)
      chains.push_back({stand_in(per_chain), per_chain, per_chain, false});
    // a local search from the start that runs alone is the stand-in: the whole budget, as
    // it would have alone, and a polish only with what it leaves when it converges
    const bool local_alone = local_from_start && chains.size() == 1;
    for (ChainPlan& c : chains) {
      c.polishes = options.polish_count > 0 && !local_alone && c.search_budget < per_chain &&
                   per_chain - c.search_budget >= polish_minimum(options, p) * spe;
      if (!c.polishes) c.search_budget = per_chain;
    }
    if (chains.size() == count || chains.empty()) break;
    count = chains.size();
  }
  if (chains.empty()) chains.push_back({stand_in(left), left, left, false});
  return chains;
}

const SearchOutcome& PolishRun::outcome() const {
  return std::visit([](const auto& r) -> const SearchOutcome& { return r; }, result);
}

void PortfolioOptions::validate(const Objective& objective) const {
  const std::string where = "portfolio.";
  const auto& names = nlopt_algorithm_names();
  if (global_algorithms.empty())
    throw std::invalid_argument(where +
                                "global_algorithms is empty; allowed: " + join(names, false));
  for (std::size_t i = 0; i < global_algorithms.size(); ++i)
    if (!known_algorithm(global_algorithms[i]))
      throw std::invalid_argument(where + "global_algorithms[" + std::to_string(i) + "] = \"" +
                                  global_algorithms[i] + "\" is not one of " + join(names, false));
  if (!known_algorithm(local_algorithm) || is_global_algorithm(local_algorithm))
    throw std::invalid_argument(where + "local_algorithm = \"" + local_algorithm +
                                "\" is not one of " + join(names, true));
  if (polish_algorithm != kCeresPolish && polish_algorithm != kGradientPolish &&
      (!known_algorithm(polish_algorithm) || is_global_algorithm(polish_algorithm)))
    throw std::invalid_argument(where + "polish_algorithm = \"" + polish_algorithm +
                                "\" is not one of " + join(names, true) + ", " + kGradientPolish +
                                ", " + kCeresPolish);
  if (seeds_per_algorithm < 1)
    throw std::invalid_argument(
        where + "seeds_per_algorithm = " + std::to_string(seeds_per_algorithm) + " must be ≥ 1");
  if (!(global_share > 0.0 && global_share <= 1.0))
    throw std::invalid_argument(where + "global_share = " + std::to_string(global_share) +
                                " is outside the allowed range (0, 1]");
  if (!(polish_step_jitter >= 0.0 && polish_step_jitter <= 8.0))
    throw std::invalid_argument(where +
                                "polish_step_jitter = " + std::to_string(polish_step_jitter) +
                                " is outside the allowed range [0, 8]");
  if (!(population_share > 0.0 && population_share <= 1.0))
    throw std::invalid_argument(where + "population_share = " + std::to_string(population_share) +
                                " is outside the allowed range (0, 1]");
  if (!(race_share > 0.0 && race_share <= 1.0))
    throw std::invalid_argument(where + "race_share = " + std::to_string(race_share) +
                                " is outside the allowed range (0, 1]");
  if (direct_stalls_at < 0 || direct_stalls_at > 1000000)
    throw std::invalid_argument(where + "direct_stalls_at = " + std::to_string(direct_stalls_at) +
                                " is outside the allowed range [0, 1000000]");
  if (direct_max_parameters < 0 || direct_max_parameters > 1000000)
    throw std::invalid_argument(where +
                                "direct_max_parameters = " + std::to_string(direct_max_parameters) +
                                " is outside the allowed range [0, 1000000]");
  if (polish_count < 0)
    throw std::invalid_argument(where + "polish_count = " + std::to_string(polish_count) +
                                " must be ≥ 0");
  if (!(distinct_distance >= 0.0))
    throw std::invalid_argument(where + "distinct_distance must be ≥ 0");
  if (budget < 0)
    throw std::invalid_argument(where + "budget = " + std::to_string(budget) + " must be ≥ 0");
  if (!(rel_step > 0.0 && rel_step < 0.5))
    throw std::invalid_argument(where + "rel_step = " + std::to_string(rel_step) +
                                " is outside the allowed range (0, 0.5)");
  if (!(xtol_rel >= 0.0) || !(ftol_rel >= 0.0))
    throw std::invalid_argument(where + "xtol_rel and ftol_rel must be ≥ 0");
  // the rest (box, start) as a search sees it
  search_options(*this, global_algorithms.front(), 0, budget).validate(objective);
}

namespace {

// Stage 0: the warm start, evaluated exactly; a candidate when it is. Returns the
// simulations spent.
std::int64_t run_warm_start(const Objective& objective, EvaluationBackend& backend,
                            const PortfolioOptions& options, PortfolioResult& result,
                            std::optional<Candidate>& warm) {
  if (!options.start || options.budget < objective.simulations_per_evaluation()) return 0;
  std::vector<std::vector<double>> points{*options.start};
  Evaluation e;
  backend.evaluate(objective, points, INFINITY, std::span<Evaluation>(&e, 1));
  if (e.interrupted) return 0;  // cut short by the stop: no cost at all
  result.warm_start = e;
  ++result.evaluations;
  if (options.observer) options.observer({Candidate::warm_start, 0, points[0], e});
  if (is_exact(e)) warm = Candidate{*options.start, e.cost, Candidate::warm_start, 0};
  return e.simulations;
}

// Stage 1: the global searches race concurrently with fixed equal budgets; then the
// winner continues with the rest of the stage's budget (replaying its race for free).
// Fills result.global and each search's pool of exactly evaluated points; returns the
// simulations spent.
std::int64_t run_global_stage(const Objective& objective, EvaluationBackend& backend,
                              const PortfolioOptions& options, const PortfolioPlan& plan,
                              PortfolioResult& result, std::vector<std::vector<PoolEntry>>& pools) {
  const std::size_t seeds = static_cast<std::size_t>(options.seeds_per_algorithm);
  const std::size_t racers = plan.racers;
  const std::size_t searches = racers + (plan.continues ? 1 : 0);
  result.global.resize(searches);
  pools.assign(searches, {});
  std::vector<std::unique_ptr<MemoObjective>> memos(racers);
  for (auto& m : memos) m = std::make_unique<MemoObjective>(objective);
  const auto run_search = [&](std::size_t i, const std::string& algorithm, std::size_t seed_index,
                              std::int64_t budget, const Objective& target) {
    NloptSearchOptions search = search_options(options, algorithm, i, budget);
    search.seed_index = seed_index;
    std::vector<PoolEntry>& pool = pools[i];
    search.observer = [&pool, &options](const EvaluationRecord& record) {
      if (is_exact(record.evaluation))
        pool.push_back({record.evaluation.cost, record.sequence,
                        std::vector<double>(record.z.begin(), record.z.end())});
      if (options.observer) options.observer(record);
    };
    result.global[i] = run_nlopt_search(target, backend, search);
  };
  const StageClock race_clock;
  {
    tbb::task_group group;
    for (std::size_t i = 0; i < racers; ++i) {
      group.run([&, i] {
        run_search(i, options.global_algorithms[i / seeds], i, plan.per_racer, *memos[i]);
      });
    }
    group.wait();
  }
  std::int64_t used = 0;
  for (std::size_t i = 0; i < racers; ++i) {
    used += result.global[i].simulations;
    result.evaluations += result.global[i].evaluations;
    result.interrupted = result.interrupted || stopped_early(result.global[i]);
  }
  result.timings.push_back(race_clock.stop(plan.continues ? "race" : "global"));
  if (!plan.continues) return used;
  const StageClock continuation_clock;
  // the winner: lowest best cost, ties to the lowest index (decided after the race)
  std::size_t winner = 0;
  for (std::size_t i = 1; i < racers; ++i)
    if (result.global[i].best_cost < result.global[winner].best_cost) winner = i;
  const std::int64_t race_used = used;  // the warm start is not the race's
  const std::int64_t more = std::max<std::int64_t>(plan.global_budget - race_used, 0);
  if (more > 0 && !fired(options)) {
    tbb::this_task_arena::isolate([&] {
      run_search(racers, options.global_algorithms[winner / seeds], winner, more, *memos[winner]);
    });
  } else {
    result.global[racers] = result.global[winner];
    result.global[racers].search_index = racers;
    result.global[racers].simulations = 0;
    result.global[racers].evaluations = 0;
    result.global[racers].stop_reason =
        StopReason::of(StopReason::Kind::skipped, "nothing left to continue with");
  }
  result.timings.push_back(continuation_clock.stop("continuation"));
  result.global[racers].algorithm += " (continued)";
  used += result.global[racers].simulations;
  result.evaluations += result.global[racers].evaluations;
  result.interrupted = result.interrupted || stopped_early(result.global[racers]);
  return used;
}

// The candidates to polish: the best distinct exactly evaluated points, in a deterministic
// order (cost, then the warm start before search 0, 1, ..., then the sequence).
std::vector<Candidate> select_candidates(const Box& box, const PortfolioOptions& options,
                                         std::size_t wanted, const std::optional<Candidate>& warm,
                                         const std::vector<std::vector<PoolEntry>>& pools) {
  struct Ranked {
    double cost;
    std::size_t order;  // 0 warm start, 1 + search index
    std::int64_t sequence;
    const std::vector<double>* z;
  };
  std::vector<Ranked> ranked;
  if (warm) ranked.push_back({warm->cost, 0, 0, &warm->z});
  for (std::size_t i = 0; i < pools.size(); ++i)
    for (const auto& entry : pools[i])
      ranked.push_back({entry.cost, i + 1, entry.sequence, &entry.z});
  std::sort(ranked.begin(), ranked.end(), [](const Ranked& a, const Ranked& b) {
    return std::tie(a.cost, a.order, a.sequence) < std::tie(b.cost, b.order, b.sequence);
  });
  std::vector<Candidate> candidates;
  for (const auto& r : ranked) {
    if (candidates.size() >= wanted) break;
    const bool distinct =
        std::all_of(candidates.begin(), candidates.end(), [&](const Candidate& c) {
          return scaled_distance(box, c.z, *r.z) > options.distinct_distance;
        });
    if (distinct)
      candidates.push_back(
          {*r.z, r.cost, r.order == 0 ? Candidate::warm_start : r.order - 1, r.sequence});
  }
  return candidates;
}

// One polish run from `candidate` with `budget` (Ceres on the true cost or on the residuals,
// or NLopt).
void polish_from(const Objective& objective, EvaluationBackend& backend,
                 const PortfolioOptions& options, const Candidate& candidate, std::size_t index,
                 std::int64_t budget, PolishRun& run) {
  run.candidate = candidate;
  // the Ceres polishes' common options
  const auto from_candidate = [&](PolishOptions& polish) {
    polish.start = candidate.z;
    polish.start_cost = candidate.cost;
    polish.budget = budget;
    polish.deadline = options.deadline;
    polish.stop = options.stop;
    polish.rel_step = options.rel_step;
    polish.search_index = index;
    polish.observer = options.observer;
  };
  if (options.polish_algorithm == kGradientPolish) {
    GradientPolishOptions polish;
    from_candidate(polish);
    run.result = run_gradient_polish(objective, backend, polish);
    return;
  }
  const bool ceres = options.polish_algorithm == kCeresPolish;
  if (ceres && objective.residual_count() > 0) {
    LeastSquaresPolishOptions polish;
    from_candidate(polish);
    run.result = run_least_squares_polish(objective, backend, polish);
    return;
  }
  NloptSearchOptions search = search_options(
      options, ceres ? options.local_algorithm : options.polish_algorithm, index, budget);
  search.start = candidate.z;
  search.initial_step_jitter = options.race_share >= 1.0 ? options.polish_step_jitter : 0.0;
  run.result = run_nlopt_search(objective, backend, search);
}

// Stage 2: polish the candidates concurrently, the rest of the budget split evenly.
// Returns the simulations spent.
std::int64_t run_polish_stage(const Objective& objective, EvaluationBackend& backend,
                              const PortfolioOptions& options, std::size_t searches,
                              std::int64_t left, PortfolioResult& result) {
  if (result.candidates.empty() || fired(options)) return 0;
  const StageClock clock;
  const std::int64_t per_polish = left / static_cast<std::int64_t>(result.candidates.size());
  result.polish.resize(result.candidates.size());
  tbb::task_group group;
  for (std::size_t j = 0; j < result.candidates.size(); ++j) {
    group.run([&, j] {
      polish_from(objective, backend, options, result.candidates[j], searches + j, per_polish,
                  result.polish[j]);
    });
  }
  group.wait();
  result.timings.push_back(clock.stop("polish"));
  std::int64_t used = 0;
  for (const auto& run : result.polish) {
    used += run.outcome().simulations;
    result.evaluations += run.outcome().evaluations;
    result.interrupted = result.interrupted || stopped_early(run.outcome());
  }
  return used;
}

// Chain mode: every chain runs concurrently, its search and then its polish from the
// search's best exactly evaluated point (or the warm start, when lower). Returns the
// simulations spent.
std::int64_t run_chains(const Objective& objective, EvaluationBackend& backend,
                        const PortfolioOptions& options, const std::vector<ChainPlan>& chains,
                        const std::optional<Candidate>& warm, PortfolioResult& result) {
  const auto spe = static_cast<std::int64_t>(objective.simulations_per_evaluation());
  const auto p = static_cast<std::int64_t>(objective.dimension());
  const std::size_t n = chains.size();
  result.global.resize(n);
  std::vector<std::optional<PolishRun>> polishes(n);
  std::vector<std::optional<Candidate>> starts(n);
  const StageClock clock;
  tbb::task_group group;
  for (std::size_t i = 0; i < n; ++i) {
    group.run([&, i] {
      const ChainPlan& chain = chains[i];
      // the chain's own memory of exact evaluations: the warm start, then its search's, so
      // that a search or polish evaluating a known point again spends nothing on it
      ExactEvaluationCache cache(objective);
      if (warm && result.warm_start) cache.remember(warm->z, *result.warm_start);
      NloptSearchOptions search = search_options(options, chain.algorithm, i, chain.search_budget);
      std::optional<Candidate> best = warm;  // the lowest exact point: the polish's start
      search.observer = [&best, &options, i](const EvaluationRecord& record) {
        if (is_exact(record.evaluation) && (!best || record.evaluation.cost < best->cost))
          best = Candidate{std::vector<double>(record.z.begin(), record.z.end()),
                           record.evaluation.cost, i, record.sequence};
        if (options.observer) options.observer(record);
      };
      tbb::this_task_arena::isolate(
          [&] { result.global[i] = run_nlopt_search(cache, backend, search); });
      // the planned polish, or one with what a local search left when it converged
      const std::int64_t rest = chain.budget - result.global[i].simulations;
      if (options.polish_count == 0 || !best || fired(options) ||
          rest < polish_minimum(options, p) * spe)
        return;
      starts[i] = best;
      polishes[i].emplace();
      tbb::this_task_arena::isolate(
          [&] { polish_from(cache, backend, options, *best, n + i, rest, *polishes[i]); });
    });
  }
  group.wait();
  result.timings.push_back(clock.stop("chains"));
  std::int64_t used = 0;
  for (std::size_t i = 0; i < n; ++i) {
    used += result.global[i].simulations;
    result.evaluations += result.global[i].evaluations;
    result.interrupted = result.interrupted || stopped_early(result.global[i]);
    if (!polishes[i]) continue;
    result.candidates.push_back(*starts[i]);
    used += polishes[i]->outcome().simulations;
    result.evaluations += polishes[i]->outcome().evaluations;
    result.interrupted = result.interrupted || stopped_early(polishes[i]->outcome());
    result.polish.push_back(std::move(*polishes[i]));
  }
  return used;
}

// The overall best: lowest cost, ties to the lowest (stage, search index); the start (or
// the box's centre) when nothing was evaluated.
void choose_best(const Box& box, const PortfolioOptions& options, PortfolioResult& result) {
  auto offer = [&](const std::vector<double>& z, double cost, EvaluationStatus status, int stage,
                   std::size_t search) {
    if (!(cost < result.best_cost)) return;
    result.best_z = z;
    result.best_cost = cost;
    result.best_status = status;
    result.best_stage = stage;
    result.best_search = search;
  };
  if (result.warm_start)
    offer(*options.start, result.warm_start->cost, result.warm_start->status, 0,
          Candidate::warm_start);
  for (const auto& search : result.global)
    if (!search.history.empty())
      offer(search.best_z, search.best_cost, search.best_status, 1, search.search_index);
  for (const auto& run : result.polish) {
    const SearchOutcome& o = run.outcome();
    if (std::isfinite(o.best_cost)) offer(o.best_z, o.best_cost, o.best_status, 2, o.search_index);
  }
  if (result.best_z.empty()) result.best_z = options.start ? *options.start : box_centre(box);
}

}  // namespace

PortfolioResult run_portfolio(const Objective& objective, EvaluationBackend& backend,
                              const PortfolioOptions& options) {
  options.validate(objective);
  PortfolioResult result;
  std::optional<Candidate> warm;
  const StageClock warm_clock;
  std::int64_t used = run_warm_start(objective, backend, options, result, warm);
  if (result.warm_start) result.timings.push_back(warm_clock.stop("warm start"));
  if (options.race_share >= 1.0) {  // chain mode
    used += run_chains(objective, backend, options, plan_chains(objective, options, used), warm,
                       result);
    result.simulations = used;
    result.interrupted = result.interrupted || fired(options);
    choose_best(objective.box(), options, result);
    return result;
  }
  const PortfolioPlan plan = plan_portfolio(objective, options, used);
  std::vector<std::vector<PoolEntry>> pools;
  used += run_global_stage(objective, backend, options, plan, result, pools);
  result.candidates = select_candidates(objective.box(), options,
                                        static_cast<std::size_t>(plan.polish_count), warm, pools);
  pools.clear();
  const std::size_t searches = result.global.size();
  used += run_polish_stage(objective, backend, options, searches, options.budget - used, result);
  result.simulations = used;
  result.interrupted = result.interrupted || fired(options);
  choose_best(objective.box(), options, result);
  return result;
}

std::string PortfolioResult::brief_report() const {
  std::string report;
  auto line = [&report](const std::string& stage, const SearchOutcome& o) {
    report += stage + " #" + std::to_string(o.search_index) + " " + o.algorithm + ": best " +
              format_cost(o.best_cost) + " after " + std::to_string(o.evaluations) +
              " evaluations, " + std::to_string(o.simulations) + " simulations (" +
              o.stop_reason.text() + ")\n";
  };
  if (warm_start)
    report += "warm start: cost " + format_cost(warm_start->cost) + " (" +
              to_string(warm_start->status) + ")\n";
  for (const auto& search : global) line("global", search);
  for (const auto& run : polish) line("polish", run.outcome());
  report += "best " + format_cost(best_cost) + " from stage " + std::to_string(best_stage) +
            (best_search == Candidate::warm_start ? std::string(" (warm start)")
                                                  : " search #" + std::to_string(best_search)) +
            "; " + std::to_string(evaluations) + " evaluations, " + std::to_string(simulations) +
            " simulations" + (interrupted ? " (interrupted)" : "") + "\n";
  return report;
}

NloptSearchResult run_single_algorithm(const Objective& objective, EvaluationBackend& backend,
                                       const std::string& algorithm,
                                       const PortfolioOptions& options) {
  NloptSearchOptions search = search_options(options, algorithm, 0, options.budget);
  return run_nlopt_search(objective, backend, search);
}

}  // namespace syntune::optimisers
