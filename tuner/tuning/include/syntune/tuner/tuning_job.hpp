#pragma once
// A whole tuning job: the portfolio (portfolio.hpp) on the training scenarios, then the
// best and the start evaluated in full on the training and held-out scenarios, and the
// files of the output folder:
//
//   evaluations.csv        every evaluation: stage, search, algorithm, sequence, the
//                          parameters (physical units), cost, status; sorted by (search,
//                          sequence), so the file does not depend on the thread count
//   convergence.csv/.png   best cost against simulations, per search
//   trace_start.csv, trace_tuned.csv, tracking_*.png, control.png   nominal runs
//   gains.json             the tuned controller (gains_file.hpp)
//   tuned_experiment.json  the resolved base experiment with the tuned controller
//   base_experiment.json   the base experiment (patch applied), for `simulate --gains`
//   summary.json           stages, stop reasons, costs, per-scenario metrics, timing
//   checkpoint.json        while running and when interrupted: for --resume
//
// Interrupts: when *stop becomes true every search stops at its next evaluation; the
// best so far is exported as above and the outcome is `interrupted`. Resume: the
// checkpoint holds every (z, prune bound) → Evaluation the job has computed; a resumed
// job runs the same searches with the same seeds and answers those calls from the
// checkpoint (the objective is a pure function), so it follows the same path and ends
// where the uninterrupted job ends. Files are written atomically (write then rename);
// summary.json is written last, so a folder with summary.json holds a complete set.
#include <atomic>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::tuner {

struct TuningProgress {
  std::string stage;  ///< "global", "polish", "report"
  long simulations = 0;
  long budget = 0;
  double best_cost = INFINITY;
  double elapsed = 0.0;  ///< s
};

struct TuningJobOptions {
  std::filesystem::path out_dir = "out";
  /// A folder with the checkpoint.json of an earlier run of the same job.
  std::optional<std::filesystem::path> resume_dir;
  const std::atomic<bool>* stop = nullptr;
  /// Called at most every `progress_interval` s (from any thread, never concurrently).
  std::function<void(const TuningProgress&)> progress;
  double progress_interval = 0.5;
  double checkpoint_interval = 3.0;  ///< s
  bool plots = true;
  std::string syntune_version = "0.1.0";
};

enum class TuningOutcome { completed, interrupted };

/// One improvement of a search's best cost: a row of convergence.csv.
struct ConvergencePoint {
  std::size_t search = 0;  ///< the search's index (the global searches, then the polishes)
  std::string label;       ///< its algorithm, or "polish k"
  long simulations = 0;    ///< what the search had spent at this point
  double best_cost = 0.0;
};

struct TuningJobResult {
  TuningOutcome outcome = TuningOutcome::completed;
  nlohmann::json summary;        ///< the content of summary.json
  std::string report;            ///< the printed summary (BriefReport-like)
  long resumed_evaluations = 0;  ///< answered from the checkpoint

  // The same results as values, for a program (or a study) that goes on with them: no
  // caller needs to read back a file the job wrote.
  std::vector<double> start_values, tuned_values;  ///< physical, one per parameter
  double training_cost = 0.0, start_training_cost = 0.0;
  /// On the held-out scenarios; NaN when there are none or the cost is not finite.
  double holdout_cost = NAN, start_holdout_cost = NAN;
  long simulations = 0;                    ///< spent by the searches
  std::vector<ScenarioRun> training_runs;  ///< the tuned values, every scenario in full
  std::vector<ScenarioRun> holdout_runs;
  std::vector<ConvergencePoint> convergence;  ///< in the order of convergence.csv
  /// (search index, simulations it spent), in the order of the index; the start's
  /// evaluation (stage warm_start in evaluations.csv) belongs to no search.
  std::vector<std::pair<std::size_t, long>> search_simulations;
};

/// @throws InputError for a bad resume folder; std::runtime_error for unwritable output.
TuningJobResult run_tuning_job(const TuningSpec& spec, const TuningJobOptions& options);

}  // namespace syntune::tuner
