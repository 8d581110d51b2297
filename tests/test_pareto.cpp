// Pareto fronts: dominance, hypervolume and knee against exhaustive counts and geometry;
// NSGA-II on ZDT1 against its analytic front, bit-identical for 1 and 2 threads; the Pareto
// job on the arm (gains that replay, the weighted-sum identity of the sweep baseline) and
// the loader's errors.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <atomic>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "syntune/core/errors.hpp"
#include "syntune/optimisers/nsga2_search.hpp"
#include "syntune/optimisers/pareto_front.hpp"
#include "syntune/optimisers/vector_through_residuals.hpp"
#include "syntune/studies/weight_sweep.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/pareto_job.hpp"
#include "syntune/tuner/pareto_objective.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace syntune;
using namespace syntune::optimisers;
using namespace syntune::tuner;
using nlohmann::json;

namespace {

// The exact HV of points on an integer grid: the unit cells [i, i+1] × … below the
// reference that some point dominates (its lower corner ≥ the point), counted one by one.
double grid_hypervolume(const std::vector<ObjectiveVector>& points, const ObjectiveVector& ref) {
  const int m = static_cast<int>(ref.size());
  long cells = 0;
  const int R0 = static_cast<int>(ref[0]), R1 = static_cast<int>(ref[1]);
  const int R2 = m == 3 ? static_cast<int>(ref[2]) : 1;
  for (int i = 0; i < R0; ++i)
    for (int j = 0; j < R1; ++j)
      for (int k = 0; k < R2; ++k) {
        for (const ObjectiveVector& p : points) {
          if (p[0] <= i && p[1] <= j && (m == 2 || p[2] <= k)) {
            ++cells;
            break;
          }
        }
      }
  return static_cast<double>(cells);
}

TEST(ParetoFront, HypervolumeEqualsTheExhaustiveCellCountIn2dAnd3d) {
  std::mt19937_64 rng(7);
  std::uniform_int_distribution<int> coordinate(0, 11);
  for (int m : {2, 3}) {
    for (int trial = 0; trial < 40; ++trial) {
      std::vector<ObjectiveVector> points(1 + trial % 9);
      for (ObjectiveVector& p : points) {
        p.clear();
        for (int k = 0; k < m; ++k) p.push_back(coordinate(rng));
      }
      const ObjectiveVector ref(static_cast<std::size_t>(m), 10.0);  // some points beyond it
      EXPECT_DOUBLE_EQ(hypervolume(points, ref), grid_hypervolume(points, ref))
          << m << " objectives, trial " << trial;
    }
  }
}

TEST(ParetoFront, NonDominatedKeepsExactlyThePointsNoOtherDominates) {
  const std::vector<ObjectiveVector> p = {{1, 5}, {2, 2}, {3, 3}, {2, 2}, {5, 1}, {1, 6}, {4, 1}};
  // {3,3} is dominated by {2,2}; the second {2,2} is a duplicate; {1,6} by {1,5}; {5,1} by {4,1}
  EXPECT_EQ(non_dominated(p), (std::vector<std::size_t>{0, 1, 6}));
  EXPECT_TRUE(dominates({1, 2}, {1, 3}));
  EXPECT_FALSE(dominates({1, 2}, {1, 2}));
  EXPECT_FALSE(dominates({0, 3}, {1, 2}));
}

TEST(ParetoFront, KneeOfASymmetricConvexFrontIsItsMiddle) {
  // the quarter circle (1 − cos θ, 1 − sin θ): scaled to [0, 1]², the point closest to the
  // ideal (0, 0) is θ = 45°
  std::vector<ObjectiveVector> front;
  for (int k = 0; k <= 20; ++k) {
    const double t = M_PI / 2 * k / 20.0;
    front.push_back({1 - std::cos(t), 1 - std::sin(t)});
  }
  EXPECT_EQ(knee_index(front), 10u);
  // an objective on which all points agree does not move the knee
  for (ObjectiveVector& f : front) f.push_back(3.0);
  EXPECT_EQ(knee_index(front), 10u);
}

// ZDT1 with p variables in [0, 1]: f1 = x1, g = 1 + 9·Σ_{i>1} x_i/(p − 1),
// f2 = g·(1 − √(f1/g)); its front is g = 1: f2 = 1 − √f1. Optionally infeasible for x1 > 0.6.
class Zdt1 final : public VectorObjective {
 public:
  Zdt1(std::size_t p, bool constrained) : constrained_(constrained) {
    box_.lower.assign(p, 0.0);
    box_.upper.assign(p, 1.0);
  }
  std::size_t dimension() const override { return box_.size(); }
  const Box& box() const override { return box_; }
  std::size_t objective_count() const override { return 2; }
  int simulations_per_evaluation() const override { return 1; }
  VectorEvaluation evaluate(std::span<const double> x) const override {
    VectorEvaluation e;
    e.simulations = 1;
    if (constrained_ && x[0] > 0.6) {
      e.rank = x[0] - 0.6;
      return e;
    }
    double s = 0.0;
    for (std::size_t i = 1; i < x.size(); ++i) s += x[i];
    const double g = 1.0 + 9.0 * s / static_cast<double>(x.size() - 1);
    e.values = {x[0], g * (1.0 - std::sqrt(x[0] / g))};
    e.feasible = true;
    return e;
  }

