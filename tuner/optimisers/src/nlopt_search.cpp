#include "syntune/optimisers/nlopt_search.hpp"

#include "splitmix64.hpp"
#include "syntune/optimisers/cmaes_search.hpp"
#include "syntune/optimisers/stop_reason.hpp"

#include <nlopt.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <iterator>
#include <memory>
#include <set>
#include <stdexcept>
#include <type_traits>
#include <variant>
#include <vector>

#include <tbb/task_arena.h>

namespace syntune::optimisers {

// ---- shared records ----

void StatusCounts::add(EvaluationStatus status) {
  switch (status) {
    case EvaluationStatus::ok:
      ++ok;
      return;
    case EvaluationStatus::diverged:
      ++diverged;
      return;
    case EvaluationStatus::pruned:
      ++pruned;
      return;
    case EvaluationStatus::failed:
      ++failed;
      return;
  }
}

std::int64_t StatusCounts::operator[](EvaluationStatus status) const {
  switch (status) {
    case EvaluationStatus::ok:
      return ok;
    case EvaluationStatus::diverged:
      return diverged;
    case EvaluationStatus::pruned:
      return pruned;
    case EvaluationStatus::failed:
      return failed;
  }
  return 0;
}

void SearchOutcome::count(const Evaluation& evaluation) {
  ++evaluations;
  simulations += evaluation.simulations;
  status_counts.add(evaluation.status);
}

bool SearchOutcome::offer(std::span<const double> z, const Evaluation& evaluation) {
  if (!(evaluation.cost < best_cost)) return false;
  best_z.assign(z.begin(), z.end());
  best_cost = evaluation.cost;
  best_status = evaluation.status;
  history.push_back({simulations, best_cost});
  return true;
}

namespace {

struct AlgorithmEntry {
  const char* name;
  nlopt_algorithm id;
  bool global;
};

constexpr AlgorithmEntry kAlgorithms[] = {
    {"GN_DIRECT_L", NLOPT_GN_DIRECT_L, true}, {"GN_CRS2_LM", NLOPT_GN_CRS2_LM, true},
    {"GN_ISRES", NLOPT_GN_ISRES, true},       {"GN_ESCH", NLOPT_GN_ESCH, true},
    {"G_MLSL_LDS", NLOPT_G_MLSL_LDS, true},   {"LN_BOBYQA", NLOPT_LN_BOBYQA, false},
    {"LN_SBPLX", NLOPT_LN_SBPLX, false},      {"LN_NELDERMEAD", NLOPT_LN_NELDERMEAD, false},
    {"LN_COBYLA", NLOPT_LN_COBYLA, false},
};

const AlgorithmEntry* find_algorithm(std::string_view name) {
  for (const auto& entry : kAlgorithms)
    if (name == entry.name) return &entry;
  return nullptr;
}

std::string allowed_list(bool local_only) {
  std::string list;
  for (const auto& name : nlopt_algorithm_names()) {
    if (local_only && is_global_algorithm(name)) continue;
    if (!list.empty()) list += ", ";
    list += name;
  }
  return list;
}

struct OptDeleter {
  void operator()(nlopt_opt opt) const { nlopt_destroy(opt); }
};
using OptHandle = std::unique_ptr<std::remove_pointer_t<nlopt_opt>, OptDeleter>;

// The bounds a search may be pruned against without changing what it does (see
// nlopt_search.hpp, Pruning), each replicated from the values the search was told, without
// reading NLopt's state. A pruned value is ≥ its bound, and the bound is raised by 1e-12 of
// itself (raised()): an objective's partial sums and its exact cost round differently, and
// a trial pruned a few ulps below the bound would be one the exact cost lets through.
double raised(double bound) {
  return bound + 1e-12 * std::abs(bound);
}

// GN_CRS2_LM (NLopt's crs.c; 2.7.1's differs from today's only in casts) keeps a population of
// N = population or 10(n' + 1) points (n' the coordinates with room), the first N
// evaluations; afterwards a trial's value is used once, in `f < worst`, and replaces the
// worst when lower. A value ≥ the population's worst is rejected whether exact or a lower
// bound ≥ that worst.
class CrsPopulation {
 public:
  explicit CrsPopulation(std::size_t initial) : initial_(initial) {}
  double bound() const { return told_ < initial_ ? INFINITY : raised(*population_.rbegin()); }
  void told(double value) {
    if (told_++ < initial_) {
      population_.insert(value);
    } else if (value < *population_.rbegin()) {
      population_.erase(std::prev(population_.end()));
      population_.insert(value);
    }
  }

