// Requirements (requirement.hpp) and the feasibility-first cost (cost.hpp): the ranking
// against its definition, pruning with hard requirements against the unpruned cost, a
// constrained job against the unconstrained one, an impossible requirement, and bad
// requirement entries.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "syntune/core/errors.hpp"
#include "syntune/tuner/cost.hpp"
#include "syntune/tuner/cost_scaling.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/sensitivity.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace syntune;
using namespace syntune::optimisers;
using namespace syntune::tuner;

namespace {

json short_job(long budget) {
  return syntune::testing::short_arm_job(budget);
}

TuningSpec spec_of(const json& doc) {
  return load_tuning(doc, "test.json", fs::temp_directory_path());
}

TuningSummary run_job(const TuningSpec& spec, const std::string& name) {
  const fs::path dir = syntune::testing::fresh_dir("requirements", name);
  TuningJobOptions options;
  options.out_dir = dir;
  options.plots = false;
  TuningSummary s = run_tuning_job(spec, options).summary;
  fs::remove_all(dir);
  return s;
}

SimulationResult run_with(double value) {
  SimulationResult r;
  r.channels.resize(1);
  r.channels[0].max_abs_u = value;
  r.channels[0].rmse_e = 0.1;
  r.end_time = 1.0;
  return r;
}

}  // namespace

TEST(Requirement, ViolationAndMarginFollowTheirDefinition) {
  Requirement q;
  q.metric = RequirementMetric::max_abs_u;
  q.limit = 10.0;
  q.scale = 10.0;
  const SimulationResult r = run_with(15.0);
  EXPECT_EQ(q.value(r, 1.0), 15.0);
  EXPECT_EQ(q.margin(15.0), -5.0);
  EXPECT_EQ(q.violation(15.0), 0.5);
  EXPECT_EQ(q.violation(9.0), 0.0);
  q.upper = false;  // at least 10
  EXPECT_EQ(q.margin(15.0), 5.0);
  EXPECT_EQ(q.violation(4.0), 0.6);
  // an unset settling time counts as the horizon, and violates even a limit beyond it;
  // a channel that does not exist is NaN
  Requirement s;
  s.metric = RequirementMetric::settling_time;
  s.limit = 10.0;
  s.scale = 10.0;
  EXPECT_EQ(s.value(r, 7.0), 7.0);
  EXPECT_FALSE(s.defined(r));
  EXPECT_EQ(s.violation_on(r, 7.0), 1.0);  // 0 beyond the limit, plus one scale
  EXPECT_EQ(s.margin_on(r, 7.0), -10.0);
  s.limit = 5.0;
  EXPECT_EQ(s.violation_on(r, 7.0), 1.2);  // (7 − 5)/10 + 1
  SimulationResult settled = r;
  settled.channels[0].settling_time = 3.0;
  EXPECT_EQ(s.violation_on(settled, 7.0), 0.0);
  EXPECT_EQ(s.margin_on(settled, 7.0), 2.0);
  s.channel = 3;
  EXPECT_TRUE(std::isnan(s.value(r, 7.0)));
}