 private:
  Box box_;
  bool constrained_;
};

std::vector<ObjectiveVector> front_values(const Nsga2Result& r) {
  std::vector<ObjectiveVector> out;
  for (std::size_t i : r.front) out.push_back(r.archive[i].evaluation.values);
  return out;
}

TEST(Nsga2Search, ApproachesTheAnalyticZdt1FrontAndNeverPassesIt) {
  const Zdt1 zdt(5, false);
  Nsga2Options o;
  o.budget = 6000;
  o.population = 60;
  const Nsga2Result r = run_nsga2(zdt, o);
  EXPECT_EQ(r.archive.size(), 6000u);
  EXPECT_EQ(r.generations, 99);
  // HV of the analytic front up to (1.1, 1.1): ∫0^1 (1.1 − (1 − √x)) dx + 0.1·1.1
  const double analytic = 0.1 + 2.0 / 3.0 + 0.11;
  const double hv = hypervolume(front_values(r), {1.1, 1.1});
  EXPECT_LE(hv, analytic);
  EXPECT_GE(hv, 0.97 * analytic);
  for (const ObjectiveVector& f : front_values(r)) EXPECT_GE(f[1], 1 - std::sqrt(f[0]) - 1e-12);
}

TEST(Nsga2Search, BitIdenticalForOneAndTwoThreadsAndSeedsDiffer) {
  const Zdt1 zdt(4, true);
  Nsga2Options o;
  o.budget = 800;
  o.start = std::vector<double>{0.5, 0.5, 0.5, 0.5};
  const auto run = [&](int threads, std::uint64_t seed) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    Nsga2Options s = o;
    s.seed = seed;
    return run_nsga2(zdt, s);
  };
  const Nsga2Result a = run(1, 5), b = run(2, 5), c = run(2, 6);
  ASSERT_EQ(a.archive.size(), b.archive.size());
  for (std::size_t i = 0; i < a.archive.size(); ++i) {
    EXPECT_EQ(a.archive[i].z, b.archive[i].z) << i;
    EXPECT_EQ(a.archive[i].evaluation.values, b.archive[i].evaluation.values) << i;
  }
  EXPECT_EQ(a.front, b.front);
  EXPECT_NE(a.archive.back().z, c.archive.back().z);
  // the start is evaluated, in the first population
  bool start_seen = false;
  for (std::size_t i = 0; i < static_cast<std::size_t>(a.population); ++i)
    start_seen |= a.archive[i].z == *o.start;
  EXPECT_TRUE(start_seen);
  // only feasible points reach the front, and the constraint holds on them
  for (std::size_t i : a.front) {
    EXPECT_TRUE(a.archive[i].evaluation.feasible);
    EXPECT_LE(a.archive[i].z[0], 0.6);
  }
}