 private:
  std::size_t initial_;
  std::size_t told_ = 0;
  std::multiset<double> population_;
};

// LN_NELDERMEAD (NLopt's nldrmd.c; 2.7.1's differs from today's only in names) keeps n' + 1
// vertices: the start, then a step along each free coordinate. Each iteration reflects the worst
// vertex h through the others' centroid, and uses the values it is told only in these comparisons
// (l the lowest vertex, s the second worst; ties between equal values go by vertex number,
// as NLopt's red-black tree compares addresses in one array):
//  - the reflection fr: fr < f_l expands, fr < f_s replaces h, else the simplex contracts
//    (inside when f_h ≤ fr). Any value ≥ f_h contracts inside, as the true fr ≥ it does:
//    bound f_h.
//  - the expansion fe replaces h when fe < fr, else fr does: bound fr.
//  - the contraction fc replaces h when fc < fr and fc < f_h, else the simplex shrinks
//    towards l: bound min(fr, f_h), fr as told.
//  - the first simplex and a shrink's n' new vertices are kept as they are: exact.
class NelderMeadSimplex {
 public:
  explicit NelderMeadSimplex(std::size_t free) : values_(free + 1) {}
  double bound() const {
    switch (step_) {
      case Step::reflection:
        return raised(values_[high_]);
      case Step::expansion:
        return raised(reflected_);
      case Step::contraction:
        return raised(std::min(reflected_, values_[high_]));
      case Step::first_simplex:
      case Step::shrink:
        break;
    }
    return INFINITY;
  }
  void told(double value) {
    switch (step_) {
      case Step::first_simplex:
        values_[next_++] = value;
        if (next_ == values_.size()) begin_iteration();
        return;
      case Step::reflection:
        reflected_ = value;
        if (value < values_[low_]) {
          step_ = Step::expansion;
        } else if (value < values_[second_]) {
          values_[high_] = value;
          begin_iteration();
        } else {
          step_ = Step::contraction;
        }
        return;
      case Step::expansion:
        values_[high_] = value >= reflected_ ? reflected_ : value;
        begin_iteration();
        return;
      case Step::contraction:
        if (value < reflected_ && value < values_[high_]) {
          values_[high_] = value;
          begin_iteration();
        } else {  // every vertex but the lowest moves halfway to it, in order
          step_ = Step::shrink;
          next_ = low_ == 0 ? 1 : 0;
        }
        return;
      case Step::shrink:
        values_[next_++] = value;
        if (next_ == low_) ++next_;
        if (next_ >= values_.size()) begin_iteration();
        return;
    }
  }

 private:
  enum class Step { first_simplex, reflection, expansion, contraction, shrink };
  // vertex a ranks below vertex b: NLopt's order, by value, then by vertex number
  bool below(std::size_t a, std::size_t b) const {
    return values_[a] < values_[b] || (!(values_[b] < values_[a]) && a < b);
  }
  void begin_iteration() {
    step_ = Step::reflection;
    low_ = high_ = 0;
    for (std::size_t i = 1; i < values_.size(); ++i) {
      if (below(i, low_)) low_ = i;
      if (below(high_, i)) high_ = i;
    }
    second_ = high_;  // the highest but one (none with one vertex: no iteration follows)
    for (std::size_t i = 0; i < values_.size(); ++i)
      if (i != high_ && (second_ == high_ || below(second_, i))) second_ = i;
  }