TEST(FeasibilityFirst, EveryFeasibleCandidateBeatsEveryInfeasibleOne) {
  CostSpec c;
  c.channels = {ChannelCostWeights{1.0}};
  Requirement q;
  q.metric = RequirementMetric::max_abs_u;
  q.limit = 10.0;
  q.scale = 10.0;
  c.requirements = {q};
  const double P = c.divergence_penalty;
  const std::vector<double> w = {1.0, 3.0};
  using O = CostSpec::ScenarioOutcome;
  // feasible: the aggregate itself, however large (capped at P)
  const std::vector<O> feasible = {{P, 0.0, false}, {P, 0.0, false}};
  EXPECT_EQ(c.candidate_cost(feasible, w), P);
  // infeasible by a hair, with a tiny tracking cost: above every feasible candidate
  const std::vector<O> hair = {{1e-9, 1e-12, false}, {1e-9, 0.0, false}};
  EXPECT_GT(c.candidate_cost(hair, w), P);
  // ranked by the weighted violation V = Σ (w_s/W)·δ_s: P·(1 + V/(1 + V))
  const std::vector<O> more = {{0.0, 0.0, false}, {0.0, 2.0, false}};
  const double V = 0.75 * 2.0;
  EXPECT_DOUBLE_EQ(c.candidate_cost(more, w), P * (1.0 + V / (1.0 + V)));
  EXPECT_GT(c.candidate_cost(more, w), c.candidate_cost(hair, w));
  // a diverged scenario: above every completed candidate, less so the longer it survived
  const std::vector<O> late = {{P * 1.1, 0.0, true}, {0.0, 0.0, false}};  // t/T = 0.9
  const std::vector<O> early = {{P * 1.9, 0.0, true}, {0.0, 0.0, false}};
  const std::vector<O> huge = {{0.0, 1e300, false}, {0.0, 0.0, false}};
  EXPECT_GE(c.candidate_cost(late, w), c.candidate_cost(huge, w));
  EXPECT_GT(c.candidate_cost(early, w), c.candidate_cost(late, w));
  EXPECT_LT(c.candidate_cost(early, w), c.failed_cost());
  EXPECT_EQ(c.failed_cost(), 3 * P);
  // without a hard requirement: the plain aggregate, and a failure costs 2P
  c.requirements[0].hard = false;
  EXPECT_DOUBLE_EQ(c.candidate_cost(more, w), 0.0);
  EXPECT_EQ(c.failed_cost(), 2 * P);
}

TEST(FeasibilityFirst, AScenarioThatFailedFailsTheCandidate) {
  CostSpec c;
  c.channels = {ChannelCostWeights{1.0}};
  SimulationResult nan_run = run_with(1.0);
  nan_run.channels[0].rmse_e = NAN;
  const std::vector<double> w = {1.0, 1.0};
  for (bool hard : {false, true}) {
    c.requirements.clear();
    if (hard) {
      Requirement q;
      q.metric = RequirementMetric::max_abs_u;
      q.limit = 10.0;
      c.requirements = {q};
    }
    const CostSpec::ScenarioOutcome failed = c.outcome(nan_run, 1.0);
    EXPECT_TRUE(failed.failed);
    const std::vector<CostSpec::ScenarioOutcome> both = {failed, c.outcome(run_with(1.0), 1.0)};
    EXPECT_EQ(c.candidate_cost(both, w), c.failed_cost()) << hard;
    EXPECT_FALSE(both[1].failed);
  }
}

TEST(FeasibilityFirst, ASoftRequirementAddsItsWeightedViolationToTheScenarioCost) {
  CostSpec c;
  c.channels = {ChannelCostWeights{1.0}};
  Requirement q;
  q.metric = RequirementMetric::max_abs_u;
  q.limit = 10.0;
  q.scale = 10.0;
  q.hard = false;
  q.weight = 4.0;
  c.requirements = {q};
  EXPECT_DOUBLE_EQ(c.scenario_cost(run_with(15.0), 1.0), 0.1 + 4.0 * 0.5);
  EXPECT_DOUBLE_EQ(c.scenario_cost(run_with(5.0), 1.0), 0.1);
}

