#pragma once
// A comparison ("syntune_compare": 1): several tuning variants over the same plant, each
// tuned with the same budget and seeds 1..K, then every tuned controller evaluated on the
// same held-out scenarios, none of which any variant was tuned on.
//
// {
//   "syntune_compare": 1, "name": "arm-mu-variants", "description": "...",
//   "variants": [{"name": "afintsc-it2", "tuning": "../robot2dof/tune_afintsc.json"},
//                {"name": "synergetic", "tuning": {...an inline tuning document...}}],
//   "holdout": [{"name": "zeta10", "disturbance": {...}}, ...],   // replaces each variant's
//   "budget": 400,          // simulations per variant and seed (default 400)
//   "ladder": [40, 120],    // optional: lower budgets, each below "budget", at which every
//                           // variant and seed is tuned again (the budget ladder: anytime
//                           // curves, convergence and overfitting flags; comparison_report.hpp)
//   "seeds": 5,             // tuning runs per variant: seeds 1..seeds (default 5)
//   "threads": 0,           // per tuning job; 0: every core
//   "untuned": ["afintsc-it2"] | true | false,   // untuned rows (default: none): the
//                           // tuning's start values, i.e. the base experiment's gains
//   "smoke": {"horizon": 1, "budget": 20, "seeds": 2}   // used with --smoke (these defaults)
//   "pareto": {"objectives": [...], "levels": [1, 2], "level_count": 5}   // optional: a
//                           // comparison of fronts (pareto_comparison.hpp): every variant
//                           // runs as a Pareto job with these 2 objectives, and the tables
//                           // compare objective 1 at equal levels of objective 2
// }
//
// A variant's tuning file is read as written, with its `holdout` replaced by the
// comparison's and, in smoke mode, `experiment_patch.scenario.horizon` set. Its optimiser
// keeps its pipeline; budget, seed and threads are the comparison's. Every variant must
// tune the same plant type with the same channel count; differences in the training
// scenarios, the cost or the pipeline are allowed (a comparison of optimisers is a
// comparison too) and listed in the report's notes.
//
// The jobs run one after another, each with the same thread count, and each job is
// bit-identical whatever its thread count (tuning_job.hpp): the tables do not depend on
// --threads.
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/studies/comparison_report.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::studies {

struct ComparisonVariant {
  std::string name;
  tuner::TuningSpec spec;  ///< holdout, budget, seed-independent settings already applied
  bool untuned = false;
};

struct SmokeSettings {
  double horizon = 1.0;  ///< s
  long budget = 20;
  int seeds = 2;
};

struct ComparisonSpec {
  std::string source;
  std::string name;
  std::string description;
  nlohmann::json document;
  std::vector<ComparisonVariant> variants;
  std::vector<tuner::ScenarioSpec> holdout;
  long budget = 400;
  /// The lower rungs of the budget ladder, increasing, each below `budget` (empty: none).
  /// Smoke mode and a --budget at or below a rung drop the rungs not below the budget.
  std::vector<long> ladder;
  std::string budget_key =
      "budget";  ///< what set the budget (messages): budget, smoke.budget, --budget
  int seeds = 5;
  int threads = 0;
  bool smoke = false;
  SmokeSettings smoke_settings;
  std::vector<std::string> notes;  ///< differences between the variants
  /// "pareto": the levels of objective 2 at which objective 1 is compared (empty: from the
  /// fronts), and how many such levels to take from the fronts
  bool pareto = false;
  std::vector<double> pareto_levels;
  int pareto_level_count = 5;
};

/// Command-line overrides, applied on top of the file (and of its smoke settings).
struct ComparisonOverrides {
  std::optional<long> budget;
  std::optional<int> seeds;
  std::optional<int> threads;
  bool smoke = false;
};

/// @throws InputError (file, key, allowed range) for invalid content, a variant's bad
/// tuning file, or variants over different plants.
ComparisonSpec load_comparison(const nlohmann::json& document, const std::string& source,
                               const std::filesystem::path& directory,
                               const ComparisonOverrides& overrides = {});
ComparisonSpec load_comparison_file(const std::filesystem::path& path,
                                    const ComparisonOverrides& overrides = {});

struct ComparisonOptions {
  std::filesystem::path out_dir = "out";
  bool plots = true;
  const std::atomic<bool>* stop = nullptr;
  /// After each tuning run: (variant, seed, runs done, runs in all).
  std::function<void(const std::string&, std::uint64_t, int, int)> progress;
  std::string syntune_version = "0.1.0";
  /// Where each tuning run's evaluations run (TuningJobOptions::evaluator_for, e.g. the
  /// workers of an MPI job) and the threads it needs at least; empty: this machine.
  tuner::EvaluatorFactory evaluator_for;
  int min_threads = 0;
};

struct ComparisonResult {
  ComparisonReport report;
  bool interrupted = false;
};

/// Runs every variant and seed into out_dir/runs/<variant>/seed<k>/ (tuning_job.hpp), the
/// untuned rows, the statistics, the plots and the report (comparison_report.hpp).
/// With plots, each variant k (1-based) whose channel-1 µ is fuzzy (type1/it2) also gets
/// mu_surface_<k>.png: µ(|e|, |ė|) of its start values beside its best run's, 41 × 41 over
/// [0, scale·universe_max] per input (the larger of the two schedules', so both panels share
/// their axes), heat maps with one colour range.
/// @throws InputError for bad input; std::runtime_error for an unwritable output folder.
ComparisonResult run_comparison(const ComparisonSpec& spec, const ComparisonOptions& options);

// ---- statistics ------------------------------------------------------------------------

/// Median (mean of the two middle values for an even count), min and max of the values
/// that are not NaN (+inf counts, as the largest).
ComparisonStat statistic(std::span<const double> values);

/// Fills report.rows[*].stats, best_run, report.pairs (every pair of rows, every figure)
/// and report.winners (per figure, among the tuned rows, or all rows if none is tuned)
/// from report.runs.
void compute_statistics(ComparisonReport& report);

}  // namespace syntune::studies