  std::vector<double> values_;
  Step step_ = Step::first_simplex;
  std::size_t next_ = 0;
  std::size_t low_ = 0, second_ = 0, high_ = 0;
  double reflected_ = INFINITY;
};

// The bound of the search's algorithm: CRS2's population, Nelder–Mead's simplex, or none.
// Every other algorithm uses each value it is told (DIRECT's hull of rectangles, a model's
// interpolation points, stochastic ranking, MLSL's local searches, Subplex's restarts on
// subspaces), so none of its evaluations is pruned.
class PathKeepingBound {
 public:
  PathKeepingBound(const std::string& algorithm, const Box& box, int population) {
    std::size_t free = 0;
    for (std::size_t i = 0; i < box.size(); ++i) free += box.lower[i] < box.upper[i] ? 1 : 0;
    if (algorithm == "GN_CRS2_LM")
      replica_ =
          CrsPopulation(population > 0 ? static_cast<std::size_t>(population) : 10 * (free + 1));
    else if (algorithm == "LN_NELDERMEAD")
      replica_ = NelderMeadSimplex(free);
  }
  double bound() const {
    return std::visit(
        [](const auto& r) {
          if constexpr (std::is_same_v<std::decay_t<decltype(r)>, std::monostate>)
            return static_cast<double>(INFINITY);
          else
            return r.bound();
        },
        replica_);
  }
  /// After each evaluation: the value NLopt was told.
  void told(double value) {
    std::visit(
        [value](auto& r) {
          if constexpr (!std::is_same_v<std::decay_t<decltype(r)>, std::monostate>) r.told(value);
        },
        replica_);
  }

 private:
  std::variant<std::monostate, CrsPopulation, NelderMeadSimplex> replica_;
};

// Everything the C callback needs; lives on the search's stack.
struct SearchState {
  SearchState(const Objective& objective_, EvaluationBackend& backend_,
              const NloptSearchOptions& options_, nlopt_opt opt_, std::int64_t maxeval_,
              NloptSearchResult& result_)
      : objective(objective_),
        backend(backend_),
        options(options_),
        opt(opt_),
        maxeval(maxeval_),
        result(result_),
        point(1),
        prune_bound(options_.algorithm, objective_.box(), options_.population) {}