TEST(FeasibilityFirst, PrunedCostsStayLowerBoundsWithHardRequirements) {
  json doc = short_job(10);
  doc["requirements"] = {{{"metric", "total_variation"}, {"channel", 1}, {"max", 300}}};
  const TuningSpec spec = spec_of(doc);
  const ExperimentObjective objective(spec, spec.scenarios);
  int infeasible = 0, feasible = 0;
  for (double c1 : {2.0, 11.0, 40.0}) {
    for (double mu : {-3.0, -1.0}) {
      const std::vector<double> z = {c1, 10.1, mu};
      const Evaluation full = objective.evaluate(z, INFINITY);
      ASSERT_NE(full.status, EvaluationStatus::pruned);
      (full.cost > spec.cost.divergence_penalty ? infeasible : feasible) += 1;
      for (double bound : {0.5 * full.cost, 0.9 * full.cost, 1.1 * full.cost, 0.01}) {
        const Evaluation p = objective.evaluate(z, bound);
        if (p.status == EvaluationStatus::pruned) {
          EXPECT_LE(p.cost, full.cost) << c1 << " " << mu << " " << bound;
          EXPECT_GE(p.cost, bound);
        } else {
          EXPECT_EQ(p.cost, full.cost);
        }
      }
    }
  }
  // the grid holds both kinds, so both branches of the ranking were met
  EXPECT_GT(infeasible, 0);
  EXPECT_GT(feasible, 0);
}

// Tracking costs effort: the unconstrained optimum of the short arm job spends more
// effort on u1 (∫u² dt) than the start. A hard limit between the two must give a feasible
// point with margins ≥ 0 on every training scenario, whose effort is within the limit,
// while the unconstrained result violates it.
TEST(RequirementsJob, AHardLimitTheUnconstrainedOptimumViolatesIsMet) {
  const json free_doc = short_job(60);
  const TuningSummary free = run_job(spec_of(free_doc), "free");
  const double start = free.start_training_runs.at(0).result.channels.at(0).effort;
  const double unconstrained = free.training_runs.at(0).result.channels.at(0).effort;
  ASSERT_LT(start, unconstrained) << "the test needs an unconstrained optimum of more effort";
  const double limit = 0.5 * (start + unconstrained);

  json doc = free_doc;
  doc["requirements"] = {{{"metric", "effort"}, {"channel", 1}, {"max", limit}}};
  const TuningSpec spec = spec_of(doc);
  const TuningSummary s = run_job(spec, "hard");
  EXPECT_TRUE(s.feasible());
  EXPECT_TRUE(s.start_feasible());
  ASSERT_EQ(s.requirement_checks.size(), 1u);
  const RequirementCheck& c = s.requirement_checks[0];
  EXPECT_GE(c.margin, 0.0);
  EXPECT_TRUE(c.met);
  EXPECT_LE(c.tuned, limit);
  EXPECT_EQ(c.tuned, s.training_runs.at(0).result.channels.at(0).effort);
  EXPECT_EQ(c.start, start);
  EXPECT_LE(s.cost.training, s.cost.start_training);         // the start is feasible
  EXPECT_LE(s.cost.training, spec.cost.divergence_penalty);  // feasible: a cost, not a rank
  for (const std::string& w : s.warnings) EXPECT_EQ(w.find("no feasible point"), std::string::npos);
}

TEST(RequirementsJob, AnImpossibleRequirementIsReportedWithTheLeastViolatingPoint) {
  json doc = short_job(30);
  // the arm cannot hold its links against gravity with a micro-newton-metre of torque
  doc["requirements"] = {{{"metric", "max_abs_u"}, {"channel", 1}, {"max", 1e-6}}};
  const TuningSpec spec = spec_of(doc);
  const TuningSummary s = run_job(spec, "impossible");
  EXPECT_FALSE(s.feasible());
  EXPECT_FALSE(s.start_feasible());
  bool warned = false;
  for (const std::string& w : s.warnings)
    warned |= w.find("no feasible point") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_GT(s.cost.training, spec.cost.divergence_penalty);  // ranked after every feasible one
  // the least violating: no worse than the start on the requirement's own figure
  const RequirementCheck& c = s.requirement_checks.at(0);
  EXPECT_LT(c.margin, 0.0);
  EXPECT_FALSE(c.met);
  EXPECT_LE(c.tuned, c.start);
  EXPECT_NE(s.brief_report().find("NOT MET"), std::string::npos);
}

