// syntune compare: the statistics, the report writer on a synthetic result (a diverged
// run, a variant that wins nothing, hostile names), the loader's errors, determinism
// (the same tables twice, and with 1 and 2 threads), and every shipped comparison file
// in smoke mode.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/studies/comparison.hpp"
#include "syntune/studies/comparison_report.hpp"
#include "syntune/studies/pareto_comparison.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace syntune;
using namespace syntune::optimisers;
using namespace syntune::tuner;
using namespace syntune::studies;

namespace {

const fs::path kSource = SYNTUNE_SOURCE_DIR;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

using syntune::testing::read_text;

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("test_compare", name);
}

using syntune::testing::Outcome;
using syntune::testing::run_command;

// A synthetic comparison: one channel; "good" wins most figures, "noisy" wins one within
// the noise, "nothing" (with a hostile name) wins nothing and has a diverged run; plus an
// untuned row.
ComparisonReport synthetic() {
  ComparisonReport r;
  r.name = "synthetic <b>&'\"";
  r.description = "a line\nbreak and a | pipe";
  r.budget = 20;
  r.seeds = 2;
  r.channels = {"x"};
  r.holdout = {"h<1>"};
  r.figures = {{"cost", "held-out cost", "", ""},
               {"divergences", "held-out divergences", "", ""},
               {"rmse_e", "RMSE e", "x", ""},
               {"convergence_time", "convergence time", "x", "s"}};
  r.rows = {{"good", true, {}, 0},
            {"noisy", true, {}, 0},
            {"<script>alert('nothing')</script>", true, {}, 0},
            {"good", false, {}, 0}};
  // values: cost, divergences, rmse, t_conv
  r.runs = {{0, 1, {0.10, 0, 0.10, 1.0}, 0.09, 20, "runs/good/seed1"},
            {0, 2, {0.12, 0, 0.12, 1.2}, 0.10, 20, "runs/good/seed2"},
            {1, 1, {0.20, 0, 0.20, 0.5}, 0.15, 20, "runs/noisy/seed1"},
            {1, 2, {0.40, 0, 0.40, 1.5}, 0.16, 20, "runs/noisy/seed2"},
            {2, 1, {1500.0, 1, kNaN, kNaN}, 1500.0, 20, "runs/3/seed1"},
            {2, 2, {0.90, 0, 0.90, kInf}, 0.8, 20, "runs/3/seed2"},
            {3, 0, {0.50, 0, 0.50, 2.0}, kNaN, 0, ""}};
  compute_statistics(r);
  r.plots = {{"a plot <i>", "plot.png"}, {"not rendered", "missing.png"}};
  r.notes = {"the cost settings of <x> differ"};
  return r;
}

}  // namespace

TEST(CompareStatistics, MedianAndSpreadLeaveOutNaNAndCountInfinity) {
  const std::vector<double> odd{3, 1, 2}, even{4, 1, 3, 2}, gaps{kNaN, 5, kNaN, 1};
  EXPECT_EQ(statistic(odd).median, 2);
  EXPECT_EQ(statistic(even).median, 2.5);
  const ComparisonStat g = statistic(gaps);
  EXPECT_EQ(g.count, 2);
  EXPECT_EQ(g.median, 3);
  EXPECT_EQ(g.min, 1);
  EXPECT_EQ(g.max, 5);
  const std::vector<double> inf{1, kInf, kInf};
  EXPECT_EQ(statistic(inf).median, kInf);
  const std::vector<double> none{kNaN};
  EXPECT_FALSE(statistic(none).available());
}

TEST(CompareStatistics, WinnersPairsAndTheVariantThatWinsNothing) {
  const ComparisonReport r = synthetic();
  // medians: cost good 0.11, noisy 0.30, nothing 750.45, untuned 0.5
  EXPECT_DOUBLE_EQ(r.rows[0].stats[0].median, 0.11);
  EXPECT_DOUBLE_EQ(r.rows[2].stats[0].median, 0.5 * (1500.0 + 0.9));
  EXPECT_EQ(r.rows[2].stats[1].median, 0.5);  // one of two runs diverged
  EXPECT_EQ(r.rows[2].stats[2].count, 1);     // the diverged run has no RMSE
  EXPECT_EQ(r.rows[0].best_run, 0u);          // the lowest training cost
  ASSERT_EQ(r.pairs.size(), 6u * r.figures.size());
  ASSERT_EQ(r.winners.size(), r.figures.size());
  // cost: good beats noisy (0.11 vs 0.30) by more than the spread (0.2): no, 0.19 < 0.2
  EXPECT_EQ(r.winners[0].row, 0u);
  EXPECT_EQ(r.winners[0].runner_up, 1u);
  EXPECT_NEAR(r.winners[0].margin, 0.19, 1e-12);
  EXPECT_NEAR(r.winners[0].spread, 0.2, 1e-12);
  EXPECT_EQ(r.winners[0].verdict, NoiseVerdict::within);
  // divergences: good and noisy tie at 0
  EXPECT_TRUE(r.winners[1].tie());
  // convergence time: good 1.1 [1.0, 1.2] vs noisy 1.0 [0.5, 1.5]: noisy wins, in the noise
  EXPECT_EQ(r.winners[3].row, 1u);
  EXPECT_EQ(r.winners[3].verdict, NoiseVerdict::within);
  // a pair beyond the noise: good against the untuned row on RMSE (0.11 vs 0.5, spread 0.02)
  bool found = false;
  for (const ComparisonPair& p : r.pairs) {
    if (p.a == 0 && p.b == 3 && p.figure == 2) {
      found = true;
      EXPECT_EQ(p.verdict, NoiseVerdict::beyond);
      EXPECT_NEAR(p.difference, -0.39, 1e-12);
    }
  }
  EXPECT_TRUE(found);
  const std::vector<std::string> verdict = comparison_verdict(r);
  std::string all;
  for (const std::string& v : verdict) all += v + "\n";
  EXPECT_NE(all.find("held-out cost: good wins with a median of 0.11 against 0.3 for noisy"),
            std::string::npos)
      << all;
  EXPECT_NE(all.find("within the noise"), std::string::npos) << all;
  EXPECT_NE(all.find("tie at 0"), std::string::npos) << all;
  EXPECT_NE(all.find("Win nothing: <script>alert('nothing')</script>."), std::string::npos) << all;
}