  const Objective& objective;
  EvaluationBackend& backend;
  const NloptSearchOptions& options;
  nlopt_opt opt;
  std::int64_t maxeval;
  NloptSearchResult& result;
  double last_cost = HUGE_VAL;
  OwnStop stop = OwnStop::none;
  std::string error;
  std::vector<std::vector<double>> point;  // the one-point batch
  Evaluation evaluation;
  PathKeepingBound prune_bound;
};

double stop_search(SearchState& state, OwnStop why) {
  if (state.stop == OwnStop::none) state.stop = why;
  nlopt_force_stop(state.opt);
  return state.last_cost;
}

double objective_callback(unsigned n, const double* x, double* /*gradient*/, void* data) noexcept {
  auto& state = *static_cast<SearchState*>(data);
  if (state.stop != OwnStop::none) return stop_search(state, state.stop);
  if (const OwnStop why = state.options.fired(); why != OwnStop::none)
    return stop_search(state, why);
  // the budget counts simulations actually run: a pruned evaluation that stopped after
  // its first scenario leaves the rest for later evaluations (and a replayed one costs 0)
  if (state.result.simulations + state.objective.simulations_per_evaluation() >
          state.options.budget ||
      state.result.evaluations >= state.maxeval)
    return stop_search(state, OwnStop::budget);
  try {
    // NLopt keeps its points in the box; clamp against rounding all the same, so the
    // objective only ever sees box points
    const Box& box = state.objective.box();
    state.point[0].assign(x, x + n);
    for (unsigned i = 0; i < n; ++i)
      state.point[0][i] = std::clamp(state.point[0][i], box.lower[i], box.upper[i]);
    const double prune_above = state.options.pruning ? state.prune_bound.bound() : INFINITY;
    state.backend.evaluate(state.objective, state.point, prune_above,
                           std::span<Evaluation>(&state.evaluation, 1));
    // cut short by the search's own stop (the objective ended its simulations when the
    // flag or the deadline fired): no result, and the search stops without it
    if (state.evaluation.interrupted) {
      const OwnStop why = state.options.fired();
      return stop_search(state, why != OwnStop::none ? why : OwnStop::deadline);
    }
    const Evaluation& e = state.evaluation;
    const std::int64_t sequence = state.result.evaluations;
    state.result.count(e);
    state.result.offer(state.point[0], e);
    state.last_cost = e.cost;
    state.prune_bound.told(e.cost);
    if (state.options.observer)
      state.options.observer(
          {state.options.search_index, sequence, state.point[0], e, prune_above});
    return e.cost;
  } catch (const std::exception& ex) {
    state.error = ex.what();
  } catch (...) {
    state.error = "unknown exception";
  }
  return stop_search(state, OwnStop::error);
}

StopReason reason_of(const SearchState& state, nlopt_result code) {
  using Kind = StopReason::Kind;
  if (state.stop != OwnStop::none) return StopReason::own(state.stop, state.error);
  switch (code) {
    case NLOPT_SUCCESS:
      return StopReason::of(Kind::converged, "success");
    case NLOPT_STOPVAL_REACHED:
      return StopReason::of(Kind::converged, "stopval reached");
    case NLOPT_FTOL_REACHED:
      return StopReason::of(Kind::converged, "ftol reached");
    case NLOPT_XTOL_REACHED:
      return StopReason::of(Kind::converged, "xtol reached");
    case NLOPT_MAXEVAL_REACHED:
      return StopReason::own(OwnStop::budget);
    case NLOPT_MAXTIME_REACHED:
      return StopReason::own(OwnStop::deadline);
    case NLOPT_ROUNDOFF_LIMITED:
      return StopReason::of(Kind::limit, "roundoff limited");
    case NLOPT_FORCED_STOP:
      return StopReason::of(Kind::limit, "forced stop");
    default:
      break;
  }
  std::string text = std::string("NLopt failure: ") + nlopt_result_to_string(code);
  if (const char* message = nlopt_get_errmsg(state.opt)) text += std::string(" (") + message + ")";
  return StopReason::of(Kind::failed, text);
}

void check(nlopt_result code, const char* what) {
  // setters fail only on arguments validate() has already checked, or out of memory
  if (code < 0)
    throw std::runtime_error(std::string("run_nlopt_search: ") + what + " failed (" +
                             nlopt_result_to_string(code) + ")");
}

}  // namespace

std::uint64_t search_seed(std::uint64_t job_seed, std::size_t search_index) {
  const std::uint64_t mixed = splitmix64(splitmix64(job_seed) + search_index);
  return (mixed ^ (mixed >> 32)) & 0xFFFFFFFFULL;
}

const std::vector<std::string>& nlopt_algorithm_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> v;
    for (const auto& entry : kAlgorithms) {
      if (!entry.global && (v.empty() || is_global_algorithm(v.back())))
        v.emplace_back(kCmaesAlgorithm);  // the last global one
      v.emplace_back(entry.name);
    }
    return v;
  }();
  return names;
}

bool is_global_algorithm(std::string_view name) {
  if (name == kCmaesAlgorithm) return true;
  const AlgorithmEntry* entry = find_algorithm(name);
  return entry != nullptr && entry->global;
}

std::vector<double> box_centre(const Box& box) {
  std::vector<double> centre(box.size());
  for (std::size_t i = 0; i < box.size(); ++i) centre[i] = 0.5 * (box.lower[i] + box.upper[i]);
  return centre;
}

OwnStop NloptSearchOptions::fired() const {
  return outside_stop(stop, deadline);
}

