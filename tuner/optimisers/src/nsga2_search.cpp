#include "syntune/optimisers/nsga2_search.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>
#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace syntune::optimisers {

namespace {

constexpr double kInfeasible = 1e150;

// splitmix64: the 32-bit seeds pagmo takes, drawn from the job's 64-bit seed
std::uint32_t derived_seed(std::uint64_t seed, std::uint64_t stream) {
  std::uint64_t x = seed + 0x9e3779b97f4a7c15ULL * (stream + 1);
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return static_cast<std::uint32_t>((x ^ (x >> 31)) >> 32);
}

// What the search asks of the objective, recorded in the order asked.
class Recorder {
 public:
  Recorder(const VectorObjective& objective, const Nsga2Options& options)
      : objective_(objective), options_(options) {}

  pagmo::vector_double one(const pagmo::vector_double& x) { return batch(x); }

  pagmo::vector_double batch(const pagmo::vector_double& xs) {
    const std::size_t p = objective_.dimension(), m = objective_.objective_count();
    const std::size_t n = xs.size() / p;
    std::vector<ParetoEvaluation> slots(n);
    tbb::this_task_arena::isolate([&] {
      tbb::parallel_for(std::size_t{0}, n, [&](std::size_t i) {
        slots[i].z.assign(xs.begin() + static_cast<long>(i * p),
                          xs.begin() + static_cast<long>((i + 1) * p));
        slots[i].evaluation = objective_.evaluate(slots[i].z);
        slots[i].generation = generation;
      });
    });
    pagmo::vector_double f;
    f.reserve(n * m);
    for (ParetoEvaluation& e : slots) {
      const VectorEvaluation& v = e.evaluation;
      simulations += v.simulations;
      for (std::size_t k = 0; k < m; ++k) {
        if (v.feasible && k < v.values.size()) {
          f.push_back(v.values[k]);
        } else {
          const double r = std::isfinite(v.rank) ? v.rank : 1e300;
          f.push_back(kInfeasible * (1.0 + r / (1.0 + std::abs(r))));
        }
      }
      archive.push_back(std::move(e));
    }
    if (options_.progress) options_.progress(simulations);
    return f;
  }

  std::vector<ParetoEvaluation> archive;
  long simulations = 0;
  int generation = 0;

 private:
  const VectorObjective& objective_;
  const Nsga2Options& options_;
};

// The user-defined problem pagmo copies: a pointer to the job's recorder.
struct RecordedProblem {
  Recorder* recorder = nullptr;
  pagmo::vector_double lower, upper;
  pagmo::vector_double::size_type objectives = 2;

  pagmo::vector_double fitness(const pagmo::vector_double& x) const { return recorder->one(x); }
  pagmo::vector_double batch_fitness(const pagmo::vector_double& xs) const {
    return recorder->batch(xs);
  }
  std::pair<pagmo::vector_double, pagmo::vector_double> get_bounds() const {
    return {lower, upper};
  }
  pagmo::vector_double::size_type get_nobj() const { return objectives; }
  // pagmo's own threads never call it: the batch is parallel inside the recorder
  pagmo::thread_safety get_thread_safety() const { return pagmo::thread_safety::none; }
};

}  // namespace

int nsga2_population(std::int64_t evaluations) {
  const std::int64_t n = 4 * (evaluations / 100);
  return static_cast<int>(std::clamp<std::int64_t>(n, 8, 200));
}

Nsga2Result run_nsga2(const VectorObjective& objective, const Nsga2Options& options) {
  const std::size_t p = objective.dimension();
  const std::int64_t evaluations =
      options.budget / std::max(1, objective.simulations_per_evaluation());
  const int N = options.population > 0 ? options.population : nsga2_population(evaluations);
  if (N < 8 || N % 4 != 0)
    throw std::invalid_argument("NSGA-II: the population must be a multiple of 4, at least 8");
  if (evaluations < 2 * static_cast<std::int64_t>(N)) {
    throw std::invalid_argument("NSGA-II: a budget of " + std::to_string(options.budget) +
                                " simulations pays for " + std::to_string(evaluations) +
                                " evaluations; a population of " + std::to_string(N) +
                                " and one generation need " + std::to_string(2 * N));
  }
  if (options.start && options.start->size() != p)
    throw std::invalid_argument("NSGA-II: the start has the wrong size");
  const int generations = static_cast<int>(evaluations / N) - 1;

  Recorder recorder(objective, options);
  RecordedProblem udp;
  udp.recorder = &recorder;
  udp.lower.assign(objective.box().lower.begin(), objective.box().lower.end());
  udp.upper.assign(objective.box().upper.begin(), objective.box().upper.end());
  udp.objectives = objective.objective_count();
  const pagmo::problem problem(udp);

  const std::uint32_t population_seed = derived_seed(options.seed, 0);
  pagmo::population population(problem, pagmo::bfe{},
                               static_cast<pagmo::population::size_type>(options.start ? N - 1 : N),
                               population_seed);
  if (options.start) population.push_back(*options.start);

  const double mutation = options.mutation > 0 ? options.mutation : 1.0 / static_cast<double>(p);
  pagmo::nsga2 algorithm(1u, options.crossover, options.eta_c, std::min(mutation, 1.0),
                         options.eta_m, derived_seed(options.seed, 1));
  algorithm.set_bfe(pagmo::bfe{});

  Nsga2Result result;
  result.population = N;
  result.stop = StopReason::own(OwnStop::budget);
  for (int g = 1; g <= generations; ++g) {
    if (options.stop && options.stop->load()) {
      result.stop = StopReason::own(OwnStop::interrupted);
      break;
    }
    if (options.deadline && std::chrono::steady_clock::now() >= *options.deadline) {
      result.stop = StopReason::own(OwnStop::deadline);
      break;
    }
    recorder.generation = g;
    population = algorithm.evolve(population);
    result.generations = g;
  }
  result.archive = std::move(recorder.archive);
  result.simulations = recorder.simulations;

  std::vector<std::size_t> feasible;
  std::vector<ObjectiveVector> values;
  for (std::size_t i = 0; i < result.archive.size(); ++i) {
    if (!result.archive[i].evaluation.feasible) continue;
    feasible.push_back(i);
    values.push_back(result.archive[i].evaluation.values);
  }
  for (std::size_t k : non_dominated(values)) result.front.push_back(feasible[k]);
  return result;
}

}  // namespace syntune::optimisers
