// Monte-Carlo scenario sets (monte_carlo.hpp): the draws against their distributions'
// moments, reproducibility (same seed, same bits; other seed, other draws; draw k the same
// for every count; the same job on 1 and 2 threads), the expansion into named scenarios
// of weight w/count, and bad specifications.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>

#include "syntune/core/errors.hpp"
#include "syntune/tuner/monte_carlo.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace syntune;
using namespace syntune::tuner;

namespace {

MonteCarloSpec spec_of(const json& mc) {
  JsonObject o(mc, "test.json", "monte_carlo");
  return load_monte_carlo(o);
}

std::vector<double> values_at(const std::vector<json>& patches, const json::json_pointer& p) {
  std::vector<double> v;
  for (const json& patch : patches) v.push_back(patch.at(p).get<double>());
  return v;
}

double mean(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s / static_cast<double>(v.size());
}

double sd(const std::vector<double>& v) {
  const double m = mean(v);
  double s = 0;
  for (double x : v) s += (x - m) * (x - m);
  return std::sqrt(s / static_cast<double>(v.size() - 1));
}

json arm_job(long budget, const json& scenarios) {
  json base = syntune::testing::default_document();
  base["scenario"]["horizon"] = 1.0;
  base["plant"]["limits"] = {{"input_min", -50}, {"input_max", 50}};
  return {{"syntune_tuning", 1},
          {"name", "mc-arm"},
          {"experiment", base},
          {"parameters",
           {{{"path", "controller.c1"}, {"min", 0}, {"max", 50}},
            {{"path", "controller.c2"}, {"min", 0.1}, {"max", 100}}}},
          {"scenarios", scenarios},
          {"optimiser", {{"budget", budget}, {"seed", 3}}}};
}

}  // namespace

TEST(MonteCarlo, DrawsHaveTheirDistributionsMoments) {
  // ten sets of 1000 draws (the largest count), seeds 1 … 10
  std::vector<json> p;
  for (int seed = 1; seed <= 10; ++seed) {
    const MonteCarloSpec s = spec_of({{"count", 1000},
                                      {"seed", seed},
                                      {"draws",
                                       {{"mismatch.m2", {{"uniform", {0.8, 1.2}}}},
                                        {"disturbance.zeta", {{"normal", {5.0, 2.0}}}},
                                        {"disturbance.frequency", {{"choice", {1, 3, 5}}}}}}});
    for (json& patch : monte_carlo_patches(s, json::object())) p.push_back(std::move(patch));
  }
  const int n = 10000;
  ASSERT_EQ(p.size(), static_cast<std::size_t>(n));
  // uniform [a, b): mean (a+b)/2, sd (b−a)/√12; within 4 standard errors
  const std::vector<double> u = values_at(p, json::json_pointer("/mismatch/m2"));
  const double u_sd = 0.4 / std::sqrt(12.0);
  EXPECT_NEAR(mean(u), 1.0, 4 * u_sd / std::sqrt(n));
  EXPECT_NEAR(sd(u), u_sd, 0.02 * u_sd);
  for (double x : u) {
    EXPECT_GE(x, 0.8);
    EXPECT_LT(x, 1.2);
  }
  const std::vector<double> z = values_at(p, json::json_pointer("/disturbance/zeta"));
  EXPECT_NEAR(mean(z), 5.0, 4 * 2.0 / std::sqrt(n));
  EXPECT_NEAR(sd(z), 2.0, 0.04);
  std::map<double, int> counts;
  for (double f : values_at(p, json::json_pointer("/disturbance/frequency"))) ++counts[f];
  ASSERT_EQ(counts.size(), 3u);
  for (const auto& [value, c] : counts) {  // binomial(n, 1/3): sd √(n·2/9)
    EXPECT_NEAR(c, n / 3.0, 4 * std::sqrt(n * 2.0 / 9.0)) << value;
  }
  // each draw has its own noise seed
  EXPECT_NE(p[0].at("seed"), p[1].at("seed"));
}

TEST(MonteCarlo, ClipBoundsANormalDraw) {
  const MonteCarloSpec s =
      spec_of({{"count", 1000},
               {"draws", {{"mismatch.k", {{"normal", {1.0, 1.0}}, {"clip", {0.5, 1.5}}}}}}});
  int at_bounds = 0;
  for (double x :
       values_at(monte_carlo_patches(s, json::object()), json::json_pointer("/mismatch/k"))) {
    EXPECT_GE(x, 0.5);
    EXPECT_LE(x, 1.5);
    at_bounds += x == 0.5 || x == 1.5;
  }
  // P(|N(0,1)| > 0.5) = 0.617: most draws are clipped
  EXPECT_NEAR(at_bounds / 1000.0, 0.617, 0.05);
}

TEST(MonteCarlo, TheSameSeedGivesTheSameBitsAndDrawKDoesNotDependOnTheCount) {
  const json mc = {
      {"count", 30}, {"seed", 5}, {"draws", {{"mismatch.m2", {{"uniform", {0.8, 1.2}}}}}}};
  const std::vector<json> a = monte_carlo_patches(spec_of(mc), json::object());
  const std::vector<json> b = monte_carlo_patches(spec_of(mc), json::object());
  EXPECT_EQ(a, b);
  json fewer = mc;
  fewer["count"] = 10;
  const std::vector<json> c = monte_carlo_patches(spec_of(fewer), json::object());
  for (std::size_t k = 0; k < c.size(); ++k) EXPECT_EQ(c[k], a[k]) << k;
  json other = mc;
  other["seed"] = 6;
  EXPECT_NE(monte_carlo_patches(spec_of(other), json::object())[0], a[0]);
  // a common patch is kept, and a seed in it is every draw's
  const std::vector<json> common =
      monte_carlo_patches(spec_of(mc), {{"seed", 42}, {"mismatch", {{"m1", 1.1}}}});
  for (const json& p : common) {
    EXPECT_EQ(p.at("seed"), 42);
    EXPECT_EQ(p.at("mismatch").at("m1"), 1.1);
  }
}