TEST(Nsga2Search, ThePolishStartsFromTheFrontsEndsAndKneeWithinTheBudget) {
  const Zdt1 zdt(4, false);
  Nsga2Options o;
  o.budget = 1000;
  o.polish_share = 0.2;
  const auto run = [&](int threads) {
    tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                              static_cast<std::size_t>(threads));
    return run_nsga2(zdt, o);
  };
  const Nsga2Result r = run(2), again = run(1);
  EXPECT_EQ(r.polishes, 3);
  EXPECT_LE(r.simulations, o.budget);
  EXPECT_EQ(r.simulations, static_cast<long>(r.archive.size()));
  ASSERT_EQ(r.archive.size(), again.archive.size());
  for (std::size_t i = 0; i < r.archive.size(); ++i) EXPECT_EQ(r.archive[i].z, again.archive[i].z);
  // NSGA-II had 800 simulations: N = 32, 24 generations; the polishes the rest
  std::size_t nsga = 0;
  while (nsga < r.archive.size() && r.archive[nsga].polish == 0) ++nsga;
  EXPECT_EQ(nsga, 800u);
  std::vector<ObjectiveVector> values;
  std::vector<std::size_t> index;
  for (std::size_t i = 0; i < nsga; ++i) {
    values.push_back(r.archive[i].evaluation.values);
    index.push_back(i);
  }
  std::vector<ObjectiveVector> front;
  std::vector<std::size_t> at;
  for (std::size_t k : non_dominated(values)) {
    front.push_back(values[k]);
    at.push_back(index[k]);
  }
  // each polish's first point is its start: the front's lowest f1, lowest f2, the knee
  const auto first_of = [&](int polish) {
    for (const ParetoEvaluation& e : r.archive)
      if (e.polish == polish) return e.z;
    return std::vector<double>{};
  };
  std::size_t lo1 = 0, lo2 = 0;
  for (std::size_t i = 1; i < front.size(); ++i) {
    if (front[i][0] < front[lo1][0]) lo1 = i;
    if (front[i][1] < front[lo2][1]) lo2 = i;
  }
  EXPECT_EQ(first_of(1), r.archive[at[lo1]].z);
  EXPECT_EQ(first_of(2), r.archive[at[lo2]].z);
  EXPECT_EQ(first_of(3), r.archive[at[knee_index(front)]].z);
}

// ZDT1 whose evaluations from the k-th on find the stop fired, as ParetoObjective's do once
// interrupt_with's flag is set: they are cut short (VectorEvaluation::interrupted).
class Zdt1CutFrom final : public VectorObjective {
 public:
  Zdt1CutFrom(std::size_t p, long k) : zdt_(p, false), k_(k) {}
  std::size_t dimension() const override { return zdt_.dimension(); }
  const Box& box() const override { return zdt_.box(); }
  std::size_t objective_count() const override { return 2; }
  int simulations_per_evaluation() const override { return 1; }
  VectorEvaluation evaluate(std::span<const double> x) const override {
    if (count_.fetch_add(1) + 1 < k_) return zdt_.evaluate(x);
    stop = true;
    VectorEvaluation e;
    e.status = EvaluationStatus::failed;
    e.interrupted = true;
    return e;
  }
  mutable std::atomic<bool> stop{false};

 private:
  Zdt1 zdt_;
  long k_;
  mutable std::atomic<long> count_{0};
};

// A batch cut short keeps what completed and nothing else: the archive holds exactly the
// k − 1 evaluations before the cut, none failed, and the simulations count them. Cut in a
// generation (the next population is not used, the generation not counted) and in the
// front's polish (each Nelder–Mead search drops its cut evaluation and stops).
TEST(Nsga2Search, ABatchTheStopCutKeepsOnlyWhatCompleted) {
  for (const long k : {21L, 811L}) {
    Zdt1CutFrom zdt(4, k);
    Nsga2Options o;
    o.budget = 1000;
    o.population = 8;
    o.polish_share = 0.2;  // NSGA-II 800 evaluations (99 generations), the polish 200
    o.stop = &zdt.stop;
    const Nsga2Result r = run_nsga2(zdt, o);
    EXPECT_EQ(r.stop.kind, StopReason::Kind::interrupted) << k;
    EXPECT_EQ(r.archive.size(), static_cast<std::size_t>(k - 1)) << k;
    EXPECT_EQ(r.simulations, k - 1) << k;
    for (const ParetoEvaluation& e : r.archive) {
      EXPECT_FALSE(e.evaluation.interrupted) << k;
      EXPECT_TRUE(e.evaluation.feasible) << k;
    }
    EXPECT_EQ(r.generations, k == 21 ? 1 : 99) << k;  // 8 + 8 before the cut at 21
    EXPECT_EQ(r.polishes > 0, k == 811) << k;
  }
}

TEST(Nsga2Search, ABudgetBelowTwoGenerationsIsRefused) {
  const Zdt1 zdt(3, false);
  Nsga2Options o;
  o.budget = 15;
  EXPECT_THROW(run_nsga2(zdt, o), std::invalid_argument);
  o.budget = 100;
  o.population = 10;
  EXPECT_THROW(run_nsga2(zdt, o), std::invalid_argument);
}

