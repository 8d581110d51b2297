// The tuner over experiment files: costs and penalties against their definitions,
// pruning against the unpruned cost, residuals against the metrics, parameter paths,
// whole jobs (cost falls, replay bit for bit, threads, interrupt and resume), and bad
// tuning and gains files.
#include <gtest/gtest.h>

#include <sys/wait.h>
#include <iomanip>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numeric>
#include <set>
#include <sstream>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/tuner/cost.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace syntune;
using namespace syntune::optimisers;
using namespace syntune::tuner;

namespace {

using syntune::testing::read_text;

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("tuner", name);
}

using syntune::testing::run_cli;

json short_job(long budget) {
  return syntune::testing::short_arm_job(budget);
}

TuningSpec spec_of(const json& doc) {
  return load_tuning(doc, "test.json", fs::temp_directory_path());
}

}  // namespace

TEST(Cost, DivergedRunsCostMoreThanAnyCompletedRunAndLessTheLongerTheySurvive) {
  CostSpec c;
  c.channels = {ChannelCostWeights{1.0}};
  SimulationResult done;
  done.channels.resize(1);
  done.channels[0].rmse_e = 1e9;  // capped at P
  EXPECT_EQ(c.scenario_cost(done, 10.0), c.divergence_penalty);
  SimulationResult early, late;
  early.status = late.status = RunStatus::diverged;
  early.end_time = 1.0;
  late.end_time = 9.0;
  early.channels = late.channels = {ChannelMetrics{}};
  EXPECT_GT(c.scenario_cost(late, 10.0), c.divergence_penalty);
  EXPECT_GT(c.scenario_cost(early, 10.0), c.scenario_cost(late, 10.0));
  EXPECT_LE(c.scenario_cost(early, 10.0), 2.0 * c.divergence_penalty);
  EXPECT_TRUE(std::isfinite(c.scenario_cost(early, 10.0)));
}

TEST(Cost, CvarAgreesWithItsDefinitionByEnumeration) {
  // equal weights: CVaR_α is the mean of the worst ceil-free α·S costs when α·S is whole
  CostSpec c;
  c.aggregation = Aggregation::cvar;
  const std::vector<double> costs = {0.3, 2.0, 0.1, 5.0, 1.0};
  const std::vector<double> w(5, 1.0);
  for (int k = 1; k <= 5; ++k) {
    c.cvar_alpha = k / 5.0;
    std::vector<double> sorted = costs;
    std::sort(sorted.rbegin(), sorted.rend());
    const double expected = std::accumulate(sorted.begin(), sorted.begin() + k, 0.0) / k;
    EXPECT_NEAR(c.aggregate(costs, w), expected, 1e-12) << k;
  }
  c.aggregation = Aggregation::max;
  EXPECT_EQ(c.aggregate(costs, w), 5.0);
  c.aggregation = Aggregation::mean;
  EXPECT_NEAR(c.aggregate(costs, w), 8.4 / 5.0, 1e-12);
}

TEST(ExperimentObjective, PrunedCostIsALowerBoundAndNeverBelowTheBest) {
  const TuningSpec spec = spec_of(short_job(10));
  const ExperimentObjective objective(spec, spec.scenarios);
  // a grid of candidates: pruning against each bound keeps the unpruned order
  for (double c1 : {2.0, 11.0, 40.0}) {
    for (double mu : {-3.0, -2.5}) {
      const std::vector<double> z = {c1, 10.1, mu};
      const Evaluation full = objective.evaluate(z, INFINITY);
      ASSERT_NE(full.status, EvaluationStatus::pruned);
      for (double bound : {0.5 * full.cost, 0.9 * full.cost, 1.1 * full.cost}) {
        const Evaluation p = objective.evaluate(z, bound);
        if (p.status == EvaluationStatus::pruned) {
          EXPECT_LE(p.cost, full.cost + 1e-15) << c1 << " " << mu << " " << bound;
          EXPECT_GE(p.cost, bound);
        } else {
          EXPECT_EQ(p.cost, full.cost);  // not pruned: the same bits
        }
      }
      // a bound above the true cost can never prune
      EXPECT_NE(objective.evaluate(z, 1.1 * full.cost).status, EvaluationStatus::pruned);
    }
  }
}

// Once its interrupt fires, the objective ends its simulations (the start's evaluation, ok
// before, is failed: cut short), residuals() too; report() runs in full; and with the
// interrupt taken away it evaluates as before, to the same bits. A deadline already past
// does the same as the flag.
TEST(ExperimentObjective, AFiredInterruptEndsItsSimulationsButNotTheReport) {
  const TuningSpec spec = spec_of(short_job(10));
  ExperimentObjective objective(spec, spec.scenarios);
  const std::vector<double> z = spec.space.to_internal(spec.space.start_values());
  std::vector<double> r(objective.residual_count());
  const Evaluation before = objective.evaluate(z, INFINITY);
  ASSERT_EQ(before.status, EvaluationStatus::ok);
  ASSERT_EQ(objective.residuals(z, r).status, EvaluationStatus::ok);
  std::atomic<bool> stop{false};
  objective.interrupt_with({&stop, std::nullopt});
  EXPECT_EQ(objective.evaluate(z, INFINITY).cost, before.cost);  // armed, not fired
  stop = true;
  const Evaluation cut = objective.evaluate(z, INFINITY);
  EXPECT_EQ(cut.status, EvaluationStatus::failed);
  EXPECT_TRUE(cut.interrupted);
  EXPECT_FALSE(before.interrupted);
  EXPECT_EQ(objective.residuals(z, r).status, EvaluationStatus::failed);
  double aggregate = 0.0;
  const std::vector<ScenarioRun> runs = objective.report(spec.space.start_values(), &aggregate);
  EXPECT_EQ(runs.front().result.status, RunStatus::completed);
  EXPECT_EQ(aggregate, before.cost);
  objective.interrupt_with({nullptr, std::chrono::steady_clock::now()});
  EXPECT_EQ(objective.evaluate(z, INFINITY).status, EvaluationStatus::failed);
  objective.interrupt_with({});
  EXPECT_EQ(objective.evaluate(z, INFINITY).cost, before.cost);
}

TEST(ExperimentObjective, ResidualsSumToTheWeightedMeanSquaredError) {
  // Σ r² = Σ_j w_j·RMSE(e_j)² computed independently from the metrics
  const TuningSpec spec = spec_of(short_job(10));
  const ExperimentObjective objective(spec, spec.scenarios);
  const std::vector<double> z = {11.0, 10.1, std::log10(0.002)};
  std::vector<double> r(objective.residual_count());
  ASSERT_GT(r.size(), 0u);
  const Evaluation e = objective.residuals(z, r);
  ASSERT_EQ(e.status, EvaluationStatus::ok);
  double sum = 0.0;
  for (double v : r) sum += v * v;
  double aggregate = 0.0;
  const auto runs = objective.report(spec.space.start_values(), &aggregate);
  double expected = 0.0;
  for (const ChannelMetrics& m : runs[0].result.channels) expected += m.rmse_e * m.rmse_e;
  EXPECT_NEAR(sum, expected, 1e-12 * expected);
  EXPECT_NEAR(e.cost, aggregate, 1e-15);
}