void NloptSearchOptions::validate(const Objective& objective) const {
  const std::string where = "nlopt_search.";
  if (find_algorithm(algorithm) == nullptr && algorithm != kCmaesAlgorithm)
    throw std::invalid_argument(where + "algorithm = \"" + algorithm + "\" is not one of " +
                                allowed_list(false));
  if (algorithm == "G_MLSL_LDS") {
    const AlgorithmEntry* local = find_algorithm(local_algorithm);
    if (local == nullptr || local->global)
      throw std::invalid_argument(where + "local_algorithm = \"" + local_algorithm +
                                  "\" is not one of " + allowed_list(true));
    if (!(local_budget_fraction > 0.0 && local_budget_fraction <= 1.0))
      throw std::invalid_argument(
          where + "local_budget_fraction = " + std::to_string(local_budget_fraction) +
          " is outside the allowed range (0, 1]");
  }
  if (budget < 0)
    throw std::invalid_argument(where + "budget = " + std::to_string(budget) + " must be ≥ 0");
  if (!(xtol_rel >= 0.0) || !(ftol_rel >= 0.0))
    throw std::invalid_argument(where + "xtol_rel and ftol_rel must be ≥ 0");
  if (!(initial_step_jitter >= 0.0 && initial_step_jitter <= 8.0))
    throw std::invalid_argument(where +
                                "initial_step_jitter = " + std::to_string(initial_step_jitter) +
                                " is outside the allowed range [0, 8]");
  if (population < 0)
    throw std::invalid_argument(where + "population = " + std::to_string(population) +
                                " must be ≥ 0");
  if (objective.simulations_per_evaluation() < 1)
    throw std::invalid_argument(where + "objective.simulations_per_evaluation() must be ≥ 1");
  const Box& box = objective.box();
  if (objective.dimension() == 0 || box.size() != objective.dimension() ||
      box.upper.size() != box.size())
    throw std::invalid_argument(where + "objective box does not match its dimension");
  if (start) {
    if (start->size() != box.size())
      throw std::invalid_argument(where + "start has " + std::to_string(start->size()) +
                                  " coordinates, the box " + std::to_string(box.size()));
    for (std::size_t i = 0; i < box.size(); ++i)
      if (!((*start)[i] >= box.lower[i] && (*start)[i] <= box.upper[i]))
        throw std::invalid_argument(where + "start[" + std::to_string(i) +
                                    "] = " + std::to_string((*start)[i]) + " is outside the box [" +
                                    std::to_string(box.lower[i]) + ", " +
                                    std::to_string(box.upper[i]) + "]");
  }
}