// A difference is weighed against the noise only where the seeds measured some: with a
// spread of 0 (every seed gave the same result) no difference is "beyond the noise",
// however large; a difference within 0.1 % of the larger median is a tie.
TEST(CompareStatistics, ASpreadOfZeroIsNeverEvidence) {
  for (const double d : {0.01, 0.5, 10.0, kInf}) {
    EXPECT_EQ(judge_difference(d, 0.0, 1.0, 1.0 + d), NoiseVerdict::unmeasured) << d;
    if (std::isfinite(d)) {
      EXPECT_EQ(judge_difference(d, 0.0, 1e9, 1e9 + d), NoiseVerdict::tie) << d;  // ≤ 1e-8 of it
    }
  }
  EXPECT_EQ(judge_difference(0.0, 0.0, 0.0, 0.0), NoiseVerdict::tie);
  EXPECT_EQ(judge_difference(0.5, 0.1, 1.0, 1.5), NoiseVerdict::beyond);
  EXPECT_EQ(judge_difference(0.5, 0.5, 1.0, 1.5), NoiseVerdict::within);
  EXPECT_EQ(judge_difference(0.5, kInf, 1.0, 1.5), NoiseVerdict::within);
  EXPECT_EQ(judge_difference(0.0009, 1.0, 1.0, 1.0009), NoiseVerdict::tie);

  // two variants whose seeds all agree: the winner's line says so instead of claiming a win
  ComparisonReport r;
  r.name = "seeds";
  r.figures = {{"cost", "held-out cost", "", ""}};
  r.rows = {{"a", true, {}, 0}, {"b", true, {}, 0}};
  r.runs = {{0, 1, {0.10}, 0.1, 20, "runs/a/seed1"},
            {0, 2, {0.10}, 0.1, 20, "runs/a/seed2"},
            {1, 1, {0.30}, 0.3, 20, "runs/b/seed1"},
            {1, 2, {0.30}, 0.3, 20, "runs/b/seed2"}};
  compute_statistics(r);
  ASSERT_EQ(r.winners.size(), 1u);
  EXPECT_EQ(r.winners[0].verdict, NoiseVerdict::unmeasured);
  EXPECT_EQ(r.pairs.at(0).verdict, NoiseVerdict::unmeasured);
  std::string all;
  for (const std::string& v : comparison_verdict(r)) all += v + "\n";
  EXPECT_NE(all.find("the seeds did not change either result"), std::string::npos) << all;
  EXPECT_EQ(all.find("exceeds the spread"), std::string::npos) << all;
}

// The verdict's words: a tie names every variant that ties, and a winner against a
// runner-up that never reaches the figure is "the only one whose median reaches it".
TEST(CompareStatistics, VerdictLinesNameEveryTieAndNeverWinAgainstNotReached) {
  ComparisonReport r;
  r.figures = {{"divergences", "held-out divergences", "", ""},
               {"convergence_time", "convergence time", "x", "s"}};
  r.rows = {{"a", true, {}, 0}, {"b", true, {}, 0}, {"c", true, {}, 0}};
  r.runs = {{0, 1, {0.0, 1.5}, 0.1, 20, ""},
            {1, 1, {0.0, kInf}, 0.2, 20, ""},
            {2, 1, {0.0, kInf}, 0.3, 20, ""}};
  compute_statistics(r);
  std::string all;
  for (const std::string& v : comparison_verdict(r)) all += v + "\n";
  EXPECT_NE(all.find("held-out divergences: all of a, b and c tie at 0"), std::string::npos) << all;
  EXPECT_NE(all.find("a is the only one whose median reaches it (1.5)"), std::string::npos) << all;
  EXPECT_EQ(all.find("against not reached"), std::string::npos) << all;
}

// A pair's outcome for A: better or worse only beyond the noise, in the direction of the
// difference (lower is better); a tie within 0.1 %; otherwise not decided.
TEST(CompareStatistics, PairOutcomesFollowTheDifferenceAndTheNoise) {
  const auto outcome = [](double difference, double spread, double a, double b) {
    ComparisonPair p;
    p.difference = difference;
    p.spread = spread;
    p.verdict = judge_difference(difference, spread, a, b);
    return outcome_of(p);
  };
  EXPECT_EQ(outcome(-0.5, 0.1, 1.0, 1.5), PairOutcome::better);
  EXPECT_EQ(outcome(0.5, 0.1, 1.5, 1.0), PairOutcome::worse);
  EXPECT_EQ(outcome(0.0, 0.0, 1.0, 1.0), PairOutcome::tie);
  EXPECT_EQ(outcome(0.0009, 1.0, 1.0009, 1.0), PairOutcome::tie);
  EXPECT_EQ(outcome(0.5, 0.5, 1.5, 1.0), PairOutcome::not_decided);    // within the noise
  EXPECT_EQ(outcome(0.5, 0.0, 1.5, 1.0), PairOutcome::not_decided);    // no noise measured
  EXPECT_EQ(outcome(kNaN, 0.1, 1.0, kNaN), PairOutcome::not_decided);  // a median missing
}

