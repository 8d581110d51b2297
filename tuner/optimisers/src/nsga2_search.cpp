#include "syntune/optimisers/nsga2_search.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <pagmo/algorithms/nsga2.hpp>
#include <pagmo/bfe.hpp>
#include <pagmo/population.hpp>
#include <pagmo/problem.hpp>
#include "splitmix64.hpp"
#include "syntune/optimisers/local_backend.hpp"
#include "syntune/optimisers/nlopt_search.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <stdexcept>
#include <string>

namespace syntune::optimisers {

namespace {

constexpr double kInfeasible = 1e150;

// the 32-bit seeds pagmo takes, drawn from the job's 64-bit seed: the high half of number
// `stream` of its SplitMix64 stream
std::uint32_t derived_seed(std::uint64_t seed, std::uint64_t stream) {
  return static_cast<std::uint32_t>(splitmix64(seed + kSplitMix64Increment * stream) >> 32);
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
      // cut short by the stop (vector_objective.hpp): no result; pagmo is told the worst
      // value, and the search stops after this batch, whose population is not kept
      if (v.interrupted) {
        cut = true;
        f.insert(f.end(), m, 2.0 * kInfeasible);
        continue;
      }
      simulations += v.simulations;
      for (std::size_t k = 0; k < m; ++k) {
        if (v.feasible && k < v.values.size()) {
          f.push_back(v.values[k]);
        } else {
          const double r = std::isfinite(v.rank) ? std::max(v.rank, 0.0) : 1e300;
          f.push_back(kInfeasible * (1.0 + r / (1.0 + r)));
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
  bool cut = false;  ///< a batch held an interrupted evaluation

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

// One polish's scalar view of the vector objective: the scalarisation of the header, and
// every evaluation kept (in order; one search evaluates one point at a time).
class Scalarised final : public Objective {
 public:
  Scalarised(const VectorObjective& inner, ObjectiveVector weights, ObjectiveVector ideal,
             ObjectiveVector span, int polish)
      : inner_(inner),
        weights_(std::move(weights)),
        ideal_(std::move(ideal)),
        span_(std::move(span)),
        polish_(polish) {}
  std::size_t dimension() const override { return inner_.dimension(); }
  const Box& box() const override { return inner_.box(); }
  int simulations_per_evaluation() const override { return inner_.simulations_per_evaluation(); }
  Evaluation evaluate(std::span<const double> z, double) const override {
    ParetoEvaluation e;
    e.z.assign(z.begin(), z.end());
    e.evaluation = inner_.evaluate(z);
    e.polish = polish_;
    Evaluation out;
    out.simulations = e.evaluation.simulations;
    out.status = e.evaluation.status;
    if (e.evaluation.feasible) {
      out.cost = 0.0;
      for (std::size_t k = 0; k < weights_.size(); ++k)
        out.cost += weights_[k] * (e.evaluation.values[k] - ideal_[k]) / span_[k];
      out.cost = std::min(out.cost, 1e5);  // below every infeasible point's
    } else {
      const double r = std::isfinite(e.evaluation.rank) ? std::max(e.evaluation.rank, 0.0) : 1e300;
      out.cost = 1e6 * (1.0 + r / (1.0 + r));
    }
    if (!std::isfinite(out.cost)) out.cost = 1e7;
    // a cut evaluation is no result: the NLopt search discards it and stops
    out.interrupted = e.evaluation.interrupted;
    if (!out.interrupted) records.push_back(std::move(e));
    return out;
  }
  mutable std::vector<ParetoEvaluation> records;

 private:
  const VectorObjective& inner_;
  ObjectiveVector weights_, ideal_, span_;
  int polish_;
};

// The archive's feasible front: archive indices and values.
std::vector<std::size_t> front_of(const std::vector<ParetoEvaluation>& archive) {
  std::vector<std::size_t> feasible, out;
  std::vector<ObjectiveVector> values;
  for (std::size_t i = 0; i < archive.size(); ++i) {
    if (!archive[i].evaluation.feasible) continue;
    feasible.push_back(i);
    values.push_back(archive[i].evaluation.values);
  }
  for (std::size_t k : non_dominated(values)) out.push_back(feasible[k]);
  return out;
}

// The polish of the header: m + 1 Nelder–Mead searches side by side, each with an equal
// share of `budget`, their evaluations appended to the archive in polish order.
int polish_front(const VectorObjective& objective, const Nsga2Options& options, std::int64_t budget,
                 std::vector<ParetoEvaluation>& archive, long& simulations, StopReason& stop) {
  const std::vector<std::size_t> front = front_of(archive);
  if (front.empty() || budget <= 0) return 0;
  const std::size_t m = objective.objective_count();
  std::vector<ObjectiveVector> values;
  for (std::size_t i : front) values.push_back(archive[i].evaluation.values);
  ObjectiveVector ideal(m), span(m);
  for (std::size_t k = 0; k < m; ++k) {
    double lo = values.front()[k], hi = lo;
    for (const ObjectiveVector& v : values) {
      lo = std::min(lo, v[k]);
      hi = std::max(hi, v[k]);
    }
    ideal[k] = lo;
    span[k] = hi > lo ? hi - lo : std::max(std::abs(hi), 1e-12);
  }
  struct Anchor {
    std::vector<double> start;
    ObjectiveVector weights;
  };
  std::vector<Anchor> anchors;
  for (std::size_t k = 0; k < m; ++k) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < values.size(); ++i) {
      if (values[i][k] < values[best][k]) best = i;
    }
    ObjectiveVector w(m, 0.05);
    w[k] = 1.0;
    anchors.push_back({archive[front[best]].z, w});
  }
  anchors.push_back({archive[front[knee_index(values)]].z, ObjectiveVector(m, 1.0)});
  const std::int64_t share = budget / static_cast<std::int64_t>(anchors.size());
  std::vector<std::unique_ptr<Scalarised>> polishes;
  for (std::size_t a = 0; a < anchors.size(); ++a) {
    polishes.push_back(std::make_unique<Scalarised>(objective, anchors[a].weights, ideal, span,
                                                    static_cast<int>(a + 1)));
  }
  std::vector<StopReason> reasons(anchors.size());
  tbb::parallel_for(std::size_t{0}, anchors.size(), [&](std::size_t a) {
    LocalBackend backend;
    NloptSearchOptions o;
    o.algorithm = "LN_NELDERMEAD";
    o.start = anchors[a].start;
    o.budget = share;
    o.stop = options.stop;
    o.deadline = options.deadline;
    o.job_seed = options.seed;
    o.search_index = 1000 + a;
    reasons[a] = run_nlopt_search(*polishes[a], backend, o).stop_reason;
  });
  for (const StopReason& r : reasons) {
    if (r.from_outside()) stop = r;  // a deadline or the stop flag cut a polish short
  }
  int ran = 0;
  for (const std::unique_ptr<Scalarised>& p : polishes) {
    ran += !p->records.empty();
    for (ParetoEvaluation& e : p->records) {
      simulations += e.evaluation.simulations;
      archive.push_back(std::move(e));
    }
  }
  if (options.progress) options.progress(simulations);
  return ran;
}

}  // namespace

int nsga2_population(std::int64_t evaluations) {
  const std::int64_t n = 4 * (evaluations / 100);
  return static_cast<int>(std::clamp<std::int64_t>(n, 8, 200));
}

std::int64_t nsga2_minimum_budget(int population, int simulations_per_evaluation,
                                  double polish_share) {
  const std::int64_t s = std::max(1, simulations_per_evaluation);
  const auto pays = [&](std::int64_t budget) {
    const auto nsga =
        static_cast<std::int64_t>(std::floor((1.0 - polish_share) * static_cast<double>(budget)));
    const std::int64_t e = nsga / s;
    const int n = population > 0 ? population : nsga2_population(e);
    return e >= 2 * static_cast<std::int64_t>(n);
  };
  const int n0 = population > 0 ? population : 8;
  auto budget = static_cast<std::int64_t>(
      std::floor(2.0 * n0 * static_cast<double>(s) / (1.0 - polish_share)));
  while (budget > 1 && pays(budget - 1)) --budget;
  while (!pays(budget)) ++budget;
  return budget;
}

Nsga2Result run_nsga2(const VectorObjective& objective, const Nsga2Options& options) {
  const std::size_t p = objective.dimension();
  if (!(options.polish_share >= 0.0 && options.polish_share <= 0.9))
    throw std::invalid_argument("NSGA-II: polish_share must be in [0, 0.9]");
  const auto nsga_budget = static_cast<std::int64_t>(
      std::floor((1.0 - options.polish_share) * static_cast<double>(options.budget)));
  const std::int64_t evaluations =
      nsga_budget / std::max(1, objective.simulations_per_evaluation());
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
  // why a cut batch ended the search: only the stop flag or the deadline cuts one
  const auto cut_reason = [&] {
    return outside_stop(options.stop, options.deadline) == OwnStop::interrupted
               ? OwnStop::interrupted
               : OwnStop::deadline;
  };
  for (int g = 1; g <= generations; ++g) {
    // a batch the stop cut short (the first population or a generation) ends the search
    if (const OwnStop why = outside_stop(options.stop, options.deadline);
        why != OwnStop::none || recorder.cut) {
      result.stop = StopReason::own(why != OwnStop::none ? why : cut_reason());
      break;
    }
    recorder.generation = g;
    population = algorithm.evolve(population);
    if (!recorder.cut) result.generations = g;
  }
  if (recorder.cut && !result.stop.from_outside())  // the last generation was cut
    result.stop = StopReason::own(cut_reason());
  result.archive = std::move(recorder.archive);
  result.simulations = recorder.simulations;
  if (options.polish_share > 0.0 && !result.stop.from_outside() &&
      !(options.stop && options.stop->load())) {
    const long before = result.simulations;
    result.polishes = polish_front(objective, options, options.budget - result.simulations,
                                   result.archive, result.simulations, result.stop);
    result.polish_simulations = result.simulations - before;
  }
  result.front = front_of(result.archive);
  return result;
}

}  // namespace syntune::optimisers