NloptSearchResult run_nlopt_search(const Objective& objective, EvaluationBackend& backend,
                                   const NloptSearchOptions& options) {
  options.validate(objective);
  if (options.algorithm == kCmaesAlgorithm) return run_cmaes_search(objective, backend, options);
  const Box& box = objective.box();
  const auto n = static_cast<unsigned>(box.size());
  const AlgorithmEntry& algorithm = *find_algorithm(options.algorithm);

  NloptSearchResult result;
  result.algorithm = options.algorithm;
  result.search_index = options.search_index;
  result.seed = search_seed(options.job_seed, options.seed_index.value_or(options.search_index));
  std::vector<double> x = options.start ? *options.start : box_centre(box);
  result.best_z = x;

  const std::int64_t maxeval = options.budget / objective.simulations_per_evaluation();
  if (maxeval <= 0) {  // NLopt would read maxeval 0 as "no limit"
    result.stop_reason = StopReason::own(OwnStop::budget);
    result.nlopt_code = NLOPT_MAXEVAL_REACHED;
    return result;
  }

  OptHandle opt(nlopt_create(algorithm.id, n));
  if (!opt) throw std::runtime_error("run_nlopt_search: nlopt_create failed");
  check(nlopt_set_lower_bounds(opt.get(), box.lower.data()), "nlopt_set_lower_bounds");
  check(nlopt_set_upper_bounds(opt.get(), box.upper.data()), "nlopt_set_upper_bounds");
  // NLopt's own limit only guards against a search of free (replayed or refused)
  // evaluations; the budget in simulations is enforced in the callback
  const std::int64_t evaluation_cap = 16 * std::max<std::int64_t>(options.budget, 1) + 1000;
  check(nlopt_set_maxeval(opt.get(),
                          static_cast<int>(std::min<std::int64_t>(evaluation_cap, 1 << 30))),
        "nlopt_set_maxeval");
  if (!algorithm.global || options.global_tolerances) {
    check(nlopt_set_xtol_rel(opt.get(), options.xtol_rel), "nlopt_set_xtol_rel");
    check(nlopt_set_ftol_rel(opt.get(), options.ftol_rel), "nlopt_set_ftol_rel");
  }
  if (options.population > 0)
    check(nlopt_set_population(opt.get(), static_cast<unsigned>(options.population)),
          "nlopt_set_population");
  if (algorithm.id == NLOPT_G_MLSL_LDS) {
    OptHandle local(nlopt_create(find_algorithm(options.local_algorithm)->id, n));
    if (!local) throw std::runtime_error("run_nlopt_search: nlopt_create failed");
    const auto fraction = static_cast<std::int64_t>(
        std::floor(options.local_budget_fraction * static_cast<double>(maxeval)));
    const std::int64_t local_maxeval =
        std::max<std::int64_t>(fraction, 2 * static_cast<std::int64_t>(n) + 3);
    check(nlopt_set_maxeval(local.get(),
                            static_cast<int>(std::min<std::int64_t>(local_maxeval, 1 << 30))),
          "nlopt_set_maxeval (local)");
    // MLSL copies the local optimiser's tolerances; a positive one is required for its
    // local searches to end before their maxeval once they have converged
    check(nlopt_set_xtol_rel(local.get(), options.xtol_rel > 0 ? options.xtol_rel : 1e-8),
          "nlopt_set_xtol_rel (local)");
    check(nlopt_set_ftol_rel(local.get(), options.ftol_rel), "nlopt_set_ftol_rel (local)");
    check(nlopt_set_local_optimizer(opt.get(), local.get()), "nlopt_set_local_optimizer");
  }  // nlopt_set_local_optimizer keeps its own copy: `local` is destroyed here

  if (!algorithm.global) {
    std::vector<double> step(n);
    check(nlopt_get_initial_step(opt.get(), x.data(), step.data()), "nlopt_get_initial_step");
    bool changed = false;
    // NLopt's default first step towards a nearer bound is 0.75 of the distance to it, so a
    // start within rounding of a bound (where a search's best often sits) gets a first
    // simplex that cannot move in that coordinate ("starting step size led to simplex that
    // was too small"): there it takes the step NLopt gives a start on the bound, a quarter
    // of the range (a step out of the box turns back in)
    for (unsigned i = 0; i < n; ++i) {
      const double range = box.upper[i] - box.lower[i];
      if (range > 0 && std::abs(step[i]) < kLeastInitialStep * range) {
        step[i] = 0.25 * range;
        changed = true;
      }
    }
    if (options.initial_step_jitter > 0) {
      std::uint64_t state = result.seed;
      for (unsigned i = 0; i < n; ++i) {
        state = splitmix64(state);
        const double u = static_cast<double>(state >> 11) * 0x1.0p-53;  // [0, 1)
        step[i] *= std::exp2(options.initial_step_jitter * (2.0 * u - 1.0));
      }
      changed = true;
    }
    if (changed) check(nlopt_set_initial_step(opt.get(), step.data()), "nlopt_set_initial_step");
  }
  SearchState state(objective, backend, options, opt.get(), evaluation_cap, result);
  check(nlopt_set_min_objective(opt.get(), &objective_callback, &state), "nlopt_set_min_objective");

  double f = HUGE_VAL;
  nlopt_result code = NLOPT_FAILURE;
  tbb::this_task_arena::isolate([&] {
    nlopt_srand(static_cast<unsigned long>(result.seed));
    code = nlopt_optimize(opt.get(), x.data(), &f);
  });
  result.nlopt_code = static_cast<int>(code);
  result.stop_reason = reason_of(state, code);
  return result;
}

}  // namespace syntune::optimisers