TEST(RequirementsFile, BadEntriesNameTheKeyAndTheAllowedValues) {
  const auto error_of = [](const json& requirements) {
    json doc = short_job(10);
    doc["requirements"] = requirements;
    try {
      (void)spec_of(doc);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(error_of({{{"metric", "overshot"}, {"max", 1}}}).find("requirements[0].metric"),
            std::string::npos);
  EXPECT_NE(error_of({{{"metric", "rmse_e"}}}).find("exactly one of"), std::string::npos);
  EXPECT_NE(error_of({{{"metric", "rmse_e"}, {"max", 1}, {"min", 0}}}).find("exactly one of"),
            std::string::npos);
  EXPECT_NE(error_of({{{"metric", "rmse_e"}, {"max", 1}, {"channel", 3}}}).find("channel"),
            std::string::npos);
  EXPECT_NE(error_of({{{"metric", "rmse_e"}, {"max", 1}, {"weight", 2}}}).find("weight"),
            std::string::npos);
  EXPECT_NE(error_of({{{"metric", "rmse_e"}, {"max", 1}, {"kind", "soft"}, {"weight", 0}}})
                .find("weight"),
            std::string::npos);
  EXPECT_NE(error_of({{{"metric", "rmse_e"}, {"max", 1}, {"scale", -1}}}).find("scale"),
            std::string::npos);
  EXPECT_NE(error_of({{{"metric", "rmse_e"}, {"max", 1}, {"typo", 1}}}).find("typo"),
            std::string::npos);
  // the arm's reference is a sine: overshoot has no meaning there, and the loader (so
  // `validate` too) says so, naming the requirement and the scenario
  json doc = short_job(10);
  doc["requirements"] = {{{"metric", "overshoot_percent"}, {"max", 5}}};
  const std::string sine = error_of(doc["requirements"]);
  EXPECT_NE(sine.find("requirements[0].metric"), std::string::npos) << sine;
  EXPECT_NE(sine.find("step-like"), std::string::npos) << sine;
  EXPECT_NE(sine.find("'nominal'"), std::string::npos) << sine;
  // a scale so small that violations overflow is refused
  EXPECT_NE(error_of({{{"metric", "rmse_e"}, {"max", 1}, {"scale", 1e-310}}}).find("scale"),
            std::string::npos);
}

// A checkpoint or an MPI rank is bound to its problem by the hash: requirements change what
// the objective computes, so they change it (and a Monte-Carlo seed changes the scenarios).
TEST(RequirementsFile, RequirementsAndDrawsArePartOfTheProblemHash) {
  json doc = short_job(10);
  const std::string plain = tuning_problem_hash(spec_of(doc));
  doc["requirements"] = {{{"metric", "effort"}, {"max", 100}}};
  const std::string with = tuning_problem_hash(spec_of(doc));
  EXPECT_NE(plain, with);
  doc["requirements"][0]["max"] = 101;
  EXPECT_NE(tuning_problem_hash(spec_of(doc)), with);
  json mc = short_job(10);
  mc["scenarios"] = {
      {{"name", "k"},
       {"monte_carlo",
        {{"count", 2}, {"seed", 1}, {"draws", {{"mismatch.m2", {{"uniform", {0.9, 1.1}}}}}}}}}};
  const std::string one = tuning_problem_hash(spec_of(mc));
  mc["scenarios"][0]["monte_carlo"]["seed"] = 2;
  EXPECT_NE(tuning_problem_hash(spec_of(mc)), one);
}

// The drifted points are the tuned values moved by ±5 % one at a time (±5 % of the range
// for a value of 0), clamped to the range; each is priced by the objective's own full
// report, bit for bit; a drift that breaks a hard requirement the tuned point meets warns.
TEST(Sensitivity, DriftsAreTheStatedPointsPricedByTheObjective) {
  json doc = short_job(10);
  doc["requirements"] = {{{"metric", "effort"}, {"max", 1e9}}};
  const TuningSpec spec = spec_of(doc);
  const ExperimentObjective objective(spec, spec.scenarios);
  const std::vector<double> tuned = {0.0, 99.0, 0.01}, min = {0, 0.1, 1e-4}, max = {50, 100, 1};
  const Sensitivity s = sensitivity_at(objective, spec.cost.requirements, tuned, min, max);
  ASSERT_EQ(s.drifts.size(), 6u);
  const double expected[6] = {0.0, 2.5, 94.05, 100.0, 0.0095, 0.0105};  // c1 = 0: ±5 % of 50
  for (std::size_t k = 0; k < 6; ++k) {
    const ParameterDrift& d = s.drifts[k];
    EXPECT_EQ(d.parameter, k / 2);
    EXPECT_DOUBLE_EQ(d.value, expected[k]) << k;
    std::vector<double> values = tuned;
    values[d.parameter] = d.value;
    double cost = 0.0;
    (void)objective.report(values, &cost);
    EXPECT_EQ(d.cost, cost) << k;
  }
  EXPECT_TRUE(s.drifts[0].clamped);  // c1 = 0 − 2.5 stops at 0
  EXPECT_TRUE(s.drifts[3].clamped);  // c2 = 99·1.05 stops at 100
  EXPECT_FALSE(s.drifts[2].clamped);
  EXPECT_EQ(s.simulations, 7);  // the tuned point and six drifts, one scenario each

  // a summary whose +5 % drift of the first value loses a margin the tuned point has
  TuningSummary summary;
  summary.parameters = {{"controller.c1", 1.0, 1.0, 0.0, 2.0, ParameterScale::linear}};
  summary.requirements = spec.cost.requirements;
  Sensitivity broken;
  broken.worst_margins = {0.5};
  broken.drifts = {ParameterDrift{0, -0.05, 0.95, false, 1.0, {0.4}},
                   ParameterDrift{0, 0.05, 1.05, false, 1.0, {-0.1}}};
  summary.sensitivity = broken;
  int breaks = 0;
  for (const std::string& w : result_warnings(summary, 1))
    breaks += w.find("+5 % drift") != std::string::npos && w.find("breaks") != std::string::npos;
  EXPECT_EQ(breaks, 1);
}

// "normalise": "start" divides each weight by its term's start value: the start then
// costs Σ weights (here 1 + 1 + 0.5), and each scale is the term the plain job reports
// at the start.
TEST(CostScaling, TheStartCostsTheSumOfTheWeights) {
  json doc = short_job(10);
  doc["cost"] = {{"channels", {{"rmse_e", 1}}}, {"effort", 0.5}, {"normalise", "start"}};
  TuningSpec spec = spec_of(doc);
  const std::vector<CostScale> scales = normalise_cost_at_start(spec);
  ASSERT_EQ(scales.size(), 3u);
  const ExperimentObjective objective(spec, spec.scenarios);
  double start_cost = 0.0;
  const std::vector<ScenarioRun> runs = objective.report(spec.space.start_values(), &start_cost);
  EXPECT_NEAR(start_cost, 2.5, 1e-12);
  const SimulationResult& r = runs.at(0).result;
  EXPECT_EQ(scales[0].first, "rmse_e[1]");
  EXPECT_DOUBLE_EQ(scales[0].second, r.channels[0].rmse_e);
  EXPECT_DOUBLE_EQ(scales[1].second, r.channels[1].rmse_e);
  EXPECT_EQ(scales[2].first, "effort");
  EXPECT_DOUBLE_EQ(scales[2].second, r.channels[0].effort + r.channels[1].effort);
  // a start that diverges cannot scale anything: without torque limits, mu = 1 diverges on
  // the arm (test_tuner's penalised candidate)
  json bad = doc;
  bad["experiment"]["plant"].erase("limits");
  bad["parameters"][2]["start"] = 1.0;
  TuningSpec diverging = spec_of(bad);
  try {
    (void)normalise_cost_at_start(diverging);
    ADD_FAILURE() << "a diverging start scaled the cost";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("cost.normalise"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("diverges"), std::string::npos) << e.what();
  }
}