TEST(MonteCarlo, AnEntryExpandsIntoNamedScenariosSharingItsWeight) {
  const json doc = arm_job(
      20,
      {{{"name", "nominal"}},
       {{"name", "mc"},
        {"weight", 2},
        {"monte_carlo", {{"count", 4}, {"draws", {{"mismatch.m2", {{"uniform", {0.8, 1.2}}}}}}}}}});
  const TuningSpec spec = load_tuning(doc, "test.json", fs::temp_directory_path());
  ASSERT_EQ(spec.scenarios.size(), 5u);
  EXPECT_EQ(spec.scenarios[0].name, "nominal");
  for (int k = 1; k <= 4; ++k) {
    EXPECT_EQ(spec.scenarios[k].name, "mc#" + std::to_string(k));
    EXPECT_DOUBLE_EQ(spec.scenarios[k].weight, 0.5);
    EXPECT_TRUE(spec.scenarios[k].patch.contains("mismatch"));
  }
}

TEST(MonteCarlo, AJobOnAMonteCarloSetGivesTheSameBitsOnOneAndTwoThreads) {
  const json doc = arm_job(
      48,
      {{{"name", "mc"},
        {"monte_carlo",
         {{"count", 6}, {"seed", 9}, {"draws", {{"mismatch.m2", {{"uniform", {0.8, 1.2}}}}}}}}}});
  TuningSpec spec = load_tuning(doc, "test.json", fs::temp_directory_path());
  std::vector<TuningSummary> runs;
  for (int threads : {1, 2}) {
    const fs::path dir = syntune::testing::fresh_dir("monte_carlo", "t" + std::to_string(threads));
    TuningJobOptions options;
    options.out_dir = dir;
    options.plots = false;
    spec.optimiser.threads = threads;
    runs.push_back(run_tuning_job(spec, options).summary);
    fs::remove_all(dir);
  }
  EXPECT_EQ(runs[0].tuned_values(), runs[1].tuned_values());
  EXPECT_EQ(runs[0].cost.training, runs[1].cost.training);
  ASSERT_EQ(runs[0].training_runs.size(), 6u);
  for (std::size_t s = 0; s < 6; ++s)
    EXPECT_EQ(runs[0].training_runs[s].cost, runs[1].training_runs[s].cost) << s;
  // the draws differ, so the scenarios do
  EXPECT_NE(runs[0].training_runs[0].cost, runs[0].training_runs[1].cost);
}

TEST(MonteCarlo, BadSpecificationsNameTheKey) {
  const auto error_of = [](const json& mc) {
    try {
      (void)spec_of(mc);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const json draws = {{"mismatch.m2", {{"uniform", {0.8, 1.2}}}}};
  EXPECT_NE(error_of({{"count", 0}, {"draws", draws}}).find("count"), std::string::npos);
  EXPECT_NE(error_of({{"count", 3}}).find("draws"), std::string::npos);
  EXPECT_NE(error_of({{"count", 1001}, {"draws", draws}}).find("count"), std::string::npos);
  EXPECT_NE(error_of({{"draws", {{"m", {{"uniform", {1.2, 0.8}}}}}}}).find("a < b"),
            std::string::npos);
  EXPECT_NE(error_of({{"draws", {{"m", {{"normal", {1, -1}}}}}}}).find("sd >= 0"),
            std::string::npos);
  EXPECT_NE(error_of({{"draws", {{"m", {{"uniform", {0, 1}}, {"normal", {0, 1}}}}}}})
                .find("exactly one of"),
            std::string::npos);
  EXPECT_NE(error_of({{"draws", {{"m", {{"choice", json::array()}}}}}}).find("choice"),
            std::string::npos);
  EXPECT_NE(error_of({{"draws", {{"a..b", {{"uniform", {0, 1}}}}}}}).find("joined by"),
            std::string::npos);
  EXPECT_NE(error_of({{"draws", draws}, {"typo", 1}}).find("typo"), std::string::npos);
  // two entries of 600 draws: more than the job's 1000 scenarios, refused before loading
  const json big = {{"count", 600}, {"draws", draws}};
  try {
    (void)load_tuning(
        arm_job(10, {{{"name", "a"}, {"monte_carlo", big}}, {{"name", "b"}, {"monte_carlo", big}}}),
        "test.json", fs::temp_directory_path());
    ADD_FAILURE() << "1200 scenarios were accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("at most 1000"), std::string::npos) << e.what();
  }
  // a drawn value the scenario loader refuses is named at its entry of the file (the
  // second, after a plain one) and its draw
  const json doc = arm_job(
      10,
      {{{"name", "nominal"}},
       {{"name", "mc"},
        {"monte_carlo", {{"count", 3}, {"draws", {{"mismatch.m2", {{"uniform", {-2, -1}}}}}}}}}});
  try {
    (void)load_tuning(doc, "test.json", fs::temp_directory_path());
    ADD_FAILURE() << "a negative mass factor was accepted";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("scenarios[1].mismatch.m2"), std::string::npos) << what;
    EXPECT_NE(what.find("draw #1"), std::string::npos) << what;
  }
}
