#pragma once
// The report of a comparison (`syntune compare`): report.md, report.html and the tables
// as CSV, written from a plain result struct. Nothing here runs a simulation, so the
// writer can be tested on a synthetic result.
//
//   report.html    one self-contained page: the settings, the plain-language verdict, the
//                  headline table, the per-channel tables, the pairwise table and every
//                  plot, embedded as a base64 data: URI (it opens offline)
//   report.md      the same text and tables; plots linked as files of the folder
//   summary.csv    one row per variant and figure: median, min, max, finite runs
//   runs.csv       one row per run (variant, seed) and figure: the value
//   ladder.csv     with a budget ladder: one row per variant, budget and seed, the
//                  training and held-out cost (the anytime curves)
//   pairwise.csv   one row per pair of variants and figure: the difference of the medians,
//                  the spread over the seeds, its 95 % bootstrap interval over seeds and
//                  scenarios (ci_low, ci_high; what decides where known), whether it exceeds it,
//                  and the outcome for A: better, worse, tie or not decided
//
// User text (names, descriptions, scenario names) is HTML-escaped in report.html, and
// quoted per RFC 4180 in the CSV files. The CSV files hold no timing, so two runs of the
// same comparison give the same files byte for byte.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "syntune/io/report_table.hpp"

namespace syntune::studies {

/// One compared figure. Every figure is better when lower.
struct ComparisonFigure {
  std::string key;      ///< machine name: "cost", "divergences", "rmse_e", ...
  std::string label;    ///< for people: "held-out cost", "RMSE e", ...
  std::string channel;  ///< the channel (output) name; empty for job-wide figures
  std::string unit;     ///< may be empty
};

/// One tuning run (a variant and a seed) or an untuned row's single evaluation.
struct ComparisonRun {
  std::size_t row = 0;     ///< index into ComparisonReport::rows
  std::uint64_t seed = 0;  ///< 0 for an untuned row
  /// One per figure. NaN: not available (e.g. the metrics of a diverged run); +inf: not
  /// reached (a convergence time when |e| never stays within the band).
  std::vector<double> values;
  double training_cost = 0.0;  ///< NaN for an untuned row
  long simulations = 0;        ///< spent by the tuning
  std::string folder;          ///< the run's folder, relative to the output folder
  /// The held-out scenarios' costs J_s and weights, in the order of the held-out set: what
  /// the bootstrap resamples. Empty when not known (then the row gets no interval).
  std::vector<double> scenario_costs{}, scenario_weights{};
  /// Per held-out scenario, its figures in the order of `figures` (J_s, diverged 0/1, then
  /// per channel its metrics; NaN where not available): what the bootstrap of the other
  /// figures resamples. `values` beyond the cost is their aggregate over every scenario.
  std::vector<std::vector<double>> scenario_figures{};
};

/// Median and spread of one figure over a row's runs (finite and +inf values; NaN ones
/// are left out and not counted).
struct ComparisonStat {
  double median = 0.0, min = 0.0, max = 0.0;
  int count = 0;  ///< runs with a value
  bool available() const { return count > 0; }
  double spread() const { return max - min; }
};

/// A variant, tuned over several seeds, or the untuned controller of a variant.
/// The aggregate of a variant's scenario costs with their weights (CostSpec::aggregate:
/// mean, max or CVaR); empty: the weighted mean.
using ScenarioAggregate =
    std::function<double(std::span<const double> costs, std::span<const double> weights)>;

struct ComparisonRow {
  std::string name;
  bool tuned = true;
  std::vector<ComparisonStat> stats;  ///< one per figure
  std::size_t best_run = 0;           ///< index into runs: the lowest training cost
  ScenarioAggregate aggregate{};
  /// The 95 % bootstrap interval of the median held-out cost (see kBootstrapReplicates);
  /// NaN when the runs carry no scenario costs.
  double cost_ci_low = NAN, cost_ci_high = NAN;
  /// The same interval for every figure (index 0 the cost's), NaN where none: a figure
  /// whose median is not finite, or whose runs carry no scenario figures.
  std::vector<std::pair<double, double>> intervals{};
};

/// The noise of the held-out cost comes from the tuning (the seeds) and from the scenarios
/// (the held-out draws). A replicate draws, with replacement, as many seed slots as there
/// are seeds and as many held-out scenarios as there are, the same draws for every row
/// (paired: seed k of every variant, and a common scenario set); each row's statistic is
/// the median over the drawn seeds of its aggregate over the drawn scenarios. The 2.5 %
/// and 97.5 % quantiles of 2000 replicates are the interval, of a row's median and of a
/// pair's difference. The generator (std::mt19937_64, seed kBootstrapSeed) and the
/// sequential loop make the intervals the same on every run and thread count.
inline constexpr int kBootstrapReplicates = 2000;
inline constexpr std::uint64_t kBootstrapSeed = 20261218;

/// Whether two rows differ on one figure by more than the noise: the difference of their
/// medians against the larger of their two spreads (max − min over the seeds).
/// Two medians differ by less than this share of the larger one: a tie (the report prints
/// four significant digits, so a smaller difference is not one a reader can see).
inline constexpr double kTieTolerance = 1e-3;

/// A difference of two medians weighed against the noise of the tuning: the larger of the
/// two rows' spreads (max − min) over the seeds.
enum class NoiseVerdict {
  tie,         ///< |difference| ≤ kTieTolerance · max(|median|): neither is better
  beyond,      ///< |difference| > spread > 0: the difference exceeds the measured noise
  within,      ///< |difference| ≤ spread (an unbounded spread included)
  unmeasured,  ///< spread 0: the seeds did not change the result, so there is no noise to
               ///< weigh the difference against; a difference is not evidence then
};
NoiseVerdict judge_difference(double difference, double spread, double a, double b);
const char* to_string(NoiseVerdict verdict);

struct ComparisonPair {
  std::size_t a = 0, b = 0, figure = 0;
  double difference = 0.0;  ///< median(a) − median(b); NaN when either is unavailable
  double spread = 0.0;
  NoiseVerdict verdict = NoiseVerdict::unmeasured;  ///< meaningless when difference is NaN
  /// The 95 % bootstrap interval of the difference; NaN where not known (a figure whose
  /// replicates are not finite, runs without scenario figures). Where it is known it
  /// decides the verdict (judge_interval) instead of the spread.
  double ci_low = NAN, ci_high = NAN;
  bool has_interval() const { return !std::isnan(ci_low) && !std::isnan(ci_high); }
};

/// A difference of medians judged by its bootstrap interval [low, high]: a tie when the
/// whole interval lies within ±kTieTolerance·max(|a|, |b|); not measured when neither
/// row's own interval has any width (the seeds and the scenarios changed nothing, so no
/// noise was resampled: `measured` false); else beyond the noise when it excludes 0 and
/// within it when it holds 0.
NoiseVerdict judge_interval(double low, double high, double a, double b, bool measured);

/// What a pair's verdict says of A against B (every figure is better when lower): better
/// or worse where the difference of the medians exceeds the noise, a tie within
/// kTieTolerance, and not decided where the noise covers the difference, was not measured
/// (spread 0), or a median is missing.
enum class PairOutcome { better, worse, tie, not_decided };
PairOutcome outcome_of(const ComparisonPair& pair);
const char* to_string(PairOutcome outcome);

/// The best tuned row on one figure, against the runner-up.
struct ComparisonWinner {
  std::size_t figure = 0;
  std::size_t row = 0, runner_up = 0;
  bool has_runner_up = false;
  double margin = 0.0;    ///< median(runner-up) − median(winner) ≥ 0
  double relative = 0.0;  ///< margin / |median(runner-up)|, NaN when that is 0 or inf
  double spread = 0.0;    ///< the larger of their spreads
  NoiseVerdict verdict = NoiseVerdict::unmeasured;
  /// The 95 % bootstrap interval of median(runner-up) − median(winner), where known.
  double ci_low = NAN, ci_high = NAN;
  bool tie() const { return verdict == NoiseVerdict::tie; }
};

/// One tuning run on a rung of the budget ladder (the comparison's budget is the top rung).
struct LadderRun {
  std::size_t row = 0;  ///< a tuned row
  long budget = 0;
  std::uint64_t seed = 0;
  double training_cost = NAN, holdout_cost = NAN;
};

/// A variant along the ladder: per rung, the medians over the seeds, and the flags read
/// off them at the top rung.
struct LadderCurve {
  std::size_t row = 0;
  std::vector<long> budgets;  ///< increasing; the last is the comparison's budget
  std::vector<ComparisonStat> training, holdout;  ///< one per budget
  /// The training median at the top rung is within kConvergedShare of the rung below's:
  /// more budget no longer buys training cost.
  bool converged = false;
  /// The held-out median at the top rung exceeds the lowest held-out median of a lower
  /// rung by more than kConvergedShare while the training median fell: more tuning fits
  /// the training set and loses on the held-out one.
  bool overfits = false;
};
/// A change of a median by less than this share is no change (converged, overfits).
inline constexpr double kConvergedShare = 0.01;

struct ComparisonPlot {
  std::string title;
  std::string file;  ///< a PNG in the output folder, relative to it
};

struct ComparisonReport {
  std::string name, description, source;
  long budget = 0;
  int seeds = 0;
  bool smoke = false;
  std::string smoke_note;  ///< what the smoke mode changed
  std::vector<std::string> channels;
  std::vector<std::string> output_units, input_units;  ///< per channel; "" when unknown
  std::vector<std::string> holdout;                    ///< the held-out scenarios' names
  std::vector<ComparisonFigure> figures;
  std::vector<ComparisonRow> rows;
  std::vector<ComparisonRun> runs;
  std::vector<ComparisonPair> pairs;      ///< filled by the statistics (comparison.hpp)
  std::vector<ComparisonWinner> winners;  ///< one per figure with a tuned value
  std::vector<LadderRun> ladder_runs;     ///< every rung's runs, the top rung's included
  std::vector<LadderCurve> ladder;        ///< one per tuned row; empty without a ladder
  std::vector<std::string> notes;         ///< differences between variants, skipped plots
  std::vector<ComparisonPlot> plots;
  double seconds = 0.0;  ///< wall time; only in report.md/html, never in the CSV files
};

/// The verdict in plain words: one sentence per figure (who wins, by how much, whether
/// it is within the noise), then the variants that win nothing.
std::vector<std::string> comparison_verdict(const ComparisonReport& report);

/// The headline table (held-out cost and each channel's RMSE e, median [min–max]) as
/// fixed-width text for the terminal; every cell (a variant's name, a unit or channel name
/// from the plant) is shown as terminal_safe_line shows it, and the columns are aligned as
/// shown.
std::string comparison_headline(const ComparisonReport& report);

/// Writes report.md, report.html, summary.csv, runs.csv and pairwise.csv into out_dir
/// (atomically, each). Plots are read from out_dir; a missing plot is reported in the
/// page as missing, never referenced.
/// @throws std::runtime_error if out_dir is not writable.
void write_comparison_report(const ComparisonReport& report, const std::filesystem::path& out_dir);

}  // namespace syntune::studies