TEST(ExperimentObjective, DivergingAndRefusedCandidatesArePenalisedNotFatal) {
  json doc = short_job(10);
  // without torque limits, mu = 1 diverges on the arm (the notes: mu >= 0.01 diverges)
  doc["experiment"]["plant"].erase("limits");
  const TuningSpec spec = spec_of(doc);
  const ExperimentObjective objective(spec, spec.scenarios);
  const Evaluation d = objective.evaluate(std::vector<double>{11.0, 10.1, 0.0}, INFINITY);
  EXPECT_EQ(d.status, EvaluationStatus::diverged);
  EXPECT_GT(d.cost, spec.cost.divergence_penalty);
  EXPECT_LE(d.cost, 2.0 * spec.cost.divergence_penalty);

  // sigma_lo and sigma_hi each valid at its bounds, refused together (sigma_lo > sigma_hi)
  json base =
      parse_json(read_text(std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/afintsc.json"),
                 "afintsc.json");
  base["scenario"]["horizon"] = 0.5;
  json fuzzy = {
      {"syntune_tuning", 1},
      {"experiment", base},
      {"parameters",
       {{{"path", "controller.mu.inputs.e.sets[0].sigma[0]"}, {"min", 0.1}, {"max", 0.24}},
        {{"path", "controller.mu.inputs.e.sets[0].sigma[1]"}, {"min", 0.16}, {"max", 0.3}}}},
      // DIRECT's trisection reaches the corner where sigma_lo > sigma_hi
      {"optimiser", {{"pipeline", "single"}, {"algorithm", "GN_DIRECT_L"}, {"budget", 60}}}};
  const TuningSpec fs_spec = spec_of(fuzzy);
  const ExperimentObjective fobj(fs_spec, fs_spec.scenarios);
  const Evaluation refused = fobj.evaluate(std::vector<double>{0.24, 0.16}, INFINITY);
  EXPECT_EQ(refused.status, EvaluationStatus::failed);
  EXPECT_EQ(refused.cost, fs_spec.cost.failed_cost());
  // and a whole job over that space completes, counting them
  const fs::path dir = fresh_dir("refused");
  TuningJobOptions options;
  options.out_dir = dir;
  options.plots = false;
  const TuningJobResult r = run_tuning_job(fs_spec, options);
  EXPECT_EQ(r.outcome, TuningOutcome::completed);
  EXPECT_GT(r.summary.failed, 0);
  EXPECT_LT(r.summary.cost.training, fs_spec.cost.divergence_penalty);
  fs::remove_all(dir);
}

TEST(ParameterSpace, PerChannelIndexExpandsASharedGain) {
  json doc = short_job(10);
  doc["parameters"] = {{{"path", "controller.c2[1]"}, {"min", 1}, {"max", 30}}};
  const TuningSpec spec = spec_of(doc);
  EXPECT_TRUE(spec.resolved["controller"]["c2"].is_array());
  const json tuned = spec.experiment_with({20.0});
  EXPECT_EQ(tuned["controller"]["c2"][0], 10.1);  // channel 1 keeps the file's value
  EXPECT_EQ(tuned["controller"]["c2"][1], 20.0);
}

// The summary's "threads busy" line covers every stage of the job, the report's last: on
// one thread no stage's CPU time exceeds its wall time (beyond the clocks' granularity),
// and the report's stage is timed to its last file but summary.json.
TEST(TuningJob, ReportsHowBusyEachStageKeptTheThreads) {
  json doc = short_job(20);
  doc["optimiser"]["threads"] = 1;
  const TuningSpec spec = spec_of(doc);
  const fs::path dir = fresh_dir("stage_timings");
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir;
  const TuningJobResult r = run_tuning_job(spec, options);
  const std::vector<StageTiming>& t = r.summary.timings;
  ASSERT_GE(t.size(), 2u);
  EXPECT_EQ(t.front().stage, "warm start");
  EXPECT_EQ(t.back().stage, "report");
  double walls = 0.0;
  for (const StageTiming& stage : t) {
    EXPECT_GT(stage.wall_seconds, 0.0) << stage.stage;
    EXPECT_LE(stage.cpu_seconds, stage.wall_seconds + 0.02) << stage.stage;
    walls += stage.wall_seconds;
  }
  EXPECT_LE(walls, r.summary.seconds);  // the stages follow one another within the job
  EXPECT_NE(r.report.find(", report "), std::string::npos) << r.report;
  fs::remove_all(dir);
}

// A log-scaled start does not round-trip in doubles (10^log10(0.003) != 0.003); the space
// maps the start's coordinate back to the start itself, so the searches evaluate the same
// point the report prices.
TEST(ParameterSpace, ALogScaledStartRoundTripsExactly) {
  json doc = short_job(20);
  doc["parameters"][2]["start"] = 0.003;
  const TuningSpec spec = spec_of(doc);
  ASSERT_NE(std::pow(10.0, std::log10(0.003)), 0.003);  // the problem this solves
  const std::vector<double> start = spec.space.start_values();
  EXPECT_EQ(spec.space.to_physical(spec.space.to_internal(start)), start);
  // elsewhere the log scale is what it is
  const double z = spec.space.to_internal(2, 0.003) + 0.5;
  EXPECT_EQ(spec.space.to_physical(2, z), std::pow(10.0, z));

  const fs::path dir = fresh_dir("log_start");
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir;
  const TuningSummary s = run_tuning_job(spec, options).summary;
  std::istringstream csv(read_text(dir / "evaluations.csv"));
  std::string line, start_row;
  while (std::getline(csv, line))
    if (line.rfind("warm_start,", 0) == 0) start_row = line;
  ASSERT_FALSE(start_row.empty());
  const double searched =
      std::stod(start_row.substr(start_row.rfind(',', start_row.rfind(',') - 1) + 1));
  EXPECT_EQ(searched, s.cost.start_training) << start_row;
  fs::remove_all(dir);
}

// A result is flagged where it may not be trusted: a budget under 50 evaluations per
// parameter, a tuned value on a bound (named); nothing for an interior point and a budget
// that affords enough.
TEST(TuningSummary, WarnsOfASmallBudgetAndOfValuesOnABound) {
  TuningSummary s;
  s.parameters = {{"controller.c1", 11.0, 0.0, 0.0, 50.0, ParameterScale::linear},
                  {"controller.c2", 10.1, 100.0, 0.1, 100.0, ParameterScale::linear},
                  {"controller.mu.value", 0.002, 0.01, 1e-4, 1.0, ParameterScale::log}};
  s.budget = 400;
  std::vector<std::string> w = result_warnings(s, 1);
  ASSERT_EQ(w.size(), 2u);
  EXPECT_NE(w[0].find("controller.c1 = 0 sits on its lower bound"), std::string::npos) << w[0];
  EXPECT_NE(w[1].find("controller.c2 = 100 sits on its upper bound"), std::string::npos) << w[1];
  s.budget = 299;  // 299 evaluations < 50 x 3 x 2 scenarios per evaluation
  w = result_warnings(s, 2);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NE(w[0].find("affords 149 evaluations for 3 parameters, below 50 per parameter (150)"),
            std::string::npos)
      << w[0];
  s.parameters.resize(1);
  s.parameters[0].tuned = 25.0;
  s.budget = 50;
  EXPECT_TRUE(result_warnings(s, 1).empty());
  // near a bound: within 1 % of the range, in the searches' coordinates (0.03 decades is
  // 0.75 % of a four-decade log range); 2 % in is interior
  s.budget = 400;
  s.parameters = {
      {"controller.alpha1", 1.1, 1.01035, 1.01, 1.99, ParameterScale::linear},
      {"controller.nu_over_rho", 1.2, 1.99 - 0.0098 * 2, 1.01, 1.99, ParameterScale::linear},
      {"controller.mu.value", 0.002, 0.000108522, 1e-4, 1.0, ParameterScale::log},
      {"controller.mu.gamma", 0.002, std::pow(10.0, -0.03), 1e-4, 1.0, ParameterScale::log}};
  w = result_warnings(s, 1);
  ASSERT_EQ(w.size(), 3u);
  EXPECT_NE(w[0].find("controller.alpha1 = 1.01035 lies 0.036 % of its range from its lower "
                      "bound 1.01"),
            std::string::npos)
      << w[0];
  EXPECT_NE(w[1].find("controller.mu.value = 0.000108522 lies 0.89 % of its log range from its "
                      "lower bound 0.0001"),
            std::string::npos)
      << w[1];
  EXPECT_NE(w[2].find("controller.mu.gamma = 0.933254 lies 0.75 % of its log range from its "
                      "upper bound 1"),
            std::string::npos)
      << w[2];
}

// The phrase both jobs' warnings use (the single-objective job's tuned values, the Pareto
// job's knee): the share of the range in the searches' coordinates, on either side.
TEST(TuningSummary, BoundProximityIsTheShareOfTheRangeInTheSearchesCoordinates) {
  const auto near = [](double tuned, double min, double max, ParameterScale scale) {
    return bound_proximity({"p", min, tuned, min, max, scale});
  };
  EXPECT_EQ(near(0.0, 0.0, 50.0, ParameterScale::linear), "sits on its lower bound");
  EXPECT_EQ(near(50.0, 0.0, 50.0, ParameterScale::linear), "sits on its upper bound");
  EXPECT_EQ(near(49.75, 0.0, 50.0, ParameterScale::linear),
            "lies 0.5 % of its range from its upper bound 50");
  EXPECT_EQ(near(1.0, 0.0, 50.0, ParameterScale::linear), "");  // 2 %
  EXPECT_EQ(near(1e-6, 0.0, 50.0, ParameterScale::linear), "sits on its lower bound");
  EXPECT_EQ(near(-1.0, 0.0, 50.0, ParameterScale::linear), "lies outside its range");
  EXPECT_EQ(near(std::nan(""), 0.0, 50.0, ParameterScale::linear), "");
  // on a four-decade log range, 0.05 decades above the lower bound is 1.25 % of it
  // (interior) and 0.03 decades 0.75 % (near), though linearly both lie within 0.002 %
  EXPECT_EQ(near(std::pow(10.0, -3.95), 1e-4, 1.0, ParameterScale::log), "");
  EXPECT_NE(near(std::pow(10.0, -3.97), 1e-4, 1.0, ParameterScale::log).find("0.75 % of its log"),
            std::string::npos);
}

TEST(ParameterSpace, DefaultSpacesExistForEveryLaw) {
  // the hydraulic files are third order: alpha1's default range is clipped to what the
  // alpha chain allows (found by the fuzz work: it used to be refused at its max)
  for (const char* file :
       {"robot2dof/fintsc.json", "robot2dof/afintsc.json", "robot2dof/fintsc_type1.json",
        "robot2dof/ntsmc.json", "robot2dof/synergetic.json", "hydraulic/afintsc.json",
        "hydraulic/ntsmc.json", "user_plants/chain3_fintsc.json"}) {
    json doc = {{"syntune_tuning", 1},
                {"experiment", std::string(SYNTUNE_SOURCE_DIR) + "/experiments/" + file},
                {"parameters", "default"}};
    const TuningSpec spec = load_tuning(doc, "t.json", "/");
    EXPECT_GE(spec.space.size(), 2u) << file;
    for (const TunedParameter& p : spec.space.parameters()) {
      EXPECT_LE(p.min, p.start) << file << " " << p.path;
      EXPECT_GE(p.max, p.start) << file << " " << p.path;
    }
  }
}

TEST(TuningJob, LowersTheCostAndTheGainsReplayBitForBit) {
  const fs::path dir = fresh_dir("replay");
  // the shipped default job with a small budget
  ASSERT_EQ(run_cli("tune --default --budget 120 --no-plot -o " + (dir / "out").string()).status,
            0);
  const json gains = parse_json(read_text(dir / "out/gains.json"), "gains.json");
  const double start = gains["cost"]["start_training"], tuned = gains["cost"]["training"];
  EXPECT_LT(tuned, 0.6 * start) << start << " -> " << tuned;
  // both replay forms give the reported nominal metrics exactly
  ASSERT_EQ(run_cli("simulate " + (dir / "out/tuned_experiment.json").string() +
                    " --no-trace -q -o " + (dir / "a").string())
                .status,
            0);
  const syntune::testing::Outcome replay =
      run_cli("simulate " + (dir / "out/base_experiment.json").string() + " --gains " +
              (dir / "out/gains.json").string() + " --no-trace -q -o " + (dir / "b").string());
  ASSERT_EQ(replay.status, 0) << replay.output;
  EXPECT_EQ(replay.output.find("warning"), std::string::npos) << replay.output;
  // gains edited by hand replay as edited, with a warning naming the value: what the file
  // records (cost, metrics) is not theirs
  json edited = gains;
  const std::string path = gains["parameters"][0]["path"];
  ASSERT_EQ(path.rfind("controller.", 0), 0u) << path;
  const std::string key = path.substr(std::string("controller.").size());
  ASSERT_TRUE(edited["controller"][key].is_number()) << path;
  edited["controller"][key] = edited["controller"][key].get<double>() * 1.01;
  std::ofstream(dir / "edited.json") << edited.dump();
  const syntune::testing::Outcome warned =
      run_cli("simulate " + (dir / "out/base_experiment.json").string() + " --gains " +
              (dir / "edited.json").string() + " --no-trace -q -o " + (dir / "c").string());
  EXPECT_EQ(warned.status, 0) << warned.output;
  EXPECT_NE(warned.output.find("warning: " + (dir / "edited.json").string() + ": " + path + " = "),
            std::string::npos)
      << warned.output;
  EXPECT_NE(warned.output.find("(parameters[0])"), std::string::npos) << warned.output;
  for (const char* sub : {"a", "b"}) {
    const json m = parse_json(read_text(dir / sub / "metrics.json"), "metrics.json");
    EXPECT_EQ(m["channels"], gains["nominal"]["channels"]) << sub;
  }
  // the nominal cost is what the tuner reported for the nominal training scenario
  const json m = parse_json(read_text(dir / "a/metrics.json"), "metrics.json");
  const double replayed =
      m["channels"][0]["rmse_e"].get<double>() + m["channels"][1]["rmse_e"].get<double>();
  EXPECT_EQ(replayed, tuned);
  fs::remove_all(dir);
}

TEST(TuningJob, ABudgetThatCannotPayForOneEvaluationIsRefusedBeforeAnyFileIsWritten) {
  const fs::path dir = fresh_dir("tiny_budget");
  json doc = {
      {"syntune_tuning", 1},
      {"experiment", std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/fintsc.json"},
      {"parameters", "default"},
      {"scenarios", {{{"name", "a"}}, {{"name", "b"}}, {{"name", "c"}}}},
      {"optimiser", {{"budget", 2}}}};
  const TuningSpec spec = load_tuning(doc, "t.json", "/");
  TuningJobOptions options;
  options.out_dir = dir / "out";
  try {
    (void)run_tuning_job(spec, options);
    ADD_FAILURE() << "a budget of 2 for 3 scenarios was run";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().source, "t.json");
    EXPECT_EQ(e.where().path, "optimiser.budget");
    EXPECT_NE(std::string(e.what()).find("one evaluation of the 3 training scenarios"),
              std::string::npos)
        << e.what();
  }
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}

// Gains tuned for one JSON plant do not replay on another: an expression plant is named by
// its equations and parameter names, and the gains file records them.
TEST(GainsFile, GainsOfOneExpressionPlantAreRefusedOnAnother) {
  const json duffing = read_json_file(std::string(SYNTUNE_SOURCE_DIR) +
                                      "/experiments/user_plants/duffing_afintsc.json");
  const Experiment ex = load_experiment(duffing, "duffing");
  const std::string identity = expression_plant_identity(ex.resolved["plant"]);
  ASSERT_EQ(identity.size(), 16u);
  EXPECT_TRUE(expression_plant_identity(
                  load_experiment(syntune::testing::default_document(), "arm").resolved["plant"])
                  .empty());  // a built-in plant is named by its type
  const json gains = {{"syntune_gains", 1},
                      {"plant_type", "expression"},
                      {"controller_type", ex.resolved["controller"]["type"]},
                      {"channels", 1},
                      {"controller", ex.resolved["controller"]},
                      {"plant_equations", identity}};
  // the same equations with other parameter values (a mismatch study): accepted
  json other_values = duffing;
  other_values["plant"]["parameters"]["beta"] = 1.5;
  EXPECT_NO_THROW((void)apply_gains(other_values, "values.json", gains, "gains.json"));
  // other equations: refused, naming the key
  json other_plant = duffing;
  other_plant["plant"]["channels"][0]["f"] = "-delta*x_d1 - alpha*x";
  try {
    (void)apply_gains(other_plant, "other.json", gains, "gains.json");
    ADD_FAILURE() << "gains of another expression plant were applied";
  } catch (const InputError& e) {
    EXPECT_EQ(e.where().path, "plant_equations");
    EXPECT_NE(std::string(e.what()).find("another expression plant"), std::string::npos);
  }
}

TEST(TuningJob, OneAndTwoThreadsGiveIdenticalResults) {
  const fs::path dir = fresh_dir("threads");
  TuningSpec spec = spec_of(short_job(90));
  TuningJobOptions options;
  options.plots = false;
  spec.optimiser.threads = 1;
  options.out_dir = dir / "one";
  const TuningJobResult one = run_tuning_job(spec, options);
  spec.optimiser.threads = 2;
  options.out_dir = dir / "two";
  const TuningJobResult two = run_tuning_job(spec, options);
  EXPECT_EQ(parameters_json(one.summary.parameters), parameters_json(two.summary.parameters));
  EXPECT_EQ(costs_json(one.summary.cost), costs_json(two.summary.cost));
  EXPECT_EQ(read_text(dir / "one/evaluations.csv"), read_text(dir / "two/evaluations.csv"));
  fs::remove_all(dir);
}

// The plots join the result set on 1 and on 2 threads (drawn beside the sensitivity runs
// there), in the same order; without gnuplot the job still completes and says why once.
TEST(TuningJob, PlotsJoinTheSetWhateverTheThreadCount) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  const fs::path dir = fresh_dir("plots");
  TuningSpec spec = spec_of(short_job(30));
  TuningJobOptions options;
  std::vector<std::string> first;
  for (const int threads : {1, 2}) {
    spec.optimiser.threads = threads;
    options.out_dir = dir / std::to_string(threads);
    const TuningJobResult r = run_tuning_job(spec, options);
    const fs::path out = options.out_dir;
    EXPECT_EQ(r.summary.plots,
              (std::vector<std::string>{
                  (out / "tracking_theta1.png").string(), (out / "tracking_theta2.png").string(),
                  (out / "control.png").string(), (out / "convergence.png").string()}));
    const std::vector<std::string> files =
        syntune::manifest_files(read_json_file(out / "summary.json"));
    for (const char* name : {"tuning.gnuplot", "tracking_theta1.png", "control.png",
                             "convergence.gnuplot", "convergence.png", "trace_tuned.csv"})
      EXPECT_NE(std::find(files.begin(), files.end(), name), files.end()) << name;
    EXPECT_TRUE(syntune::result_set_is_intact(out, "summary.json"));
    if (first.empty()) first = files;
    EXPECT_EQ(files, first);
  }
  // no gnuplot on the PATH: the job completes, its files are written, the reason said once
  const char* path = std::getenv("PATH");
  const std::string saved = path ? path : "";
  // a PNG of that name the folder held before (the user's, or another run's) is not
  // this run's: it stays, and stays out of the set
  fs::create_directories(dir / "empty");
  fs::create_directories(dir / "none");
  std::ofstream(dir / "none" / "tracking_theta1.png") << "the user's";
  ::setenv("PATH", (dir / "empty").c_str(), 1);
  options.out_dir = dir / "none";
  const TuningJobResult r = run_tuning_job(spec, options);
  ::setenv("PATH", saved.c_str(), 1);
  EXPECT_EQ(r.outcome, TuningOutcome::completed);
  ASSERT_EQ(r.summary.plots.size(), 1u);
  EXPECT_EQ(r.summary.plots[0].rfind("plots skipped: ", 0), 0u) << r.summary.plots[0];
  EXPECT_TRUE(fs::exists(dir / "none" / "gains.json"));
  EXPECT_TRUE(syntune::result_set_is_intact(dir / "none", "summary.json"));
  const std::vector<std::string> listed =
      syntune::manifest_files(read_json_file(dir / "none" / "summary.json"));
  EXPECT_NE(std::find(listed.begin(), listed.end(), "tuning.gnuplot"), listed.end());
  EXPECT_EQ(std::find(listed.begin(), listed.end(), "tracking_theta1.png"), listed.end());
  EXPECT_EQ(read_text(dir / "none" / "tracking_theta1.png"), "the user's");
  fs::remove_all(dir);
}

