#include "syntune/optimisers/cmaes_search.hpp"

#include <tbb/task_arena.h>

#include <pagmo/algorithms/cmaes.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include "splitmix64.hpp"

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <string>
#include <vector>

namespace syntune::optimisers {

namespace {

constexpr double kInitialStep = 0.25;  // σ0, as a share of each coordinate's range

// Thrown from the fitness to end pagmo's loop: the budget, the stop, the deadline or an
// error (its reason already in the state).
struct SearchEnded {};

// Everything the fitness needs; lives on the search's stack.
struct CmaesState {
  CmaesState(const Objective& objective_, EvaluationBackend& backend_,
             const NloptSearchOptions& options_, NloptSearchResult& result_,
             std::int64_t evaluation_cap_)
      : objective(objective_),
        backend(backend_),
        options(options_),
        result(result_),
        evaluation_cap(evaluation_cap_) {}

  const Objective& objective;
  EvaluationBackend& backend;
  const NloptSearchOptions& options;
  NloptSearchResult& result;
  /// as NLopt's (nlopt_search.cpp): a guard against a search of free evaluations (replayed
  /// or cached ones cost no simulation and leave the budget for more)
  std::int64_t evaluation_cap;
  OwnStop stop = OwnStop::none;
  std::string error;
  std::vector<std::vector<double>> point = std::vector<std::vector<double>>(1);
  Evaluation evaluation;

  [[noreturn]] void end(OwnStop why) {
    if (stop == OwnStop::none) stop = why;
    throw SearchEnded{};
  }

  double evaluate(const pagmo::vector_double& x) {
    if (stop != OwnStop::none) end(stop);
    if (const OwnStop why = options.fired(); why != OwnStop::none) end(why);
    if (result.simulations + objective.simulations_per_evaluation() > options.budget ||
        result.evaluations >= evaluation_cap)
      end(OwnStop::budget);
    try {
      const Box& box = objective.box();
      if (!std::all_of(x.begin(), x.end(), [](double v) { return std::isfinite(v); })) {
        error = "CMA-ES sampled a point that is not finite";
        end(OwnStop::error);
      }
      point[0].assign(x.begin(), x.end());
      for (std::size_t i = 0; i < point[0].size(); ++i)
        point[0][i] = std::clamp(point[0][i], box.lower[i], box.upper[i]);
      backend.evaluate(objective, point, INFINITY, std::span<Evaluation>(&evaluation, 1));
      if (evaluation.interrupted) {  // cut short by the stop: no result (nlopt_search.hpp)
        const OwnStop why = options.fired();
        end(why != OwnStop::none ? why : OwnStop::deadline);
      }
      const std::int64_t sequence = result.evaluations;
      result.count(evaluation);
      result.offer(point[0], evaluation);
      if (options.observer)
        options.observer({options.search_index, sequence, point[0], evaluation, INFINITY});
    } catch (const SearchEnded&) {
      throw;
    } catch (const std::exception& ex) {
      error = ex.what();
      end(OwnStop::error);
    } catch (...) {
      error = "unknown exception";
      end(OwnStop::error);
    }
    // pagmo ranks the samples by value: a cost that is not finite ranks last
    return std::isfinite(evaluation.cost) ? evaluation.cost : std::numeric_limits<double>::max();
  }
};

// The user-defined problem pagmo copies: a pointer to the search's state.
struct CmaesProblem {
  CmaesState* state = nullptr;
  pagmo::vector_double lower, upper;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return {state->evaluate(x)}; }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {lower, upper};
  }
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
};

}  // namespace

int cmaes_population(std::size_t p) {
  const double lambda =
      4.0 + std::floor(3.0 * std::log(static_cast<double>(std::max<std::size_t>(p, 1))));
  return std::max(5, static_cast<int>(lambda));
}

NloptSearchResult run_cmaes_search(const Objective& objective, EvaluationBackend& backend,
                                   const NloptSearchOptions& options) {
  const Box& box = objective.box();
  NloptSearchResult result;
  result.algorithm = options.algorithm;
  result.search_index = options.search_index;
  result.seed = search_seed(options.job_seed, options.seed_index.value_or(options.search_index));
  const std::vector<double> start = options.start ? *options.start : box_centre(box);
  result.best_z = start;
  if (options.budget / objective.simulations_per_evaluation() <= 0) {
    result.stop_reason = StopReason::own(OwnStop::budget);
    return result;
  }
  const int lambda =
      options.population > 0 ? std::max(options.population, 5) : cmaes_population(box.size());

  for (std::size_t i = 0; i < box.size(); ++i) {
    if (!std::isfinite(box.lower[i]) || !std::isfinite(box.upper[i])) {
      result.stop_reason = StopReason::own(
          OwnStop::error, "CMA-ES needs a finite box; coordinate " + std::to_string(i) + " is not");
      return result;
    }
  }
  const std::int64_t evaluation_cap = 16 * std::max<std::int64_t>(options.budget, 1) + 1000;
  CmaesState state(objective, backend, options, result, evaluation_cap);
  bool converged = false;
  tbb::this_task_arena::isolate([&] {
    try {
      pagmo::problem problem{CmaesProblem{&state, box.lower, box.upper}};
      pagmo::population population{problem, 0u, static_cast<unsigned>(result.seed)};
      std::uint64_t draw = 0;             // of the seed's SplitMix64 stream
      for (int i = 0; i < lambda; ++i) {  // the start, then uniform points of the seed
        pagmo::vector_double x = start;
        if (i > 0) {
          for (std::size_t j = 0; j < x.size(); ++j) {
            const std::uint64_t bits = splitmix64(result.seed + kSplitMix64Increment * draw++);
            const double u = static_cast<double>(bits >> 11) * 0x1.0p-53;
            x[j] = box.lower[j] + u * (box.upper[j] - box.lower[j]);
          }
        }
        population.push_back(x);
      }
      // generations enough for the budget: the fitness ends the search when it is spent
      const std::int64_t generations = std::min<std::int64_t>(
          (evaluation_cap - lambda) / lambda + 1, std::numeric_limits<unsigned>::max() / 2);
      const double xtol = options.global_tolerances ? options.xtol_rel : 0.0;
      const double ftol = options.global_tolerances ? options.ftol_rel : 0.0;
      pagmo::cmaes algorithm(static_cast<unsigned>(generations), -1, -1, -1, -1, kInitialStep, ftol,
                             xtol, false, true, static_cast<unsigned>(result.seed));
      (void)algorithm.evolve(population);
      converged = true;  // it returned before the budget ended it: a tolerance held
    } catch (const SearchEnded&) {
    } catch (const std::exception& ex) {
      state.error = ex.what();
      state.stop = OwnStop::error;
    } catch (...) {
      state.error = "unknown exception";
      state.stop = OwnStop::error;
    }
  });
  if (state.stop != OwnStop::none) {
    result.stop_reason = StopReason::own(state.stop, state.error);
  } else if (converged && result.evaluations < evaluation_cap &&
             result.simulations + objective.simulations_per_evaluation() <= options.budget) {
    result.stop_reason = StopReason::of(StopReason::Kind::converged, "xtol or ftol reached");
  } else {
    result.stop_reason = StopReason::own(OwnStop::budget);
  }
  return result;
}

}  // namespace syntune::optimisers
