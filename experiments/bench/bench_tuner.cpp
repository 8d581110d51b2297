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
//   BM_TuneDefaultSpeedup    the whole default job (run_tuning_job, what `syntune tune
//                            --default` runs; plots:0 as with --no-plot) on 1 thread and
//                            then on 2, in turn, `repeats` pairs: the median wall time of each and
//                            their ratio (the "2 threads >= 1.8x"); a pair whose tuned
//                            gains differ is an error. Alternating pairs share the
//                            machine's noise, which a run of all 1-thread jobs and then
//                            all 2-thread jobs does not. Also the median of the pairs'
//                            ratios, and the medians of cores_busy on 1 and on 2 threads:
//                            the CPU time of the process and its children (gnuplot) over
//                            the job's wall time. A rough indicator of idle cores: it
//                            counts TBB workers' spinning as busy, and a slower vCPU
//                            lowers it (the faster one waits at each join); the speed-up
//                            is busy(2) / busy(1) × CPU(1 thread) / CPU(2 threads), the
//                            second factor the extra work of two threads and the host's
//                            (two cores at work run slower than one alone). And the
//                            medians of the report stage's wall time (after the searches:
//                            the report's runs, the files, the plots) on 1 and 2 threads
//
//   build/bench/syntune_bench_tuner --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <vector>

#include <tbb/global_control.h>

#include "syntune/core/simulator.hpp"
#include "syntune/optimisers/local_backend.hpp"
#include "syntune/optimisers/portfolio.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/tuning_job.hpp"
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

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

void BM_TuneDefaultSpeedup(benchmark::State& state) {
  const int repeats = static_cast<int>(state.range(0));
  const bool plots = state.range(1) != 0;
  const TuningSpec spec = load_default_tuning();
  const std::filesystem::path out =
      std::filesystem::temp_directory_path() / "syntune_bench_tune_default";
  std::vector<double> seconds[2];
  std::vector<double> cores_busy[2];    // of each job, by thread count
  std::vector<double> after_search[2];  // the report stage's wall time (plots, files)
  for (auto _ : state) {
    for (int k = 0; k < repeats; ++k) {
      std::vector<double> gains[2];
      for (int t = 1; t <= 2; ++t) {
        TuningSpec s = spec;
        s.optimiser.threads = t;
        TuningJobOptions options;
        options.out_dir = out / std::to_string(t);
        options.plots = plots;
        const double cpu0 = process_cpu_seconds();
        const auto t0 = std::chrono::steady_clock::now();
        const TuningJobResult r = run_tuning_job(s, options);
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        seconds[t - 1].push_back(wall);
        cores_busy[t - 1].push_back((process_cpu_seconds() - cpu0) / wall);
        after_search[t - 1].push_back(r.summary.seconds - r.summary.search_seconds);
        gains[t - 1] = r.summary.tuned_values();
      }
      if (gains[0] != gains[1]) {
        state.SkipWithError("the tuned gains differ between 1 and 2 threads");
        return;
      }
    }
  }
  std::filesystem::remove_all(out);
  const double one = median(seconds[0]), two = median(seconds[1]);
  state.counters["median_1_thread_s"] = one;
  state.counters["median_2_threads_s"] = two;
  state.counters["speedup"] = one / two;
  std::vector<double> ratios;
  for (std::size_t k = 0; k < seconds[0].size(); ++k)
    ratios.push_back(seconds[0][k] / seconds[1][k]);
  state.counters["speedup_pair_median"] = median(ratios);
  state.counters["report_stage_1_thread_s"] = median(after_search[0]);
  state.counters["report_stage_2_threads_s"] = median(after_search[1]);
  state.counters["cores_busy_1_thread"] = median(cores_busy[0]);
  state.counters["cores_busy_2_threads"] = median(cores_busy[1]);
  state.counters["pairs"] = static_cast<double>(seconds[0].size());
}
BENCHMARK(BM_TuneDefaultSpeedup)
    ->ArgNames({"repeats", "plots"})
    ->Args({7, 0})
    ->Args({7, 1})
    ->Iterations(1)
    ->Unit(benchmark::kSecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