// The job's typed result is what its files say: a program (or `compare`) that goes on
// with the values never needs to read back summary.json, gains.json or convergence.csv.
TEST(TuningJob, TheTypedResultAgreesWithTheFilesItWrote) {
  const fs::path dir = fresh_dir("typed");
  json doc = short_job(60);
  doc["holdout"] = {{{"name", "heavy"}, {"mismatch", {{"m2", 1.3}}}}};
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir;
  const TuningSummary r = run_tuning_job(spec_of(doc), options).summary;
  const json summary = read_json_file(dir / "summary.json");
  const json gains = read_json_file(dir / "gains.json");
  EXPECT_EQ(r.cost.training, summary["cost"]["training"].get<double>());
  EXPECT_EQ(r.cost.start_training, summary["cost"]["start_training"].get<double>());
  EXPECT_EQ(r.cost.holdout, summary["cost"]["holdout"].get<double>());
  EXPECT_EQ(r.simulations, summary["simulations"].get<long>());
  EXPECT_EQ(r.evaluations, summary["evaluations"].get<long>());
  EXPECT_EQ(r.pruned, summary["pruned"].get<long>());
  EXPECT_EQ(stages_json(r.stages), summary["stages"]);
  const std::vector<double> tuned = r.tuned_values(), start = r.start_values();
  ASSERT_EQ(tuned.size(), gains["parameters"].size());
  for (std::size_t i = 0; i < tuned.size(); ++i) {
    EXPECT_EQ(tuned[i], gains["parameters"][i]["value"].get<double>());
    EXPECT_EQ(start[i], gains["parameters"][i]["start"].get<double>());
  }
  ASSERT_EQ(r.holdout_runs.size(), 1u);
  EXPECT_EQ(r.holdout_runs[0].cost, summary["scenarios"][1]["cost"].get<double>());
  EXPECT_EQ(r.holdout_runs[0].result.channels[0].rmse_e,
            summary["scenarios"][1]["metrics"][0]["rmse_e"].get<double>());
  // the printed summary is the brief report, and the full one extends it scenario by scenario
  EXPECT_EQ(r.full_report().rfind(r.brief_report(), 0), 0u);
  EXPECT_NE(r.full_report().find("held-out scenario heavy: cost"), std::string::npos)
      << r.full_report();
  // the searches' simulations and the start's evaluation (stage warm_start) make the total
  long spent = 0;
  for (const auto& [search, n] : r.search_simulations) spent += n;
  std::istringstream evaluations(read_text(dir / "evaluations.csv"));
  long start_rows = 0;
  for (std::string row; std::getline(evaluations, row);)
    start_rows += row.rfind("warm_start,", 0) == 0;
  EXPECT_EQ(spent + start_rows, r.simulations);  // one training scenario, never pruned
  // convergence.csv: one row per point, the same numbers (the labels hold no comma here)
  std::istringstream csv(read_text(dir / "convergence.csv"));
  std::string line;
  std::getline(csv, line);
  std::size_t k = 0;
  for (; std::getline(csv, line); ++k) {
    ASSERT_LT(k, r.convergence.size());
    const ConvergencePoint& p = r.convergence[k];
    std::ostringstream expected;
    expected << std::setprecision(17) << p.search << "," << p.label << "," << p.simulations << ","
             << p.best_cost;
    EXPECT_EQ(line, expected.str());
  }
  EXPECT_EQ(k, r.convergence.size());
  EXPECT_GT(k, 0u);
  fs::remove_all(dir);
}

