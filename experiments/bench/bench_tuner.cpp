// The tuner's costs on the default job (experiments/robot2dof/tune_fintsc.json):
//
//   BM_BareSimulate          simulate() of the nominal experiment with the start controller
//   BM_ObjectiveEvaluate     ExperimentObjective::evaluate(z_start, +inf): the same run plus
//                            the controller's construction and the cost; (b − a)/a is the
//                            tuner's overhead per evaluation
//   BM_LocalBackendBatch/T   a batch of 16 fixed random points through LocalBackend with
//                            T TBB threads (items/s; the speed-up is T=2 over T=1)
//   BM_Portfolio/P           run_portfolio with budget 200 on 1 thread, pruning P (0/1):
//                            simulations/s is what pruning buys
//
//   build/bench/syntune_bench_tuner --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <tbb/global_control.h>

#include "syntune/core/simulator.hpp"
#include "syntune/optimisers/local_backend.hpp"
#include "syntune/optimisers/portfolio.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/tuning_spec.hpp"

using namespace syntune;
using namespace syntune::optimisers;
using namespace syntune::tuner;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Job {
  TuningSpec spec;
  std::unique_ptr<ExperimentObjective> objective;
  std::vector<double> start_values;
  std::vector<double> z_start;
};

const Job& job() {
  static const Job* j = [] {
    auto* out = new Job;
    out->spec = load_tuning_file(std::string(SYNTUNE_SOURCE_DIR) +
                                 "/experiments/robot2dof/tune_fintsc.json");
    out->objective = std::make_unique<ExperimentObjective>(out->spec, out->spec.scenarios);
    out->start_values =
        out->spec.warm_start ? *out->spec.warm_start : out->spec.space.start_values();
    out->z_start = out->spec.space.to_internal(out->start_values);
    return out;
  }();
  return *j;
}

void BM_BareSimulate(benchmark::State& state) {
  const Job& j = job();
  const Experiment& ex = j.objective->experiment(0);
  const std::shared_ptr<const Controller> ctrl = j.objective->controller(j.start_values);
  ClosedLoop loop = ex.closed_loop();
  loop.controller = ctrl.get();
  RunOptions options = ex.run_options;
  options.record_trace = false;
  for (auto _ : state) {
    SimulationResult r = simulate(loop, ex.scenario, options);
    benchmark::DoNotOptimize(r);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_BareSimulate)->Unit(benchmark::kMillisecond);

void BM_ObjectiveEvaluate(benchmark::State& state) {
  const Job& j = job();
  for (auto _ : state) {
    Evaluation e = j.objective->evaluate(j.z_start, kInf);
    benchmark::DoNotOptimize(e);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_ObjectiveEvaluate)->Unit(benchmark::kMillisecond);

void BM_LocalBackendBatch(benchmark::State& state) {
  const Job& j = job();
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(state.range(0)));
  const Box& box = j.objective->box();
  std::mt19937_64 rng(20240611);
  std::vector<std::vector<double>> points(16, std::vector<double>(box.size()));
  for (auto& p : points) {
    for (std::size_t i = 0; i < box.size(); ++i) {
      p[i] = std::uniform_real_distribution<double>(box.lower[i], box.upper[i])(rng);
    }
  }
  std::vector<Evaluation> out(points.size());
  LocalBackend backend;
  for (auto _ : state) {
    backend.evaluate(*j.objective, points, kInf, out);
    benchmark::DoNotOptimize(out.data());
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(points.size()));
}
BENCHMARK(BM_LocalBackendBatch)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Portfolio(benchmark::State& state) {
  const Job& j = job();
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism, 1);
  PortfolioOptions po = j.spec.optimiser.portfolio;
  po.budget = 200;
  po.pruning = state.range(0) != 0;
  po.start = j.z_start;
  LocalBackend backend;
  double simulations = 0.0, pruned = 0.0, best = kInf;
  for (auto _ : state) {
    const PortfolioResult r = run_portfolio(*j.objective, backend, po);
    simulations += static_cast<double>(r.simulations);
    best = r.best_cost;
    for (const auto& g : r.global) pruned += static_cast<double>(g.status_counts.pruned);
    for (const auto& p : r.polish) pruned += static_cast<double>(p.outcome().status_counts.pruned);
  }
  state.counters["sims_per_s"] = benchmark::Counter(simulations, benchmark::Counter::kIsRate);
  state.counters["pruned_per_run"] = benchmark::Counter(pruned, benchmark::Counter::kAvgIterations);
  state.counters["best_cost"] = best;
}
BENCHMARK(BM_Portfolio)
    ->ArgName("pruning")
    ->Arg(0)
    ->Arg(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