// The bootstrap against what it must give by construction. Every seed of "a" costs 1 and 3
// on two equally weighted held-out scenarios, so a replicate's median is the mean of two
// scenarios drawn with replacement: 1, 2 or 3 with probabilities 1/4, 1/2, 1/4, and the
// 95 % interval is [1, 3]. "b" is "a" + 10 on every scenario: each replicate's difference
// is -10 exactly (the draws are shared), beyond a noise that was measured: better. "c" is
// "a" again: every difference is 0, a tie. "d" and "e" cost the same on their one
// scenario for every seed: nothing varies, so their difference is not evidence.
TEST(CompareStatistics, TheBootstrapIntervalIsTheQuantilesOfTheResampledDraws) {
  ComparisonReport r;
  r.figures = {{"cost", "held-out cost", "", ""}};
  r.rows = {{"a", true, {}, 0},
            {"b", true, {}, 0},
            {"c", true, {}, 0},
            {"d", true, {}, 0},
            {"e", true, {}, 0}};
  const auto run = [](std::size_t row, std::uint64_t seed, std::vector<double> costs) {
    ComparisonRun x;
    x.row = row;
    x.seed = seed;
    double mean = 0.0;
    for (double c : costs) mean += c / static_cast<double>(costs.size());
    x.values = {mean};
    x.training_cost = mean;
    x.scenario_weights.assign(costs.size(), 1.0);
    x.scenario_costs = std::move(costs);
    return x;
  };
  for (std::uint64_t k = 1; k <= 3; ++k) {
    r.runs.push_back(run(0, k, {1.0, 3.0}));
    r.runs.push_back(run(1, k, {11.0, 13.0}));
    r.runs.push_back(run(2, k, {1.0, 3.0}));
  }
  ComparisonReport one = r;  // one scenario, seeds that agree
  one.rows = {{"d", true, {}, 0}, {"e", true, {}, 0}};
  one.runs.clear();
  for (std::uint64_t k = 1; k <= 3; ++k) {
    one.runs.push_back(run(0, k, {0.1}));
    one.runs.push_back(run(1, k, {0.3}));
  }
  r.rows.resize(3);
  compute_statistics(r);
  EXPECT_EQ(r.rows[0].cost_ci_low, 1.0);
  EXPECT_EQ(r.rows[0].cost_ci_high, 3.0);
  EXPECT_EQ(r.rows[1].cost_ci_low, 11.0);
  EXPECT_EQ(r.rows[1].cost_ci_high, 13.0);
  for (const ComparisonPair& p : r.pairs) {
    ASSERT_TRUE(p.has_interval());
    if (p.a == 0 && p.b == 1) {
      EXPECT_EQ(p.ci_low, -10.0);
      EXPECT_EQ(p.ci_high, -10.0);
      EXPECT_EQ(outcome_of(p), PairOutcome::better);
    }
    if (p.a == 0 && p.b == 2) {
      EXPECT_EQ(p.ci_low, 0.0);
      EXPECT_EQ(p.ci_high, 0.0);
      EXPECT_EQ(outcome_of(p), PairOutcome::tie);
    }
  }
  std::string all;
  for (const std::string& v : comparison_verdict(r)) all += v + "\n";
  EXPECT_NE(all.find("bootstrap interval of the difference"), std::string::npos) << all;
  EXPECT_NE(all.find("a and c tie at 2"), std::string::npos) << all;
  EXPECT_NE(all.find("[0, 0]"), std::string::npos) << all;  // a 0 reads 0, never -0
  EXPECT_EQ(all.find("-0,"), std::string::npos) << all;
  ComparisonReport again = r;
  compute_statistics(again);  // the same draws: the same intervals
  EXPECT_EQ(again.rows[0].cost_ci_low, r.rows[0].cost_ci_low);
  EXPECT_EQ(again.pairs[0].ci_low, r.pairs[0].ci_low);

  compute_statistics(one);
  EXPECT_EQ(one.rows[0].cost_ci_low, one.rows[0].cost_ci_high);
  ASSERT_TRUE(one.pairs.at(0).has_interval());
  EXPECT_EQ(one.pairs[0].verdict, NoiseVerdict::unmeasured);
  EXPECT_EQ(outcome_of(one.pairs[0]), PairOutcome::not_decided);
}

// The headline table as a terminal shows it: a control character in a variant's name or
// in a unit or channel name from the plant file (a header cell) is shown escaped, and the
// columns are measured as shown, so every line is as wide as the header.
TEST(CompareReport, TheHeadlineIsAlignedAsShownWhateverTheNames) {
  ComparisonReport r = synthetic();
  r.figures[2].channel = "x\x1b[31mred";
  r.figures[2].unit = "m\x07";
  r.rows[1].name = "noisy\x1b[2J";
  const std::string table = comparison_headline(r);
  EXPECT_EQ(table.find('\x1b'), std::string::npos) << table;
  EXPECT_EQ(table.find('\x07'), std::string::npos) << table;
  std::istringstream in(table);
  std::vector<std::size_t> widths;
  for (std::string line; std::getline(in, line);) {
    widths.push_back(static_cast<std::size_t>(std::count_if(
        line.begin(), line.end(), [](unsigned char c) { return (c & 0xC0) != 0x80; })));
  }
  ASSERT_EQ(widths.size(), r.rows.size() + 1) << table;
  for (std::size_t w : widths) EXPECT_EQ(w, widths.front()) << table;
}