namespace {

/// A job's options without plots into `out`, stopped through `stop` once `at` simulations
/// have run (both read at each progress report).
TuningJobOptions stopped_after(const fs::path& out, std::atomic<bool>& stop, const long& at) {
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = out;
  options.stop = &stop;
  options.progress_interval = 0.0;
  options.progress = [&stop, &at](const TuningProgress& p) {
    if (p.simulations >= at) stop = true;
  };
  return options;
}

/// The same job run to its end without a stop, into dir/full.
TuningJobResult run_uninterrupted(const TuningSpec& spec, const fs::path& dir) {
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir / "full";
  return run_tuning_job(spec, options);
}

}  // namespace

TEST(TuningJob, AnInterruptedAndResumedJobEndsWhereTheUninterruptedOneEnds) {
  const fs::path dir = fresh_dir("resume");
  const TuningSpec spec = spec_of(short_job(120));
  const TuningJobResult full = run_uninterrupted(spec, dir);

  std::atomic<bool> stop{false};
  const long stop_at = 50;
  TuningJobOptions options = stopped_after(dir / "cut", stop, stop_at);
  const TuningJobResult cut = run_tuning_job(spec, options);
  EXPECT_EQ(cut.outcome, TuningOutcome::interrupted);
  EXPECT_TRUE(fs::exists(dir / "cut/checkpoint.json"));
  EXPECT_TRUE(fs::exists(dir / "cut/gains.json"));  // the best so far

  stop = false;
  options.progress = nullptr;
  options.resume_dir = dir / "cut";
  const TuningJobResult resumed = run_tuning_job(spec, options);
  EXPECT_EQ(resumed.outcome, TuningOutcome::completed);
  EXPECT_GE(resumed.resumed_evaluations, 40);
  EXPECT_EQ(parameters_json(resumed.summary.parameters), parameters_json(full.summary.parameters));
  EXPECT_EQ(costs_json(resumed.summary.cost), costs_json(full.summary.cost));
  EXPECT_EQ(read_text(dir / "cut/evaluations.csv"), read_text(dir / "full/evaluations.csv"));
  fs::remove_all(dir);
}