json pareto_job_document(long budget) {
  json doc = syntune::testing::short_arm_job(budget);
  doc["name"] = "short-arm-pareto";
  doc["scenarios"] = {{{"name", "nominal"}}};
  doc["holdout"] = {{{"name", "m2x0.8"}, {"mismatch", {{"m2", 0.8}}}}};
  doc["objectives"] = {{{"name", "tracking"}, {"metric", "rmse_e"}},
                       {{"name", "ripple"}, {"metric", "ripple_rms"}}};
  return doc;
}

TEST(ParetoJob, EveryFrontPointReplaysThroughItsGainsFileAndTheFrontIsNonDominated) {
  const TuningSpec spec = load_tuning(pareto_job_document(96), "pareto.json", ".");
  const fs::path out = syntune::testing::fresh_dir("pareto", "job");
  TuningJobOptions options;
  options.out_dir = out;
  options.plots = false;
  const ParetoJobResult r = run_pareto_job(spec, options);
  ASSERT_FALSE(r.summary.front.empty());
  EXPECT_EQ(r.summary.population, 8);
  EXPECT_EQ(r.summary.evaluations, 96);
  std::vector<ObjectiveVector> front;
  for (const ParetoPoint& p : r.summary.front) front.push_back(p.training);
  EXPECT_EQ(non_dominated(front).size(), front.size());
  EXPECT_DOUBLE_EQ(r.summary.hypervolume, hypervolume(front, r.summary.reference));
  EXPECT_TRUE(fs::exists(out / "pareto.csv"));
  EXPECT_TRUE(fs::exists(out / "summary.json"));

  // each gains file, applied to the base experiment and simulated as `simulate --gains`
  // does, gives the front point's objectives: Σ_c RMSE(e_c) and Σ_c ripple RMS
  for (std::size_t i = 0; i < r.summary.front.size(); ++i) {
    const json gains = json::parse(
        syntune::testing::read_text(out / ("gains_point_" + std::to_string(i + 1) + ".json")));
    const json doc = apply_gains(spec.base, "base", gains, "gains");
    const Experiment ex = spec.load(doc, "replay");
    RunOptions ro = ex.run_options;
    ro.record_trace = false;
    const SimulationResult run = simulate(ex.closed_loop(), ex.scenario, ro);
    double tracking = 0.0, ripple = 0.0;
    for (const ChannelMetrics& c : run.channels) {
      tracking += c.rmse_e;
      ripple += c.ripple_rms;
    }
    EXPECT_EQ(tracking, r.summary.front[i].training[0]) << "point " << i + 1;
    EXPECT_EQ(ripple, r.summary.front[i].training[1]) << "point " << i + 1;
  }
  const json knee = json::parse(syntune::testing::read_text(out / "gains.json"));
  EXPECT_EQ(knee["pareto"]["point"], r.summary.knee + 1);
  EXPECT_EQ(knee["controller"], r.gains["controller"]);
  fs::remove_all(out);
}

// The time limit ends the simulations in flight, the first population's too (they start
// before the search first reads the deadline): with a limit already passed when the search
// starts, nothing is evaluated and nothing failed, while the report still prices the start
// on every scenario in full.
TEST(ParetoJob, ATimeLimitEndsTheSimulationsInFlight) {
  json doc = pareto_job_document(96);
  doc["optimiser"]["time_limit"] = 1e-9;
  const TuningSpec spec = load_tuning(doc, "pareto.json", ".");
  const fs::path out = syntune::testing::fresh_dir("pareto", "time_limit");
  TuningJobOptions options;
  options.out_dir = out;
  options.plots = false;
  const ParetoJobResult r = run_pareto_job(spec, options);
  EXPECT_EQ(r.summary.outcome, TuningOutcome::time_limit);
  EXPECT_EQ(r.summary.evaluations, 0);
  EXPECT_EQ(r.summary.simulations, 0);
  EXPECT_TRUE(r.summary.front.empty());
  const ParetoObjective objectives(spec, spec.scenarios);
  EXPECT_EQ(r.summary.start_training,
            objectives.values_of(spec.space.start_values()).evaluation.values);
  EXPECT_EQ(syntune::testing::read_text(out / "evaluations.csv").find("failed"), std::string::npos);
  fs::remove_all(out);
}