TEST(CompareReport, SyntheticResultGivesParsableHtmlWithEmbeddedImagesAndAllRows) {
  const fs::path dir = fresh_dir("synthetic");
  // a tiny stand-in PNG (the writer embeds bytes; it does not decode them)
  std::ofstream(dir / "plot.png", std::ios::binary) << std::string("\x89PNG\r\n\x1a\nfake", 12);
  const ComparisonReport r = synthetic();
  write_comparison_report(r, dir);
  for (const char* f : {"report.html", "report.md", "summary.csv", "runs.csv", "pairwise.csv"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  const std::string html = read_text(dir / "report.html");
  EXPECT_EQ(html.find("<script"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;alert(&#39;nothing&#39;)&lt;/script&gt;"), std::string::npos);
  EXPECT_EQ(html.find("missing.png"), std::string::npos);  // never referenced
  const std::string md = read_text(dir / "report.md");
  // raw HTML stays text: the user's < is backslash-escaped, and no HTML entity is written
  EXPECT_NE(md.find("\\<script\\>"), std::string::npos) << md;
  for (std::size_t at = md.find("<script"); at != std::string::npos;
       at = md.find("<script", at + 1))
    EXPECT_TRUE(at > 0 && md[at - 1] == '\\') << "raw <script at " << at;
  EXPECT_EQ(md.find("&lt;"), std::string::npos);
  EXPECT_NE(md.find("a line break and a \\| pipe"), std::string::npos);
  // CSV: a header and one row per (row, figure) / run / (pair, figure)
  const auto lines = [&](const char* f) {
    const std::string t = read_text(dir / f);
    return static_cast<std::size_t>(std::count(t.begin(), t.end(), '\n'));
  };
  EXPECT_EQ(lines("summary.csv"), 1 + r.rows.size() * r.figures.size());
  EXPECT_EQ(lines("runs.csv"), 1 + r.runs.size());
  EXPECT_EQ(lines("pairwise.csv"), 1 + r.pairs.size());
  if (!syntune::testing::have_python())
    GTEST_SKIP() << "python3 not found: the HTML parse check is skipped";
  syntune::testing::HtmlFacts f = syntune::testing::check_html(dir / "report.html", dir);
  EXPECT_TRUE(f.ok) << f.output;
  EXPECT_EQ(f.images, 1) << f.output;
  EXPECT_EQ(f.rows["headline"], 4) << f.output;
  EXPECT_EQ(f.rows["channel-1"], 4) << f.output;
  EXPECT_EQ(f.rows["runs"], 7) << f.output;
  EXPECT_EQ(f.rows["pairwise"], 6) << f.output;
  EXPECT_EQ(f.rows["winners"], 4) << f.output;
  fs::remove_all(dir);
}

namespace {

// Two variants on the arm, inline, with a 1 s horizon: cheap enough to run three times.
json small_comparison() {
  const json lim = {{"plant", {{"limits", {{"input_min", -50}, {"input_max", 50}}}}},
                    {"scenario", {{"horizon", 1.0}}}};
  const json scenarios = {{{"name", "nominal"}}, {{"name", "m2x1.2"}, {"mismatch", {{"m2", 1.2}}}}};
  const json cost = {{"channels", {{"rmse_e", 1}}}};
  const json fintsc = {
      {"syntune_tuning", 1},
      {"experiment", "../robot2dof/fintsc.json"},
      {"experiment_patch", lim},
      {"parameters",
       {{{"path", "controller.c2"}, {"min", 0.1}, {"max", 100}},
        {{"path", "controller.mu.value"}, {"min", 1e-4}, {"max", 1}, {"scale", "log"}}}},
      {"scenarios", scenarios},
      {"cost", cost}};
  const json synergetic = {
      {"syntune_tuning", 1},     {"experiment", "../robot2dof/synergetic.json"},
      {"experiment_patch", lim}, {"parameters", "default"},
      {"scenarios", scenarios},  {"cost", cost}};
  return {{"syntune_compare", 1},
          {"name", "small"},
          {"variants",
           {{{"name", "fintsc"}, {"tuning", fintsc}},
            {{"name", "synergetic"}, {"tuning", synergetic}}}},
          {"holdout",
           {{{"name", "zeta5"},
             {"disturbance", {{"type", "switched_sine"}, {"zeta", 5}, {"t_on", 0.5}}}}}},
          {"budget", 20},
          {"seeds", 2},
          {"untuned", {"fintsc"}}};
}

// A comparison document run into `dir` without plots.
ComparisonResult run_without_plots(const json& c, const std::string& name, const fs::path& dir) {
  ComparisonOptions options;
  options.out_dir = dir;
  options.plots = false;
  return run_comparison(load_comparison(c, name, kSource / "experiments" / "compare", {}), options);
}

ComparisonResult run_small(const fs::path& out, int threads, bool plots) {
  ComparisonOverrides o;
  o.threads = threads;
  const ComparisonSpec spec =
      load_comparison(small_comparison(), "small.json", kSource / "experiments" / "compare", o);
  ComparisonOptions options;
  options.out_dir = out;
  options.plots = plots;
  return run_comparison(spec, options);
}

}  // namespace

TEST(CompareRun, SameTablesTwiceAndWithOneAndTwoThreads) {
  const fs::path dir = fresh_dir("determinism");
  const ComparisonResult a = run_small(dir / "a", 1, true);
  run_small(dir / "b", 1, false);
  run_small(dir / "c", 2, false);
  ASSERT_EQ(a.report.rows.size(), 3u);  // two tuned, one untuned
  EXPECT_EQ(a.report.runs.size(), 5u);
  for (const char* f : {"summary.csv", "runs.csv", "pairwise.csv"}) {
    const std::string ref = read_text(dir / "a" / f);
    EXPECT_FALSE(ref.empty()) << f;
    EXPECT_EQ(ref, read_text(dir / "b" / f)) << f << ": differs between two runs";
    EXPECT_EQ(ref, read_text(dir / "c" / f)) << f << ": differs between 1 and 2 threads";
  }
  for (const char* run : {"runs/fintsc/seed1/summary.json", "runs/synergetic/seed2/summary.json"}) {
    EXPECT_TRUE(fs::exists(dir / "a" / run)) << run;
  }
  // tracking (one channel each, 2 scenarios), control, µ (fintsc's is manual: none), convergence
  EXPECT_TRUE(fs::exists(dir / "a" / "convergence.png"));
  EXPECT_TRUE(fs::exists(dir / "a" / "tracking_ripple.png"));  // the tracking-vs-ripple plane
  EXPECT_TRUE(fs::exists(dir / "a" / "tracking_holdout_2.png"));
  EXPECT_FALSE(fs::exists(dir / "a" / "mu_nominal.png"));
  EXPECT_FALSE(fs::exists(dir / "a" / "mu_surface_1.png"));  // no fuzzy variant: no µ surface
  EXPECT_FALSE(fs::exists(dir / "a" / "mu_surface_2.png"));
  if (syntune::testing::have_python()) {
    syntune::testing::HtmlFacts f = syntune::testing::check_html(dir / "a" / "report.html", dir);
    EXPECT_TRUE(f.ok) << f.output;
    EXPECT_EQ(f.images, static_cast<int>(a.report.plots.size())) << f.output;
    EXPECT_EQ(f.rows["headline"], 3);
    EXPECT_EQ(f.rows["runs"], 5);
    EXPECT_EQ(f.rows["pairwise"], 3);
  }
  fs::remove_all(dir);
}

// A comparison of three variants that are run for real: fintsc, its twin (the same tuning
// file under another name) and fintsc with its torque limited to ±2 N·m. The twins are the
// same controllers tuned the same way, so every figure of theirs is a tie; the limited one
// cannot hold the arm, so on the held-out cost it is worse than fintsc beyond the noise.
TEST(CompareRun, TwinVariantsTieAndAHandicappedOneIsWorse) {
  json c = small_comparison();
  const json fintsc = c["variants"][0]["tuning"];
  json weak = fintsc;
  weak["experiment_patch"]["plant"]["limits"] = {{"input_min", -2}, {"input_max", 2}};
  c["variants"] = {{{"name", "fintsc"}, {"tuning", fintsc}},
                   {{"name", "twin"}, {"tuning", fintsc}},
                   {{"name", "weak"}, {"tuning", weak}}};
  c.erase("untuned");
  c["budget"] = 80;  // enough for the seeds to change the searches (spread > 0)
  c["seeds"] = 3;
  const fs::path dir = fresh_dir("outcomes");
  const ComparisonResult result = run_without_plots(c, "outcomes.json", dir);
  const ComparisonReport& r = result.report;
  ASSERT_EQ(r.rows.size(), 3u);
  bool saw_twins = false, saw_weak = false;
  for (const ComparisonPair& p : r.pairs) {
    const std::string a = r.rows[p.a].name, b = r.rows[p.b].name;
    if (a == "fintsc" && b == "twin" && r.rows[p.a].stats[p.figure].available()) {
      saw_twins = true;
      EXPECT_EQ(outcome_of(p), PairOutcome::tie) << r.figures[p.figure].key;
      if (std::isfinite(r.rows[p.a].stats[p.figure].median)) {  // every replicate differs by 0
        ASSERT_TRUE(p.has_interval()) << r.figures[p.figure].key;
        EXPECT_EQ(p.ci_low, 0.0);
        EXPECT_EQ(p.ci_high, 0.0);
      }
    }
    if (a == "fintsc" && b == "weak" && r.figures[p.figure].key == "cost") {
      saw_weak = true;
      EXPECT_EQ(outcome_of(p), PairOutcome::better)
          << p.difference << " against a spread of " << p.spread;
      // the held-out cost is judged by its bootstrap interval over seeds and scenarios
      ASSERT_TRUE(p.has_interval());
      EXPECT_LT(p.ci_high, 0.0);
      EXPECT_LE(p.ci_low, p.difference);
      EXPECT_GE(p.ci_high, p.difference);
    }
  }
  EXPECT_TRUE(saw_twins);
  EXPECT_TRUE(saw_weak);
  const std::string csv = read_text(dir / "pairwise.csv");
  EXPECT_NE(csv.find(",outcome,ci_low,ci_high\n"), std::string::npos);
  fs::remove_all(dir);
}

// A Monte-Carlo held-out entry stands for its draws (monte_carlo.hpp) in the comparison as
// in a tuning file: every run is judged on each draw, and the bootstrap resamples them.
TEST(CompareRun, AMonteCarloHoldoutIsJudgedDrawByDraw) {
  json c = small_comparison();
  c["holdout"] = {{{"name", "mc"},
                   {"disturbance", {{"type", "switched_sine"}, {"t_on", 0.5}}},
                   {"monte_carlo",
                    {{"count", 6},
                     {"seed", 3},
                     {"draws", {{"disturbance.zeta", {{"uniform", {0.0, 10.0}}}}}}}}}};
  const ComparisonSpec spec =
      load_comparison(c, "mc.json", kSource / "experiments" / "compare", {});
  ASSERT_EQ(spec.holdout.size(), 6u);
  const fs::path dir = fresh_dir("monte_carlo");
  ComparisonOptions options;
  options.out_dir = dir;
  options.plots = false;
  const ComparisonResult result = run_comparison(spec, options);
  ASSERT_EQ(result.report.holdout.size(), 6u);
  for (const ComparisonRun& run : result.report.runs) EXPECT_EQ(run.scenario_costs.size(), 6u);
  for (const ComparisonRow& row : result.report.rows) {
    EXPECT_LE(row.cost_ci_low, row.stats[0].median) << row.name;
    EXPECT_GE(row.cost_ci_high, row.stats[0].median) << row.name;
    EXPECT_LT(row.cost_ci_low, row.cost_ci_high) << row.name << ": the draws differ";
  }
  fs::remove_all(dir);
}

// The ladder's flags by construction: "a" stops improving (0.500 -> 0.499 is within 1 %)
// while its held-out cost rises from 0.8 to 0.9: converged, and overfits. "b" still
// improves by 25 % and its held-out cost falls: neither.
TEST(CompareStatistics, TheLadderFlagsConvergenceAndOverfitting) {
  ComparisonReport r;
  r.budget = 40;
  r.figures = {{"cost", "held-out cost", "", ""}};
  r.rows = {{"a", true, {}, 0}, {"b", true, {}, 0}};
  const double a_train[] = {1.0, 0.5, 0.499}, a_held[] = {1.0, 0.8, 0.9};
  const double b_train[] = {1.0, 0.8, 0.6}, b_held[] = {1.0, 0.9, 0.8};
  const long budgets[] = {10, 20, 40};
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    for (int k = 0; k < 3; ++k) {
      r.ladder_runs.push_back({0, budgets[k], seed, a_train[k], a_held[k]});
      r.ladder_runs.push_back({1, budgets[k], seed, b_train[k], b_held[k]});
    }
    r.runs.push_back({0, seed, {0.9}, 0.499, 40, ""});
    r.runs.push_back({1, seed, {0.8}, 0.6, 40, ""});
  }
  compute_statistics(r);
  ASSERT_EQ(r.ladder.size(), 2u);
  EXPECT_EQ(r.ladder[0].budgets, (std::vector<long>{10, 20, 40}));
  EXPECT_TRUE(r.ladder[0].converged);
  EXPECT_TRUE(r.ladder[0].overfits);
  EXPECT_FALSE(r.ladder[1].converged);
  EXPECT_FALSE(r.ladder[1].overfits);
  std::string all;
  for (const std::string& v : comparison_verdict(r)) all += v + "\n";
  EXPECT_NE(
      all.find("Not converged there (training changes by more than 1 % from the rung below): b"),
      std::string::npos)
      << all;
  EXPECT_NE(all.find("Overfits (held-out cost rises with the budget while training falls): a."),
            std::string::npos)
      << all;
}

// A ladder runs every variant and seed at each lower rung; its top rung is the comparison's
// own runs, the same jobs.
TEST(CompareRun, TheLadderTunesEveryVariantAtEveryRung) {
  json c = small_comparison();
  c["ladder"] = {8};
  const fs::path dir = fresh_dir("ladder");
  const ComparisonResult result = run_without_plots(c, "ladder.json", dir);
  const ComparisonReport& r = result.report;
  EXPECT_EQ(r.ladder_runs.size(), 2u * 2u * 2u);  // 2 variants x 2 seeds x 2 rungs
  ASSERT_EQ(r.ladder.size(), 2u);
  for (const LadderCurve& curve : r.ladder) EXPECT_EQ(curve.budgets, (std::vector<long>{8, 20}));
  for (const LadderRun& x : r.ladder_runs) {
    if (x.budget != 20) continue;
    bool found = false;
    for (const ComparisonRun& run : r.runs)
      if (run.row == x.row && run.seed == x.seed) {
        found = true;
        EXPECT_EQ(run.training_cost, x.training_cost);
      }
    EXPECT_TRUE(found);
  }
  EXPECT_TRUE(fs::exists(dir / "ladder.csv"));
  EXPECT_TRUE(fs::exists(dir / "runs" / "fintsc" / "budget8" / "seed2" / "summary.json"));
  fs::remove_all(dir);
}

// A --budget at or below a rung of the ladder leaves that rung out, and the report's notes
// say which (before, it was left out without a word); a rung below it stays.
TEST(CompareSpec, ABudgetBelowTheLadderNamesTheRungsItLeavesOut) {
  json c = small_comparison();
  c["ladder"] = {5, 8, 12};
  ComparisonOverrides o;
  o.budget = 8;
  const ComparisonSpec spec =
      load_comparison(c, "ladder.json", kSource / "experiments" / "compare", o);
  EXPECT_EQ(spec.ladder, (std::vector<long>{5}));
  const auto note = std::find_if(spec.notes.begin(), spec.notes.end(), [](const std::string& n) {
    return n.find("rungs 8, 12 are left out") != std::string::npos;
  });
  EXPECT_NE(note, spec.notes.end());
  o.budget.reset();  // the file's budget (20) is above every rung: no such note
  const ComparisonSpec whole =
      load_comparison(c, "ladder.json", kSource / "experiments" / "compare", o);
  EXPECT_EQ(whole.ladder, (std::vector<long>{5, 8, 12}));
  for (const std::string& n : whole.notes) EXPECT_EQ(n.find("left out"), std::string::npos) << n;
}

// A fuzzy µ whose consequents are all one value is a constant µ: the report says it is a
// manual µ in disguise; the same system with the paper's consequents moves and gets no note.
TEST(CompareRun, AConstantFuzzyMuIsNamedAManualMuInDisguise) {
  json c = small_comparison();
  json shaped = c["variants"][0]["tuning"];
  shaped["experiment"] = "../robot2dof/fintsc_type1.json";
  shaped["parameters"] = {{{"path", "controller.c2"}, {"min", 0.1}, {"max", 100}}};
  json flat = shaped;
  flat["experiment_patch"]["controller"]["mu"]["consequents"] = {
      {{"name", "S"}, {"interval", {0.5, 0.5}}},
      {{"name", "M"}, {"interval", {0.5, 0.5}}},
      {{"name", "B"}, {"interval", {0.5, 0.5}}}};
  c["variants"] = {{{"name", "shaped"}, {"tuning", shaped}}, {{"name", "flat"}, {"tuning", flat}}};
  c.erase("untuned");
  c["budget"] = 6;
  c["seeds"] = 1;
  const fs::path dir = fresh_dir("constant_mu");
  const ComparisonResult result = run_without_plots(c, "constant_mu.json", dir);
  int flat_notes = 0, shaped_notes = 0;
  for (const std::string& n : result.report.notes) {
    if (n.find("manual µ in disguise") == std::string::npos) continue;
    flat_notes += n.find("of flat ") != std::string::npos;
    shaped_notes += n.find("of shaped ") != std::string::npos;
  }
  EXPECT_EQ(flat_notes, 1);
  EXPECT_EQ(shaped_notes, 0);
  fs::remove_all(dir);
}

TEST(CompareLoader, RefusesBadComparisons) {
  const fs::path dir = kSource / "experiments" / "compare";
  const auto refused = [&](json d, const std::string& needle) {
    try {
      load_comparison(d, "c.json", dir);
      ADD_FAILURE() << "accepted; expected an error naming " << needle;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  json d = small_comparison();
  d.erase("holdout");
  refused(d, "holdout");
  d = small_comparison();
  d["untuned"] = {"nope"};
  refused(d, "untuned[0]");
  d = small_comparison();
  d["variants"][1]["name"] = "fintsc";
  refused(d, "variants[1].name");
  d = small_comparison();
  d["variants"][1]["tuning"]["experiment"] = "../hydraulic/ntsmc.json";
  d["variants"][1]["tuning"]["experiment_patch"] = json::object();
  d["variants"][1]["tuning"]["scenarios"] = {{{"name", "nominal"}}};
  refused(d, "the same plant");
  d = small_comparison();
  d["budget"] = 0;
  refused(d, "budget");
  d = small_comparison();
  d["colour"] = "red";
  refused(d, "colour");
  d = small_comparison();
  d["ladder"] = {10, 5};  // not increasing
  refused(d, "ladder[1] = 5: expected an integer above 10 and below budget (20)");
  d["ladder"] = {20};  // not below the budget
  refused(d, "ladder[0] = 20");
  d = small_comparison();
  d["variants"][0]["tuning"]["parameters"][0]["path"] = "controller.nope";
  refused(d, "variants[0].tuning");
}

TEST(CompareRun, EveryShippedComparisonRunsInSmokeMode) {
  const fs::path dir = fresh_dir("smoke");
  int files = 0;
  for (const auto& entry : fs::directory_iterator(kSource / "experiments" / "compare")) {
    if (entry.path().extension() != ".json") continue;
    ++files;
    ComparisonOverrides o;
    o.smoke = true;
    const ComparisonSpec spec = load_comparison_file(entry.path(), o);
    EXPECT_TRUE(spec.smoke);
    EXPECT_EQ(spec.seeds, 2);
    ComparisonOptions options;
    options.out_dir = dir / entry.path().stem();
    options.plots = true;  // for the µ surfaces of the fuzzy variants
    if (spec.pareto) {     // a comparison of fronts (pareto_comparison.hpp)
      const ParetoComparison c = run_pareto_comparison(spec, options);
      EXPECT_FALSE(c.interrupted);
      EXPECT_EQ(c.runs.size(), spec.variants.size() * 2 +
                                   static_cast<std::size_t>(std::count_if(
                                       spec.variants.begin(), spec.variants.end(),
                                       [](const ComparisonVariant& v) { return v.untuned; })));
      EXPECT_FALSE(c.levels.empty()) << entry.path();
      EXPECT_TRUE(fs::exists(options.out_dir / "fronts.png")) << entry.path();
      EXPECT_TRUE(syntune::result_set_is_intact(options.out_dir, "manifest.json"));
      continue;
    }
    const ComparisonResult r = run_comparison(spec, options);
    EXPECT_FALSE(r.interrupted);
    for (const std::string& note : r.report.notes) {
      EXPECT_EQ(note.find("skipped"), std::string::npos) << entry.path() << ": " << note;
    }
    // mu_surface_<k>.png per fuzzy variant k (channel 1's µ is type1 or it2), embedded in
    // report.html under its caption; none for the others
    const std::string html = read_text(options.out_dir / "report.html");
    int fuzzy = 0;
    for (std::size_t i = 0; i < spec.variants.size(); ++i) {
      const TuningSpec& ts = spec.variants[i].spec;
      const nlohmann::json mu = ts.experiment_with(ts.space.start_values())["controller"].value(
          "mu", nlohmann::json::object());
      const nlohmann::json& mu1 = mu.is_array() ? mu.at(0) : mu;
      const bool is_fuzzy = mu1.is_object() && mu1.value("type", "manual") != "manual";
      const std::string file = "mu_surface_" + std::to_string(i + 1) + ".png";
      EXPECT_EQ(fs::exists(options.out_dir / file), is_fuzzy) << entry.path() << ": " << file;
      const auto plot = std::find_if(r.report.plots.begin(), r.report.plots.end(),
                                     [&](const ComparisonPlot& p) { return p.file == file; });
      EXPECT_EQ(plot != r.report.plots.end(), is_fuzzy) << entry.path() << ": " << file;
      if (!is_fuzzy || plot == r.report.plots.end()) continue;
      ++fuzzy;
      EXPECT_NE(plot->title.find(spec.variants[i].name), std::string::npos) << plot->title;
      EXPECT_NE(html.find("<img alt=\"" + plot->title + "\" src=\"data:image/png;base64,"),
                std::string::npos)
          << entry.path() << ": " << file << " is not embedded in report.html";
    }
    if (entry.path().stem() == "arm_mu_variants") {
      EXPECT_GE(fuzzy, 2);
    }
    EXPECT_EQ(r.report.runs.size(),
              spec.variants.size() * 2 + static_cast<std::size_t>(std::count_if(
                                             spec.variants.begin(), spec.variants.end(),
                                             [](const ComparisonVariant& v) { return v.untuned; })))
        << entry.path();
    EXPECT_TRUE(fs::exists(options.out_dir / "report.html")) << entry.path();
  }
  EXPECT_GE(files, 2);
  fs::remove_all(dir);
}

TEST(CompareCli, SmokeModeThroughTheCommandLine) {
  const fs::path dir = fresh_dir("cli");
  const fs::path file = kSource / "experiments" / "compare" / "arm_mu_variants.json";
  const Outcome r = run_command(std::string("'") + SYNTUNE_BINARY + "' compare '" + file.string() +
                                    "' --smoke --no-plot -o '" + (dir / "out").string() + "'",
                                dir / "log");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("held-out cost"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir / "out" / "report.html"));
  // manifest.json vouches for every file of the study, the tuning runs under runs/ too
  EXPECT_TRUE(syntune::result_set_is_intact(dir / "out", "manifest.json"));
  const auto listed = [&] {
    return syntune::manifest_files(syntune::read_json_file(dir / "out" / "manifest.json"));
  };
  std::vector<std::string> files = listed();
  EXPECT_NE(std::find(files.begin(), files.end(), "report.html"), files.end());
  EXPECT_TRUE(std::any_of(files.begin(), files.end(), [](const std::string& f) {
    return f.rfind("runs/", 0) == 0 && fs::path(f).filename() == "summary.json";
  }));
  // an earlier study's run of a variant this one does not have goes, with its folders
  fs::create_directories(dir / "out" / "runs" / "gone" / "seed1");
  std::ofstream(dir / "out" / "runs" / "gone" / "seed1" / "gains.json") << "{}";
  nlohmann::json earlier = syntune::read_json_file(dir / "out" / "manifest.json");
  earlier["files"].push_back({{"file", "runs/gone/seed1/gains.json"}});
  std::ofstream(dir / "out" / "manifest.json") << earlier.dump();
  const Outcome again =
      run_command(std::string("'") + SYNTUNE_BINARY + "' compare '" + file.string() +
                      "' --smoke --no-plot -o '" + (dir / "out").string() + "'",
                  dir / "log");
  EXPECT_EQ(again.status, 0) << again.output;
  EXPECT_FALSE(fs::exists(dir / "out" / "runs" / "gone"));
  EXPECT_TRUE(syntune::result_set_is_intact(dir / "out", "manifest.json"));
  EXPECT_EQ(listed(), files);
  const Outcome bad =
      run_command(std::string("'") + SYNTUNE_BINARY + "' compare '" +
                      (dir / "missing.json").string() + "' -o '" + (dir / "out2").string() + "'",
                  dir / "log2");
  EXPECT_EQ(bad.status, 2) << bad.output;
  fs::remove_all(dir);
}

// What the terminal gets: the headline table one row per line, and names from the file
// (with an escape sequence and a line break) shown, not sent, and adding no line.
TEST(CompareCli, TheTableIsOneRowPerLineAndNamesAreShownNotSent) {
  const fs::path dir = fresh_dir("cli_names");
  const std::string tuning = (kSource / "experiments" / "robot2dof" / "tune_ntsmc.json").string();
  const std::string forged = "a\x1b[2Jb\nsyntune: forged";
  const nlohmann::json spec = {
      {"syntune_compare", 1},
      {"name", forged},
      {"variants",
       {{{"name", forged}, {"tuning", tuning}}, {{"name", "plain"}, {"tuning", tuning}}}},
      {"holdout", {{{"name", "m2x0.8"}, {"mismatch", {{"m2", 0.8}}}}}},
      {"budget", 20},
      {"seeds", 2}};
  std::ofstream(dir / "c.json") << spec.dump();
  const Outcome r =
      run_command(std::string("'") + SYNTUNE_BINARY + "' compare '" + (dir / "c.json").string() +
                      "' --smoke --no-plot -o '" + (dir / "out").string() + "'",
                  dir / "log");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find('\x1b'), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("\nsyntune: forged"), std::string::npos) << r.output;
  std::vector<std::string> lines;
  std::istringstream in(r.output);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  const auto starts = [&](const std::string& prefix) {
    return std::count_if(lines.begin(), lines.end(),
                         [&](const std::string& l) { return l.rfind(prefix, 0) == 0; });
  };
  EXPECT_EQ(starts("variant "), 1) << r.output;  // the table's header, then a row per variant
  EXPECT_EQ(starts("plain "), 1) << r.output;
  EXPECT_EQ(starts("a\\x1b[2Jb\\x0asyntune: forged "), 1) << r.output;
  // the columns are aligned as shown: every line of the table is as wide as its header
  // (its last column is right-aligned), the escaped name included
  const auto header = std::find_if(
      lines.begin(), lines.end(), [](const std::string& l) { return l.rfind("variant ", 0) == 0; });
  ASSERT_NE(header, lines.end());
  const auto shown_width = [](const std::string& l) {
    return std::count_if(l.begin(), l.end(), [](unsigned char c) { return (c & 0xC0) != 0x80; });
  };
  for (auto row = header + 1; row != lines.end() && row <= header + 2; ++row)
    EXPECT_EQ(shown_width(*row), shown_width(*header)) << *header << "\n" << *row;
  fs::remove_all(dir);
}

// The full arm comparison with its default budget: SYNTUNE_COMPARE_FULL=DIR to run it.
TEST(CompareRun, FullArmComparison) {
  const char* out = std::getenv("SYNTUNE_COMPARE_FULL");
  if (!out) GTEST_SKIP() << "set SYNTUNE_COMPARE_FULL=DIR to run the full arm comparison";
  const ComparisonSpec spec =
      load_comparison_file(kSource / "experiments" / "compare" / "arm_mu_variants.json");
  ComparisonOptions options;
  options.out_dir = out;
  options.progress = [](const std::string& v, std::uint64_t seed, int done, int total) {
    std::cerr << done << "/" << total << " " << v << " seed " << seed << "\n";
  };
  const ComparisonResult r = run_comparison(spec, options);
  std::cout << comparison_headline(r.report);
  for (const std::string& l : comparison_verdict(r.report)) std::cout << "- " << l << "\n";
  std::cout << "wall time " << r.report.seconds << " s\n";
}