// A resume interrupted before it has replayed its checkpoint keeps the entries it did not
// reach (they were dropped: a resume on fewer threads, stopped again, lost the work of the
// chains it had not run yet), and resuming from that checkpoint still ends where the
// uninterrupted job ends.
TEST(TuningJob, AResumeStoppedEarlyKeepsTheCheckpointEntriesItHasNotReached) {
  const fs::path dir = fresh_dir("resume_twice");
  const TuningSpec spec = spec_of(short_job(120));
  const TuningJobResult full = run_uninterrupted(spec, dir);

  std::atomic<bool> stop{false};
  long stop_at = 50;
  TuningJobOptions options = stopped_after(dir / "cut", stop, stop_at);
  ASSERT_EQ(run_tuning_job(spec, options).outcome, TuningOutcome::interrupted);
  const auto entries = [&](const fs::path& folder) {
    std::set<std::string> out;
    const nlohmann::json doc = nlohmann::json::parse(read_text(folder / "checkpoint.json"));
    for (const nlohmann::json& e : doc["evaluations"]) out.insert(e.dump());
    return out;
  };
  const std::set<std::string> first = entries(dir / "cut");
  ASSERT_GE(first.size(), 10u);

  // the resume stops at its first evaluation: the first checkpoint's entries all stay
  stop = false;
  stop_at = 1;
  options.resume_dir = dir / "cut";
  options.out_dir = dir / "cut2";
  ASSERT_EQ(run_tuning_job(spec, options).outcome, TuningOutcome::interrupted);
  const std::set<std::string> second = entries(dir / "cut2");
  EXPECT_LT(read_text(dir / "cut2/evaluations.csv").size(),
            read_text(dir / "cut/evaluations.csv").size());  // it did stop early
  for (const std::string& e : first) EXPECT_EQ(second.count(e), 1u) << e;

  stop = false;
  options.progress = nullptr;
  options.resume_dir = dir / "cut2";
  options.out_dir = dir / "end";
  const TuningJobResult resumed = run_tuning_job(spec, options);
  EXPECT_EQ(resumed.outcome, TuningOutcome::completed);
  EXPECT_GE(resumed.resumed_evaluations, static_cast<long>(first.size()) - 1);
  EXPECT_EQ(parameters_json(resumed.summary.parameters), parameters_json(full.summary.parameters));
  EXPECT_EQ(read_text(dir / "end/evaluations.csv"), read_text(dir / "full/evaluations.csv"));
  fs::remove_all(dir);
}

// Ctrl-C while the other chain's simulation runs: that simulation ends at once, and the
// evaluation it cut is no result. The interrupted job's checkpoint and evaluations.csv hold
// no failed evaluation (the uninterrupted job has none), and the resumed job ends where the
// uninterrupted one ends.
TEST(TuningJob, AnInterruptInsideASimulationLeavesNoCutEvaluation) {
  const fs::path dir = fresh_dir("cut_simulation");
  json doc = short_job(160);
  doc["experiment"]["scenario"]["horizon"] = 10.0;  // long enough to be cut while it runs
  doc["optimiser"]["threads"] = 2;
  const TuningSpec spec = spec_of(doc);
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir / "full";
  const TuningJobResult full = run_tuning_job(spec, options);
  ASSERT_EQ(full.summary.failed, 0);

  std::atomic<bool> stop{false};
  options.out_dir = dir / "cut";
  options.stop = &stop;
  options.progress_interval = 0.0;
  options.progress = [&](const TuningProgress& p) {
    if (p.simulations >= 60) stop = true;  // one chain's observer: the other chain runs on
  };
  const TuningJobResult cut = run_tuning_job(spec, options);
  EXPECT_EQ(cut.outcome, TuningOutcome::interrupted);
  EXPECT_EQ(cut.summary.failed, 0);
  EXPECT_EQ(read_text(dir / "cut/evaluations.csv").find(",failed,"), std::string::npos);

  stop = false;
  options.progress = nullptr;
  options.resume_dir = dir / "cut";
  const TuningJobResult resumed = run_tuning_job(spec, options);
  EXPECT_EQ(resumed.outcome, TuningOutcome::completed);
  EXPECT_EQ(parameters_json(resumed.summary.parameters), parameters_json(full.summary.parameters));
  EXPECT_EQ(costs_json(resumed.summary.cost), costs_json(full.summary.cost));
  EXPECT_EQ(read_text(dir / "cut/evaluations.csv"), read_text(dir / "full/evaluations.csv"));
  fs::remove_all(dir);
}

