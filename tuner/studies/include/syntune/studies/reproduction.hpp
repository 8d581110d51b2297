#pragma once
// `syntune reproduce`: the paper's results, one reproduction file per table or figure
// (experiments/paper/*.json, "syntune_reproduce": 1), each run with the paper's printed
// gains and with gains tuned by syntune, into one report (experiment/reproduction_report.hpp).
//
// {
//   "syntune_reproduce": 1,
//   "title": "Table 3, Figs. 3-4: the arm, AFINTSC vs NTSMC", "paper": "Table 3, Figs. 3-4",
//   "description": "...",
//   "choices": ["settings the paper leaves unstated, as chosen here", ...],
//   "patch": {...},                    // merge patch applied to every row's experiment
//   "rows": [{"label": "AFINTSC",
//             "experiment": "../robot2dof/afintsc.json",   // relative to this file
//             "patch": {...} | [{...}, ...],               // merge patch(es), in order
//             "gains": "gains/arm_afintsc.gains.json",     // optional: the tuned gains
//             "paper": {"rmse_e": {"theta1": 0.0258, "theta2": 0.0039}}}],
//   "metrics": ["rmse_e", "total_variation", ...],         // the table's figures
//   "plots": [{"kind": "tracking" | "control" | "mu", "rows": ["AFINTSC", "NTSMC"],
//              "window": [t0, t1], "title": "Fig. 4"}],
//   "checks": [{"claim": "smoother", "kind": "lower", "metric": "total_variation",
//               "row": "AFINTSC", "than": "NTSMC", "gains": "paper" | "tuned" | "both",
//               "sweep": "γ"}],       // optional: a sensitivity check over a choice
//   "smoke": {"horizon": 1}             // the CI smoke mode: a short horizon
// }
//
// Metrics: rmse_e, rmse_de, rmse_dde (the RMSE of ë, from the trace by central
// differences of ė), nmse_percent, iae, effort, total_variation, hf_power_share,
// max_abs_u, convergence_time; the status, end time and reason of every run are always
// reported. A row's tuned run is the experiment with apply_gains(gains) and then the
// row's patches (so a patch that fixes µ, as Fig. 5 does, applies to the tuned gains too).
//
// Check kinds (each decides part of a claim):
//   lower         metric(row) < 0.99·metric(than) on every channel (1 % is the least difference)
//   lowest        metric(row) < 0.99·metric(r) for every r in "among", on every channel
//   growth_lower  rows [first, last] vs than [first, last]: the metric grows less from first to
//                 last on every channel (a run that diverges counts as +inf)
//   spread        over "among", max/min of the metric ≥ "ratio" (default 1.5) on some channel
//   converges     every run in "rows" completes and every channel enters its band for good
//   completes     every run in "rows" completes: none diverges (the law does not break down)
// A comparative check (the first four) whose runs all failed (diverged, NMSE above 100 % on
// a channel, at the plant's end stop) is inconclusive; one that compares with a run that
// did not complete is not decided. converges and completes ask about each run alone, so a
// failed run fails them.
// Claims: see claim_texts(). Each claim is decided twice by one rule, on its checks with
// the paper's gains and on those with the tuned gains (ReproductionClaim): holds if every
// decided check holds, does not hold if one fails, cannot be checked if none was decided.
// A check with "sweep" repeats a check with one unstated choice varied (rows with another
// γ, η or noise bound): it is counted apart, "the sweep over γ: k of m held", so a reader
// sees whether the verdict rests on the choice, and it decides neither verdict.
// finite_time is always "cannot be checked": a simulation shows entry into a band, not
// finite-time arithmetic. A run that diverges counts as +inf in every check.
//
// Tuned gains are shipped next to the reproduction files: gains/NAME.gains.json is the
// gains.json of `syntune tune gains/tune_NAME.json`. With `retune`, each tuning file that a
// selected reproduction needs is run again (into <out>/retune/NAME/) and its gains used.
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/studies/reproduction_report.hpp"
#include "syntune/tuner/tuning_job.hpp"

namespace syntune::studies {

constexpr int kReproduceFormat = 1;

struct ReproductionRowSpec {
  std::string label;
  std::filesystem::path experiment;  ///< resolved against the reproduction file's folder
  nlohmann::json experiment_document;
  std::vector<nlohmann::json> patches;         ///< file patch first, then the row's
  std::optional<std::filesystem::path> gains;  ///< resolved path of a gains file
  /// metric -> channel name -> the value printed in the paper.
  nlohmann::json paper = nlohmann::json::object();
};

struct ReproductionPlotSpec {
  std::string kind;               ///< tracking | control | mu
  std::vector<std::size_t> rows;  ///< indices into rows; every row when the file gives none
  std::optional<std::pair<double, double>> window;  ///< the x range [t0, t1]
  std::string title;
};

struct ReproductionCheckSpec {
  std::string claim, kind, metric, gains = "both";
  /// Non-empty: the unstated choice this check varies (a sensitivity sweep, e.g. "γ"). Its
  /// outcome is reported beside the claim's verdicts and does not decide them.
  std::string sweep;
  std::vector<std::size_t> rows, than;  ///< kind-dependent (see the header comment)
  double ratio = 1.5;
};

struct ReproductionSpec {
  std::string name;  ///< the file's stem: the section id
  std::string source;
  std::string title, paper_ref, description;
  std::vector<std::string> choices;
  std::vector<ReproductionRowSpec> rows;
  std::vector<std::string> metrics;
  std::vector<ReproductionPlotSpec> plots;
  std::vector<ReproductionCheckSpec> checks;
  double smoke_horizon = 1.0;
};

/// @throws InputError naming the file and the key for any invalid content (an unknown key,
/// a row label used twice, a plot or check naming an unknown row, an unknown metric, a
/// referenced experiment or gains file that cannot be read).
ReproductionSpec load_reproduction(const nlohmann::json& document, const std::string& source,
                                   const std::filesystem::path& dir);
ReproductionSpec load_reproduction_file(const std::filesystem::path& path);

/// The reproduction files of a folder (its *.json files with "syntune_reproduce"), sorted.
std::vector<std::filesystem::path> reproduction_files(const std::filesystem::path& folder);

/// The tuning file that produced a shipped gains file: gains/NAME.gains.json ->
/// gains/tune_NAME.json.
std::filesystem::path tuning_file_for(const std::filesystem::path& gains_file);

struct ClaimText {
  std::string id, text;
};
/// The paper's claims, in report order.
const std::vector<ClaimText>& claim_texts();

struct ReproductionOptions {
  std::filesystem::path out_dir = "out-reproduce";
  bool smoke = false;
  bool retune = false;
  bool plots = true;
  int threads = 0;  ///< 0: every core
  const std::atomic<bool>* stop = nullptr;
  /// Called as sections finish (from the calling thread).
  std::function<void(const std::string& what)> progress;
  /// Where the re-tuning jobs' evaluations run (TuningJobOptions::evaluator_for, e.g. the
  /// workers of an MPI job) and the threads they need at least; empty: this machine.
  tuner::EvaluatorFactory evaluator_for;
  int min_threads = 0;
};

struct ReproductionResult {
  ReproductionReport report;
  bool interrupted = false;
  int diverged_runs = 0;
};

/// Runs every spec (paper gains and tuned gains), renders the plots, writes the report.
/// @throws InputError for bad input; std::runtime_error for an unwritable folder.
ReproductionResult run_reproduction(const std::vector<ReproductionSpec>& specs,
                                    const ReproductionOptions& options);

}  // namespace syntune::studies