// A Pareto job stopped part-way keeps a checkpoint, and --resume continues it to the files
// of the uninterrupted job, byte for byte (pareto.csv, evaluations.csv, every gains file),
// answering the checkpoint's evaluations from memory; the completed job removes it.
TEST(ParetoJob, AStoppedJobResumesToTheUninterruptedJobsFiles) {
  json doc = pareto_job_document(240);
  doc["optimiser"]["front_polish"] = 0.2;
  const TuningSpec spec = load_tuning(doc, "pareto.json", ".");
  const fs::path dir = syntune::testing::fresh_dir("pareto", "resume");
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir / "full";
  const ParetoJobResult full = run_pareto_job(spec, options);
  ASSERT_EQ(full.outcome, TuningOutcome::completed);
  ASSERT_GT(full.summary.polishes, 0);
  EXPECT_FALSE(fs::exists(dir / "full" / "checkpoint.json"));

  std::atomic<bool> stop{false};
  options.out_dir = dir / "cut";
  options.stop = &stop;
  options.progress_interval = 0.0;
  options.checkpoint_interval = 1e9;  // only the stop's checkpoint
  options.progress = [&](const TuningProgress& p) {
    if (p.simulations >= 80) stop = true;
  };
  const ParetoJobResult cut = run_pareto_job(spec, options);
  ASSERT_EQ(cut.outcome, TuningOutcome::interrupted);
  ASSERT_TRUE(fs::exists(dir / "cut" / "checkpoint.json"));
  EXPECT_LT(cut.summary.evaluations, full.summary.evaluations);

  stop = false;
  options.progress = nullptr;
  options.resume_dir = dir / "cut";
  const ParetoJobResult resumed = run_pareto_job(spec, options);
  EXPECT_EQ(resumed.outcome, TuningOutcome::completed);
  // every evaluation of the cut run, and each later call for one of its points
  EXPECT_GE(resumed.summary.replayed_from_checkpoint, cut.summary.evaluations);
  EXPECT_FALSE(fs::exists(dir / "cut" / "checkpoint.json"));
  ASSERT_EQ(resumed.summary.front.size(), full.summary.front.size());
  for (const std::string name : {"pareto.csv", "evaluations.csv", "gains.json"}) {
    EXPECT_EQ(syntune::testing::read_text(dir / "cut" / name),
              syntune::testing::read_text(dir / "full" / name))
        << name;
  }
  for (std::size_t i = 1; i <= full.summary.front.size(); ++i) {
    const std::string name = "gains_point_" + std::to_string(i) + ".json";
    EXPECT_EQ(syntune::testing::read_text(dir / "cut" / name),
              syntune::testing::read_text(dir / "full" / name))
        << name;
  }
  fs::remove_all(dir);
}