// A checkpoint is data from outside: a field out of its range, a status or a bound of the
// wrong kind, and a best cost edited to look better are refused, naming the file and the
// entry, before anything is resumed from it.
// The checkpoint's job holds the hash of the resolved problem. A warm start's gains file
// changed at the same path leaves the tuning document as it was, but not the problem: the
// hash differs, so a checkpoint of the first job is not resumed by the second. Loading the
// same files twice gives the same hash.
TEST(TuningJob, TheProblemHashFollowsWhatTheJobTunesNotTheFileText) {
  const fs::path dir = fresh_dir("problem_hash");
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir / "first";
  ASSERT_EQ(run_tuning_job(spec_of(short_job(10)), options).outcome, TuningOutcome::completed);
  json gains = read_json_file(dir / "first" / "gains.json");
  std::ofstream(dir / "warm.json") << gains.dump();
  json doc = short_job(10);
  doc["warm_start"] = "warm.json";
  const auto load = [&] { return load_tuning(doc, "test.json", dir); };
  const std::string first = tuning_problem_hash(load());
  EXPECT_EQ(first.size(), 16u);
  EXPECT_EQ(tuning_problem_hash(load()), first);
  gains["controller"]["c1"] = 7.25;  // another start, the tuning file unchanged
  std::ofstream(dir / "warm.json") << gains.dump();
  const TuningSpec changed = load();
  EXPECT_EQ(changed.document, doc);
  EXPECT_NE(tuning_problem_hash(changed), first);
  EXPECT_EQ(tuning_job_identity(changed)["problem_fnv1a64"], tuning_problem_hash(changed));
  fs::remove_all(dir);
}

TEST(TuningJob, ACheckpointThatLiesIsRefused) {
  const fs::path dir = fresh_dir("lying_checkpoint");
  const TuningSpec spec = spec_of(short_job(120));
  std::atomic<bool> stop{false};
  TuningJobOptions options;
  options.plots = false;
  options.out_dir = dir / "cut";
  options.stop = &stop;
  options.progress_interval = 0.0;
  options.progress = [&](const TuningProgress& p) {
    if (p.simulations >= 30) stop = true;
  };
  ASSERT_EQ(run_tuning_job(spec, options).outcome, TuningOutcome::interrupted);
  const json good = read_json_file(dir / "cut/checkpoint.json");
  ASSERT_GE(good["evaluations"].size(), 10u);
  stop = false;
  options.progress = nullptr;
  // the lowest exact cost: the entry a lie about the best would edit
  std::size_t best = 0;
  for (std::size_t k = 0; k < good["evaluations"].size(); ++k) {
    const json& e = good["evaluations"][k];
    if (e[3] != "pruned" && e[3] != "failed" && e[2] < good["evaluations"][best][2]) best = k;
  }
  const std::string at_best = "evaluations[" + std::to_string(best) + "]";
  struct Lie {
    std::string name, expected;
    std::function<void(json&)> edit;
  };
  const std::vector<Lie> lies = {
      {"simulations 3e9", "evaluations[1]: simulations = 3000000000",
       [](json& d) { d["evaluations"][1][4] = 3000000000LL; }},
      {"negative simulations", "evaluations[1]: simulations = -1000000",
       [](json& d) { d["evaluations"][1][4] = -1000000; }},
      {"cost -1e300", "evaluations[2]: cost = -1e+300",
       [](json& d) { d["evaluations"][2][2] = -1e300; }},
      {"prune bound a string", "evaluations[3]: prune_above = \"x\"",
       [](json& d) { d["evaluations"][3][1] = "x"; }},
      {"unknown status", "evaluations[4]: status = 'great'",
       [](json& d) { d["evaluations"][4][3] = "great"; }},
      {"z outside the box", "evaluations[5]: z[0] = 1000",
       [](json& d) { d["evaluations"][5][0][0] = 1000.0; }},
      {"a better best", at_best + " claims cost",
       [&](json& d) { d["evaluations"][best][2] = d["evaluations"][best][2].get<double>() / 2; }},
      {"a Pareto job's", "a Pareto job's checkpoint; this is a single-objective tuning job",
       [](json& d) {
         d.erase("syntune_checkpoint");
         d["syntune_pareto_checkpoint"] = 1;
       }},
      {"both kinds", "it carries both 'syntune_checkpoint' and 'syntune_pareto_checkpoint'",
       [](json& d) { d["syntune_pareto_checkpoint"] = 1; }},
      {"another format", "'syntune_checkpoint' is 2, expected 1",
       [](json& d) { d["syntune_checkpoint"] = 2; }},
      // another job's: the settings that differ are named, with both values
      {"another budget", "written by another job (budget: 999 in the checkpoint, 120 now)",
       [](json& d) { d["job"]["budget"] = 999; }},
      {"another tuning file",
       "written by another job (tuning.name: \"renamed\" in the checkpoint, \"short-arm\" now)",
       [](json& d) { d["job"]["tuning"]["name"] = "renamed"; }},
      // a parameter more now: the entry the checkpoint's job lacks, with its value
      {"a parameter more",
       "written by another job (tuning.parameters[+]: absent in the checkpoint, "
       "{\"max\":1,\"min\":0.0001",
       [](json& d) { d["job"]["tuning"]["parameters"].erase(2); }},
      // an entry's point again with a worse cost: the best claim holds, but a replay would
      // answer the point with whichever entry came first
      {"a point twice, two results",
       "gives the point of evaluations[" + std::to_string(best) + "] another result",
       [&](json& d) {
         json twice = d["evaluations"][best];
         twice[2] = twice[2].get<double>() * 2;
         d["evaluations"].push_back(twice);
       }},
      // the same point under a prune bound, "ok" (an exact result) at half the cost
      {"an exact twin under a bound",
       "gives the point of evaluations[" + std::to_string(best) + "] another result",
       [&](json& d) {
         json twin = d["evaluations"][best];
         twin[1] = twin[2].get<double>() * 10;
         twin[2] = twin[2].get<double>() / 2;
         d["evaluations"].push_back(twin);
       }},
  };
  for (const Lie& lie : lies) {
    SCOPED_TRACE(lie.name);
    json bad = good;
    lie.edit(bad);
    const fs::path folder = dir / "lie";
    fs::remove_all(folder);
    fs::create_directories(folder);
    std::ofstream(folder / "checkpoint.json") << bad.dump();
    options.resume_dir = folder;
    options.out_dir = dir / "cut";  // the stopped job's results, which a refusal leaves alone
    try {
      (void)run_tuning_job(spec, options);
      ADD_FAILURE() << "accepted";
    } catch (const InputError& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find((folder / "checkpoint.json").string()), std::string::npos) << what;
      EXPECT_NE(what.find(lie.expected), std::string::npos) << what;
    }
    EXPECT_TRUE(fs::exists(dir / "cut" / "summary.json"));
    EXPECT_TRUE(fs::exists(dir / "cut" / "gains.json"));
  }
  // refused into folders the job made (the parents too, however the path is written): none
  // left; into an empty one: the folder stays
  for (const fs::path& out :
       {dir / "new", dir / "new/deeper/x", dir / "new/.", dir / "new/", dir / "newx/../newy"}) {
    options.out_dir = out;
    EXPECT_THROW((void)run_tuning_job(spec, options), InputError);
    for (const char* made : {"new", "newx", "newy"}) EXPECT_FALSE(fs::exists(dir / made)) << out;
  }
  fs::create_directories(dir / "empty");
  options.out_dir = dir / "empty";
  EXPECT_THROW((void)run_tuning_job(spec, options), InputError);
  EXPECT_TRUE(fs::is_directory(dir / "empty"));
  // the checkpoint as written resumes
  options.out_dir = dir / "out";
  options.resume_dir = dir / "cut";
  EXPECT_EQ(run_tuning_job(spec, options).outcome, TuningOutcome::completed);
  fs::remove_all(dir);
}

