#pragma once
// A whole tuning job: the portfolio (portfolio.hpp) on the training scenarios, then the
// best and the start evaluated in full on the training and held-out scenarios, and the
// files of the output folder:
//
//   evaluations.csv        every evaluation: stage, search, algorithm, sequence, the
//                          parameters (physical units), cost, status; sorted by (search,
//                          sequence), so the file does not depend on the thread count
//   convergence.csv/.png   best cost against simulations, per search (convergence.gnuplot)
//   trace_start.csv, trace_tuned.csv, tracking_*.png, control.png   nominal runs
//                          (tuning.gnuplot: each curve inline, on its line envelope)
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
//
// Threads: normalising the cost at the start, the searches, and the report stage after
// them (the start and the tuned values, each report's scenarios, the two nominal runs, the
// sensitivity's drifts) run on at most `threads` TBB workers, and every number is the same
// for any count. From two threads on, the two plots are drawn as soon as the nominal runs
// end, while the report's other runs and the sensitivity go on, by two gnuplot processes
// beside the workers (each waited for by a thread of its own).
#include <atomic>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "syntune/optimisers/objective.hpp"
#include "syntune/tuner/simulation_interrupt.hpp"
#include "syntune/tuner/tuning_spec.hpp"
#include "syntune/tuner/tuning_summary.hpp"

namespace syntune::tuner {

struct TuningProgress {
  std::string stage;  ///< "global", "polish", "report"
  long simulations = 0;
  long budget = 0;
  double best_cost = INFINITY;
  double elapsed = 0.0;  ///< s
};

/// Makes, for one job, what its searches evaluate in place of `training` (the job's own
/// training objective, which it must equal point for point; its sizes are checked). Once
/// `interrupt` (the job's stop flag and deadline) fires, the evaluator ends the evaluations in
/// flight and answers Evaluation::interrupted, as `training` would. A Pareto job
/// (run_pareto_job) asks it for an evaluator of its ParetoObjective carried as residuals
/// (optimisers/vector_through_residuals.hpp).
using EvaluatorFactory = std::function<std::shared_ptr<const optimisers::Objective>(
    const TuningSpec& spec, const optimisers::Objective& training,
    const SimulationInterrupt& interrupt)>;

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
  /// Where the searches' evaluations run: an evaluator of the job's training objective
  /// that computes the same costs elsewhere (an MPI job's workers, see
  /// syntune/distributed/), made for each job; empty: the training objective itself.
  EvaluatorFactory evaluator_for;
  /// At least this many threads for the searches (a call to a remote evaluator waits
  /// without computing: one thread per MPI worker keeps every worker busy).
  int min_threads = 0;
};

/// The FNV-1a 64 hash (16 hex digits) of what the job's objectives compute: the resolved
/// base experiment, the parameter space (paths, bounds, scales, a warm start's exact
/// points), the cost section, the requirements, and
/// every training and held-out scenario as the loader resolved it. Two specs with the
/// same hash give the same cost for every point (what the ranks of an MPI job check).
std::string tuning_objective_hash(const TuningSpec& spec);

/// The FNV-1a 64 hash of the resolved tuning problem: the objective's hash and the start
/// (a warm start's values included). A change to any file the job reads that changes what
/// it tunes changes the hash.
std::string tuning_problem_hash(const TuningSpec& spec);

/// What must match for a checkpoint of `spec`'s job to be resumed: the resolved problem's
/// hash, the tuning and base documents and every optimiser setting that decides the
/// searches (the checkpoint's "job").
nlohmann::json tuning_job_identity(const TuningSpec& spec);

struct TuningJobResult {
  TuningOutcome outcome = TuningOutcome::completed;
  /// Everything the job found, as values; summary.json is summary_json(summary, …).
  TuningSummary summary;
  std::string report;  ///< summary.brief_report(): the printed summary
  /// The gains document the job exported (what gains.json holds), for a caller that goes
  /// on with it (apply_gains) without reading the file back.
  nlohmann::json gains;
  long resumed_evaluations = 0;  ///< answered from the checkpoint
};

/// The TBB workers `spec`'s job runs on (a tuning or a Pareto job, and the reports beside
/// them): the tuning file's optimiser.threads (0: every core), and at least `min_threads`
/// (TuningJobOptions::min_threads).
int tuning_job_threads(const TuningSpec& spec, int min_threads);

/// @throws InputError for a bad resume folder; std::runtime_error for unwritable output.
TuningJobResult run_tuning_job(const TuningSpec& spec, const TuningJobOptions& options);

}  // namespace syntune::tuner