// A Pareto checkpoint is data from outside: one written by another job, a field out of its
// range or inconsistent, a point given twice, and objective values of any front point
// edited to look better are refused, naming the file and the entry, before anything is
// resumed from it; a refused resume leaves the output folder's results as they were.
TEST(ParetoJob, ACheckpointThatLiesIsRefused) {
  const TuningSpec spec = load_tuning(pareto_job_document(96), "pareto.json", ".");
  const fs::path dir = syntune::testing::fresh_dir("pareto", "lying_checkpoint");
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir / "full";
  ASSERT_EQ(run_pareto_job(spec, options).outcome, TuningOutcome::completed);
  const std::string full_front = syntune::testing::read_text(dir / "full" / "pareto.csv");
  ASSERT_FALSE(full_front.empty());
  std::atomic<bool> stop{false};
  options.out_dir = dir / "cut";
  options.stop = &stop;
  options.progress_interval = 0.0;
  options.progress = [&](const TuningProgress& p) {
    if (p.simulations >= 24) stop = true;
  };
  ASSERT_EQ(run_pareto_job(spec, options).outcome, TuningOutcome::interrupted);
  const json good = json::parse(syntune::testing::read_text(dir / "cut" / "checkpoint.json"));
  stop = false;
  options.progress = nullptr;
  options.out_dir = dir / "full";  // complete results, which a refusal must leave alone
  options.resume_dir = dir / "edited";
  const auto refusal = [&](const json& checkpoint) {
    fs::create_directories(dir / "edited");
    std::ofstream(dir / "edited" / "checkpoint.json") << checkpoint.dump();
    try {
      (void)run_pareto_job(spec, options);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  // the checkpoint's front: its feasible entries that no other feasible entry dominates
  const json& list = good["evaluations"];
  std::vector<std::size_t> feasible;
  std::vector<ObjectiveVector> values;
  for (std::size_t k = 0; k < list.size(); ++k) {
    if (!list[k][1].get<bool>()) continue;
    feasible.push_back(k);
    values.push_back(list[k][2].get<ObjectiveVector>());
  }
  const std::vector<std::size_t> front = non_dominated(values);
  ASSERT_GE(front.size(), 2u);
  for (const std::size_t f : {front.front(), front.back()}) {  // any front point, not one
    const std::size_t k = feasible[f];
    json better = good;
    better["evaluations"][k][2][1] = 0.5 * list[k][2][1].get<double>();
    const std::string edited = refusal(better);
    EXPECT_NE(edited.find("checkpoint.json: evaluations[" + std::to_string(k) + "] claims"),
              std::string::npos)
        << edited;
  }
  const std::size_t k = feasible[front.front()];
  json twice = good;
  twice["evaluations"].push_back(list[k]);
  EXPECT_NE(refusal(twice).find("the same z as evaluations[" + std::to_string(k) + "]"),
            std::string::npos);
  json diverged = good;
  diverged["evaluations"][k][4] = "diverged";
  EXPECT_NE(refusal(diverged).find("a feasible entry has status ok"), std::string::npos);
  json no_simulation = good;
  no_simulation["evaluations"][k][5] = 0;
  EXPECT_NE(refusal(no_simulation).find("an entry that is not failed ran 1"), std::string::npos);
  json other = good;
  other["job"]["seed"] = 99;
  EXPECT_NE(refusal(other).find("written by another job (seed: 99 in the checkpoint"),
            std::string::npos);
  json out_of_box = good;
  out_of_box["evaluations"][0][0][0] = 1e9;
  EXPECT_NE(refusal(out_of_box).find("evaluations[0]: z[0]"), std::string::npos);
  json single = good;  // the other kind of job's: named, with the file that resumes it
  single.erase("syntune_pareto_checkpoint");
  single["syntune_checkpoint"] = 1;
  EXPECT_NE(
      refusal(single).find("a single-objective tuning job's checkpoint; this is a Pareto job"),
      std::string::npos);
  json wrong_count = good;
  wrong_count["evaluations"][k][2].push_back(1.0);
  EXPECT_NE(refusal(wrong_count).find("values: expected 2 numbers"), std::string::npos);
  EXPECT_EQ(syntune::testing::read_text(dir / "full" / "pareto.csv"), full_front);
  options.resume_dir = dir / "missing";
  try {
    (void)run_pareto_job(spec, options);
    ADD_FAILURE() << "a missing --resume folder was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no such folder"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "missing"));
  // a refused resume into a folder it made leaves no folder; into an empty one, the folder
  const fs::path kept_out = options.out_dir;
  options.resume_dir = dir / "edited";
  options.out_dir = dir / "new";
  EXPECT_NE(refusal(other).find("written by another job"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir / "new"));
  fs::create_directories(dir / "empty");
  options.out_dir = dir / "empty";
  EXPECT_NE(refusal(other).find("written by another job"), std::string::npos);
  EXPECT_TRUE(fs::is_directory(dir / "empty"));
  options.out_dir = kept_out;
  // the good one resumes
  options.resume_dir = dir / "edited";
  options.out_dir = dir / "resumed";
  EXPECT_EQ(refusal(good), "accepted");
  fs::remove_all(dir);
}

// An interrupt that fired cuts evaluate() (no values, interrupted) but never values_of().
TEST(ParetoJob, AFiredInterruptCutsTheSearchsEvaluationsNotTheReports) {
  const TuningSpec spec = load_tuning(pareto_job_document(96), "pareto.json", ".");
  ParetoObjective objectives(spec, spec.scenarios);
  const std::vector<double> start = spec.space.start_values();
  const VectorEvaluation whole = objectives.evaluate(spec.space.to_internal(start));
  ASSERT_TRUE(whole.feasible);
  const std::atomic<bool> stop{true};
  objectives.interrupt_with({&stop, std::nullopt});
  const VectorEvaluation cut = objectives.evaluate(spec.space.to_internal(start));
  EXPECT_TRUE(cut.interrupted);
  EXPECT_FALSE(cut.feasible);
  EXPECT_EQ(cut.status, EvaluationStatus::failed);
  EXPECT_EQ(objectives.values_of(start).evaluation.values, whole.values);
  objectives.interrupt_with({});
  EXPECT_EQ(objectives.evaluate(spec.space.to_internal(start)).values, whole.values);
}

// A vector evaluation carried through an Objective's residual channel (what an MPI job's
// workers answer) reads back bit for bit: feasible values, an infeasible rank and status,
// a failure and an interruption; a carrier of the wrong size is refused.
TEST(VectorThroughResiduals, EveryKindOfEvaluationReadsBackBitForBit) {
  struct Kinds final : VectorObjective {
    Box b{{0.0, 0.0}, {1.0, 1.0}};
    std::size_t dimension() const override { return 2; }
    const Box& box() const override { return b; }
    std::size_t objective_count() const override { return 3; }
    int simulations_per_evaluation() const override { return 4; }
    VectorEvaluation evaluate(std::span<const double> z) const override {
      VectorEvaluation e;
      e.simulations = 4;
      if (z[0] < 0.25) {  // feasible, values with every bit used
        e.feasible = true;
        e.values = {std::sqrt(2.0) * z[1], -std::exp(z[0]), 1e-300 + z[0] / 3.0};
      } else if (z[0] < 0.5) {  // infeasible: a rank, diverged
        e.rank = std::nextafter(1.0 + z[1], 2.0);
        e.status = EvaluationStatus::diverged;
      } else if (z[0] < 0.75) {  // failed
        e.rank = 1e30;
        e.status = EvaluationStatus::failed;
        e.simulations = 2;
      } else {  // cut by the stop
        e.rank = 1e30;
        e.status = EvaluationStatus::failed;
        e.interrupted = true;
        e.simulations = 1;
      }
      return e;
    }
  } kinds;
  const VectorThroughResiduals carried(kinds);
  EXPECT_EQ(carried.residual_count(), 4u);
  const VectorFromResiduals read(carried, kinds.objective_count());
  for (const double z0 : {0.1, 0.3, 0.6, 0.9}) {
    const std::vector<double> z{z0, 0.7};
    SCOPED_TRACE(z0);
    const VectorEvaluation a = kinds.evaluate(z), b = read.evaluate(z);
    EXPECT_EQ(b.feasible, a.feasible);
    EXPECT_EQ(b.values, a.values);
    EXPECT_EQ(b.status, a.status);
    EXPECT_EQ(b.simulations, a.simulations);
    EXPECT_EQ(b.interrupted, a.interrupted);
    if (!a.feasible && !a.interrupted) {
      EXPECT_EQ(b.rank, a.rank);
    }
  }
  EXPECT_THROW(VectorFromResiduals(carried, 2), std::invalid_argument);
  std::vector<double> short_buffer(2);  // not residual_count(): failed, never out of bounds
  EXPECT_EQ(carried.residuals(std::vector<double>{0.1, 0.7}, short_buffer).status,
            EvaluationStatus::failed);
  // the answers the transport makes itself (MpiObjective): a call cut before it went out
  // (interrupted, the largest cost, zero residuals) and a far side that threw (failed)
  struct Transport final : Objective {
    Box b{{0.0}, {1.0}};
    bool cut = true;
    std::size_t dimension() const override { return 1; }
    const Box& box() const override { return b; }
    int simulations_per_evaluation() const override { return 4; }
    std::size_t residual_count() const override { return 4; }
    Evaluation evaluate(std::span<const double>, double) const override { return {}; }
    Evaluation residuals(std::span<const double>, std::span<double> r) const override {
      std::fill(r.begin(), r.end(), 0.0);
      return {std::numeric_limits<double>::max(), EvaluationStatus::failed, cut ? 0 : 4, cut};
    }
  } transport;
  const VectorFromResiduals far(transport, 3);
  VectorEvaluation e = far.evaluate(std::vector<double>{0.5});
  EXPECT_TRUE(e.interrupted);
  EXPECT_FALSE(e.feasible);
  EXPECT_EQ(e.status, EvaluationStatus::failed);
  transport.cut = false;
  e = far.evaluate(std::vector<double>{0.5});
  EXPECT_FALSE(e.interrupted);
  EXPECT_FALSE(e.feasible);
  EXPECT_TRUE(e.values.empty());
  EXPECT_EQ(e.rank, std::numeric_limits<double>::max());
  EXPECT_EQ(e.status, EvaluationStatus::failed);
  EXPECT_EQ(e.simulations, 4);
}

// A Pareto job whose evaluations go to a remote evaluator (TuningJobOptions::evaluator_for,
// here one in this process that forwards to the carrier it is given and counts the calls)
// gives the local job's files byte for byte, and the searches asked it, not the objective.
TEST(ParetoJob, ARemoteEvaluatorGivesTheLocalJobsFiles) {
  const TuningSpec spec = load_tuning(pareto_job_document(96), "pareto.json", ".");
  const fs::path dir = syntune::testing::fresh_dir("pareto", "remote");
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir / "local";
  const ParetoJobResult local = run_pareto_job(spec, options);
  struct Counting final : ForwardingObjective {
    using ForwardingObjective::ForwardingObjective;
    Evaluation residuals(std::span<const double> z, std::span<double> r) const override {
      ++calls;
      return inner_.residuals(z, r);
    }
    mutable std::atomic<long> calls{0};
  };
  std::shared_ptr<const Counting> remote;
  options.evaluator_for = [&](const TuningSpec&, const Objective& training,
                              const SimulationInterrupt&) -> std::shared_ptr<const Objective> {
    remote = std::make_shared<const Counting>(training);
    return remote;
  };
  options.out_dir = dir / "remote";
  const ParetoJobResult far = run_pareto_job(spec, options);
  ASSERT_TRUE(remote);
  EXPECT_EQ(remote->calls.load(), far.summary.evaluations);
  for (const std::string name : {"pareto.csv", "evaluations.csv", "gains.json"}) {
    EXPECT_EQ(syntune::testing::read_text(dir / "remote" / name),
              syntune::testing::read_text(dir / "local" / name))
        << name;
  }
  EXPECT_EQ(far.summary.front.size(), local.summary.front.size());
  fs::remove_all(dir);
}

TEST(ParetoJob, TheScalarisedSpecCostsTrackingPlusWeightTimesRipple) {
  const TuningSpec spec = load_tuning(pareto_job_document(96), "pareto.json", ".");
  const ParetoObjective objectives(spec, spec.scenarios);
  for (double w : {0.0, 0.01, 3.0}) {
    const TuningSpec scalar = studies::scalarised_spec(spec, w, 100, 1);
    const ExperimentObjective cost(scalar, scalar.scenarios);
    for (const std::vector<double>& values :
         {spec.space.start_values(), std::vector<double>{20.0, 40.0, 0.01}}) {
      const VectorEvaluation f = objectives.values_of(values).evaluation;
      ASSERT_TRUE(f.feasible);
      const Evaluation J = cost.evaluate(scalar.space.to_internal(values), INFINITY);
      EXPECT_NEAR(J.cost, f.values[0] + w * f.values[1], 1e-12 * (1 + J.cost)) << w;
    }
  }
}

TEST(ParetoJob, TheLoaderNamesTheKeyOfEveryBadObjective) {
  const auto error_of = [](const json& doc) {
    try {
      load_tuning(doc, "p.json", ".");
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  json doc = pareto_job_document(96);
  json one = doc;
  one["objectives"].erase(1);
  EXPECT_NE(error_of(one).find("objectives"), std::string::npos);
  json bad_metric = doc;
  bad_metric["objectives"][1]["metric"] = "smoothness";
  EXPECT_NE(error_of(bad_metric).find("objectives[1].metric"), std::string::npos);
  json bad_channel = doc;
  bad_channel["objectives"][0]["channels"] = {3};
  EXPECT_NE(error_of(bad_channel).find("[1, 2]"), std::string::npos);
  json partial = doc;
  partial["objectives"][0]["reference"] = 1.0;
  EXPECT_NE(error_of(partial).find("every objective or for none"), std::string::npos);
  json twice = doc;
  twice["objectives"][1]["name"] = "tracking";
  EXPECT_NE(error_of(twice).find("earlier objective"), std::string::npos);
  json population = doc;
  population["optimiser"]["population"] = 10;
  EXPECT_NE(error_of(population).find("optimiser.population"), std::string::npos);
  json portfolio = doc;
  portfolio["optimiser"]["pipeline"] = "portfolio";
  EXPECT_NE(error_of(portfolio).find("optimiser.pipeline"), std::string::npos);
  json no_objectives = syntune::testing::short_arm_job(96);
  no_objectives["optimiser"]["pipeline"] = "nsga2";
  EXPECT_NE(error_of(no_objectives).find("optimiser.pipeline"), std::string::npos);
  json overshoot = doc;
  overshoot["objectives"][0]["metric"] = "overshoot_percent";
  EXPECT_NE(error_of(overshoot).find("objectives[0].metric"), std::string::npos);
  EXPECT_EQ(error_of(doc), "no error");

  // a budget that cannot pay for two generations: the job says so before any simulation
  const TuningSpec small = load_tuning(pareto_job_document(10), "p.json", ".");
  TuningJobOptions options;
  options.out_dir = syntune::testing::fresh_dir("pareto", "small");
  EXPECT_THROW(run_pareto_job(small, options), InputError);
  fs::remove_all(options.out_dir);
}

}  // namespace