// The ranges of code, docs and schema agree: cvar_alpha, global_share, race_share and
// population_share are in (0, 1] (cvar at 1 is the mean), the polish is a local algorithm
// or ceres_lm, and the command line's overrides are refused beyond the file's own ranges
// instead of being clamped or taken for "no limit".
TEST(TuningFiles, RangesAreTheSchemasAndTheCommandLineKeepsThem) {
  for (const char* key : {"cvar_alpha", "global_share", "race_share", "population_share"}) {
    SCOPED_TRACE(key);
    json doc = short_job(20);
    json& section = std::string(key) == "cvar_alpha" ? doc["cost"] : doc["optimiser"];
    if (std::string(key) == "cvar_alpha") section["aggregate"] = "cvar";
    section[key] = 0.0;
    EXPECT_THROW((void)spec_of(doc), InputError);
    section[key] = 1.0;
    EXPECT_NO_THROW((void)spec_of(doc));
  }
  // the polish is a local NLopt algorithm or ceres_lm: anything else is named at its key
  for (const char* polish : {"GN_DIRECT_L", "LN_NOPE", "ceres"}) {
    json bad = short_job(20);
    bad["optimiser"]["polish"] = polish;
    try {
      (void)spec_of(bad);
      ADD_FAILURE() << polish << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("optimiser.polish"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("ceres_lm"), std::string::npos) << e.what();
    }
  }
  for (const char* polish : {"LN_SBPLX", "ceres_lm"}) {
    json good = short_job(20);
    good["optimiser"]["polish"] = polish;
    EXPECT_EQ(spec_of(good).optimiser.portfolio.polish_algorithm, polish);
  }
  json doc = short_job(20);
  doc["cost"] = {{"aggregate", "cvar"}, {"cvar_alpha", 1.0}};
  const TuningSpec spec = spec_of(doc);
  const std::vector<double> costs{0.3, 0.1, 0.2}, weights{1.0, 2.0, 1.0};
  EXPECT_DOUBLE_EQ(spec.cost.aggregate(costs, weights), (0.3 + 0.2 + 0.2) / 4.0);

  const fs::path dir = fresh_dir("cli_ranges");
  for (const std::string& bad :
       {std::string("--time inf"), std::string("--time 1e300"),
        std::string("--budget 1000000000000"), std::string("--seed 99999999999999999999")}) {
    const syntune::testing::Outcome r =
        run_cli("tune --default --no-plot " + bad + " -o " + (dir / "out").string());
    EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
    EXPECT_NE(r.output.find(bad.substr(0, bad.find(' '))), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out" / "summary.json")) << bad;
  }
  fs::remove_all(dir);
}

// A job that meets its own time limit is not a Ctrl-C: it says so and exits with 5; its
// best gains so far are written, marked as stopped early, and its checkpoint is kept.
TEST(TuningJob, ATimeLimitEndsWithItsOwnExitCode) {
  const fs::path dir = fresh_dir("time_limit");
  const syntune::testing::Outcome r =
      run_cli("tune --default --no-plot --budget 100000 --time 0.3 -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 5) << r.output;
  EXPECT_NE(r.output.find("stopped at optimiser.time_limit"), std::string::npos) << r.output;
  const json summary = parse_json(read_text(dir / "out/summary.json"), "summary.json");
  EXPECT_EQ(summary["outcome"], "time limit");
  const json gains = parse_json(read_text(dir / "out/gains.json"), "gains.json");
  EXPECT_EQ(gains["interrupted"], true);
  EXPECT_TRUE(fs::exists(dir / "out/checkpoint.json"));
  // the command it says to continue with is the same job (its --budget, its --seed): run as
  // printed, with another short limit, it resumes (exit 5 again), not refused (exit 2)
  const std::string said = "Continue with: syntune ";
  const std::size_t at = r.output.find(said);
  ASSERT_NE(at, std::string::npos) << r.output;
  std::string command = r.output.substr(at + said.size());
  command = command.substr(0, command.find(" (with a longer --time)"));
  EXPECT_NE(command.find("--budget 100000"), std::string::npos) << command;
  const syntune::testing::Outcome again = run_cli(command + " --no-plot --time 0.3");
  EXPECT_EQ(again.status, 5) << command << ": " << again.output;
  EXPECT_GT(
      parse_json(read_text(dir / "out/summary.json"), "summary.json")["replayed_from_checkpoint"]
          .get<long>(),
      0);
  fs::remove_all(dir);
}

TEST(TuningFiles, BadFilesGiveClearErrorsNamingTheKey) {
  struct Case {
    std::string what, needle;
    std::function<void(json&)> edit;
  };
  const std::vector<Case> cases = {
      {"unknown path", "nearest valid paths",
       [](json& d) { d["parameters"][0]["path"] = "controller.c11"; }},
      {"not a controller path", "only controller values",
       [](json& d) { d["parameters"][0]["path"] = "plant.parameters.m2"; }},
      {"malformed path", "parameters[0].path",
       [](json& d) { d["parameters"][0]["path"] = "controller..c1"; }},
      {"min above max", "must be below max", [](json& d) { d["parameters"][0]["min"] = 60; }},
      {"log over non-positive", "needs min > 0",
       [](json& d) { d["parameters"][0]["scale"] = "log"; }},
      {"start outside", "start", [](json& d) { d["parameters"][1]["start"] = 500; }},
      {"index beyond the channels", "beyond the 2 channel",
       [](json& d) { d["parameters"][0]["path"] = "controller.c1[5]"; }},
      {"a gain and one of its entries", "overlaps parameters[0] ('controller.c1')",
       [](json& d) {
         d["parameters"] = {{{"path", "controller.c1"}, {"min", 0}, {"max", 50}},
                            {{"path", "controller.c1[0]"}, {"min", 0}, {"max", 50}}};
       }},
      {"bound the loader refuses", "loader refuses",
       [](json& d) {
         d["parameters"][0] = {{"path", "controller.alpha1"}, {"min", 1.01}, {"max", 2.5}};
       }},
      {"wrong version", "syntune_tuning", [](json& d) { d["syntune_tuning"] = 2; }},
      {"huge version", "syntune_tuning", [](json& d) { d["syntune_tuning"] = 1e30; }},
      {"unknown key", "unknown key 'budgett'", [](json& d) { d["budgett"] = 1; }},
      {"unknown algorithm", "GN_DIRECT_L",
       [](json& d) { d["optimiser"]["global"] = {"GN_MAGIC"}; }},
      {"all-zero cost", "nothing to minimise",
       [](json& d) {
         d["cost"] = {{"channels", {{"rmse_e", 0}}}};
       }},
      {"bad scenario patch", "scenario",
       [](json& d) {
         d["scenarios"] = {{{"horizon", -1}}};
       }},
      // a bad value the experiment patch sets is the tuning file's, at the patch's key (it
      // was named at the base file, which holds a good value)
      {"bad experiment patch", "test.json: experiment_patch.scenario.Ts = -0.001",
       [](json& d) { d["experiment_patch"]["scenario"]["Ts"] = -0.001; }},
      // a check of two fields that fails on the base's value because of the patch's: named
      // at the base, with what the patch sets beside it
      {"a patch that makes a base value wrong",
       "must not exceed the horizon 0.0001 (the base experiment of test.json; its "
       "experiment_patch sets scenario.horizon)",
       [](json& d) { d["experiment_patch"]["scenario"]["horizon"] = 0.0001; }},
      {"duplicate parameter", "already parameters[0]",
       [](json& d) { d["parameters"][1]["path"] = "controller.c1"; }},
      {"budget not an integer", "budget", [](json& d) { d["optimiser"]["budget"] = 10.5; }},
      {"a negative weight, named as written", "cost.channels.rmse_e = -1",
       [](json& d) {
         d["cost"] = {{"channels", {{"rmse_e", -1}}}};
       }},
      {"a channel's negative weight", "cost.channels[1].rmse_e = -1",
       [](json& d) {
         d["cost"] = {{"channels", {{{"rmse_e", 1}}, {{"rmse_e", -1}}}}};
       }},
  };
  const fs::path dir = fresh_dir("bad");
  for (const Case& c : cases) {
    json doc = short_job(10);
    c.edit(doc);
    try {
      (void)spec_of(doc);
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(c.needle), std::string::npos)
          << c.what << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find("test.json"), std::string::npos) << e.what();
    }
    // through the CLI: exit 2, nothing written
    std::ofstream(dir / "bad.json") << doc.dump();
    EXPECT_EQ(
        run_cli("tune " + (dir / "bad.json").string() + " -o " + (dir / "out").string()).status, 2)
        << c.what;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.what;
  }
  fs::remove_all(dir);
}

TEST(GainsFiles, ForeignOrUnknownGainsAreRefused) {
  const fs::path dir = fresh_dir("gains");
  ASSERT_EQ(run_cli("tune --default --budget 20 --no-plot -o " + (dir / "out").string()).status, 0);
  const json gains = parse_json(read_text(dir / "out/gains.json"), "gains.json");
  const auto refused = [&](const json& g, const std::string& base, const std::string& needle) {
    std::ofstream(dir / "g.json") << g.dump();
    EXPECT_EQ(run_cli("simulate " + base + " --gains " + (dir / "g.json").string() + " -o " +
                      (dir / "sim").string())
                  .status,
              2)
        << needle;
    EXPECT_FALSE(fs::exists(dir / "sim"));
    try {
      (void)apply_gains(parse_json(read_text(base), "base"), "base.json", g, "g.json");
      ADD_FAILURE() << needle << ": accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  const std::string arm = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/fintsc.json";
  const std::string hyd = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/hydraulic/afintsc.json";
  const std::string ntsmc = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/ntsmc.json";
  refused(gains, hyd, "plant_type");
  refused(gains, ntsmc, "controller_type");
  json v2 = gains;
  v2["syntune_gains"] = 2;
  refused(v2, arm, "gains format 1");
  json none = gains;
  none.erase("syntune_gains");
  refused(none, arm, "not a gains file");
  json no_controller = gains;
  no_controller.erase("controller");
  refused(no_controller, arm, "controller");
  // the right base is accepted (the job's own base: the arm with its torque limits)
  EXPECT_EQ(
      run_cli("simulate " + (dir / "out/base_experiment.json").string() + " --gains " +
              (dir / "out/gains.json").string() + " --no-trace -q -o " + (dir / "ok").string())
          .status,
      0);
  fs::remove_all(dir);
}

TEST(Resolve, TheResolvedDocumentGivesTheSameRunAndIsAFixedPoint) {
  for (const char* file : {"robot2dof/afintsc.json", "hydraulic/afintsc.json",
                           "user_plants/duffing_afintsc.json", "robot2dof/ntsmc.json"}) {
    const std::string path = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/" + file;
    json doc = read_json_file(path);
    doc["scenario"]["horizon"] = 0.5;
    const Experiment a = load_experiment(doc, file);
    const Experiment b = load_experiment(a.resolved, file);
    EXPECT_EQ(a.resolved, b.resolved) << file;
    const SimulationResult ra = syntune::testing::run(a, false),
                           rb = syntune::testing::run(b, false);
    ASSERT_EQ(ra.channels.size(), rb.channels.size());
    for (std::size_t j = 0; j < ra.channels.size(); ++j) {
      EXPECT_EQ(ra.channels[j].rmse_e, rb.channels[j].rmse_e) << file;
      EXPECT_EQ(ra.channels[j].effort, rb.channels[j].effort) << file;
    }
  }
}

TEST(Regression, FewerConsequentsThanTable1WithoutRulesIsAnInputError) {
  // found by the schema work: this used to index past the consequents (SIGSEGV)
  json doc = syntune::testing::default_document();
  doc["controller"]["mu"] = {
      {"type", "it2"},
      {"consequents",
       {{{"name", "M"}, {"interval", {0.45, 0.55}}}, {{"name", "B"}, {"interval", {0.85, 0.95}}}}}};
  try {
    (void)load_experiment(doc, "few.json");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("give 'rules'"), std::string::npos) << e.what();
  }
}

TEST(Stress, RandomCandidatesThroughTheEvaluatorOfEveryShippedTuningFile) {
  // the whole box, corners included: every evaluation is finite, within (0, failed cost]
  // (2P, or 3P with hard requirements), with a status, and never throws; the residual
  // form is finite too
  int files = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(std::string(SYNTUNE_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() != ".json") continue;
    json doc = read_json_file(entry.path());
    if (!doc.contains("syntune_tuning")) continue;
    ++files;
    doc["experiment_patch"]["scenario"]["horizon"] = 0.3;  // short runs
    const TuningSpec spec =
        load_tuning(doc, entry.path().filename().string(), entry.path().parent_path());
    const ExperimentObjective objective(spec, spec.scenarios);
    const Box& box = objective.box();
    std::uint64_t state = 12345;
    const auto uniform = [&] {  // SplitMix64, mapped to [0, 1]
      std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
      z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
      z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
      return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
    };
    std::vector<double> r(objective.residual_count());
    for (int k = 0; k < 24; ++k) {
      std::vector<double> z(box.size());
      for (std::size_t i = 0; i < z.size(); ++i) {
        const double u = k < 2 ? double(k) : uniform();  // k = 0, 1: the two corners
        z[i] = box.lower[i] + u * (box.upper[i] - box.lower[i]);
      }
      const Evaluation e = objective.evaluate(z, k % 3 == 0 ? 0.05 : INFINITY);
      EXPECT_TRUE(std::isfinite(e.cost)) << entry.path() << " " << k;
      EXPECT_GE(e.cost, 0.0);
      EXPECT_LE(e.cost, spec.cost.failed_cost());
      const Evaluation er = objective.residuals(z, r);
      EXPECT_TRUE(std::isfinite(er.cost));
      for (double v : r) ASSERT_TRUE(std::isfinite(v)) << entry.path() << " " << k;
    }
  }
  EXPECT_GE(files, 6);
}
