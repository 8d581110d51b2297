#pragma once
// What a tuning job found, as values (the model is Ceres' Solver::Summary): the searches
// as they ended, the start and tuned values, the costs on the training and held-out
// scenarios with every scenario run in full, the counts, the timing and the convergence
// log. A program that goes on with a job's result reads it here, never from a file; the
// job's files are written from it at the edge:
//
//   summary.json     summary_json(summary, nominal)
//   printed summary  summary.brief_report()  (`syntune tune`'s output)
//
// full_report() adds the per-scenario costs and each channel's RMSE, start against tuned.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/optimisers/nlopt_search.hpp"
#include "syntune/optimisers/portfolio.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/parameter_space.hpp"
#include "syntune/tuner/sensitivity.hpp"

namespace syntune::tuner {

/// How a job ended: it spent its budget (or its searches converged); the stop flag
/// (Ctrl-C, SIGTERM) cut it short; or its own optimiser.time_limit did. Both early ends
/// export the best gains so far and keep the checkpoint.
enum class TuningOutcome { completed, interrupted, time_limit };
const char* to_string(TuningOutcome outcome);

/// One search of the job as it ended: a global search (a racer or the continuation of
/// the race's winner), a polish, or the single search of the "single" pipeline.
struct StageSummary : optimisers::SearchTotals {
  std::string stage;  ///< "global", "polish" or "single"
  /// A polish: the candidate it started from (a search index, or the warm start) and
  /// that candidate's cost.
  bool polish_from_warm_start = false;
  std::size_t polish_from_search = 0;
  double polish_from_cost = NAN;
};

/// One tuned parameter: its path, range and scale, the start and the tuned value
/// (physical units).
struct TunedValue {
  std::string path;
  double start = 0.0, tuned = 0.0;
  double min = 0.0, max = 0.0;
  ParameterScale scale = ParameterScale::linear;
};

/// The aggregate costs (cost.hpp) of the start and the tuned values, every scenario run
/// in full; NaN on the held-out set when the job has none or the cost is not finite.
struct TuningCosts {
  double training = 0.0, start_training = 0.0;
  double holdout = NAN, start_holdout = NAN;
  double search_best = INFINITY;  ///< the searches' best (pruned values are bounds)
};

/// One improvement of a search's best cost: a row of convergence.csv.
struct ConvergencePoint {
  std::size_t search = 0;  ///< the search's index (the global searches, then the polishes)
  std::string label;       ///< its algorithm, or "polish k"
  long simulations = 0;    ///< what the search had spent at this point
  double best_cost = 0.0;
};

/// One requirement (requirement.hpp) on one scenario's full run, start and tuned values.
struct RequirementCheck {
  std::size_t requirement = 0;  ///< index into TuningSummary::requirements
  std::string set;              ///< "training" or "holdout"
  std::string scenario;
  double start = NAN, tuned = NAN;  ///< the figure's value
  double margin = NAN;              ///< tuned: ≥ 0 met
  bool met = false;                 ///< tuned, and the run did not diverge
  bool start_met = false;           ///< the same for the start
};

struct TuningSummary {
  std::string name;
  TuningOutcome outcome = TuningOutcome::completed;
  std::size_t training_scenarios = 0, holdout_scenarios = 0;
  long budget = 0;
  int threads = 0;

  std::vector<StageSummary> stages;
  /// "normalise": "start": each term's value at the start that divided its weight
  /// (cost_scaling.hpp); empty otherwise.
  std::vector<std::pair<std::string, double>> cost_scales;
  std::vector<TunedValue> parameters;
  TuningCosts cost;
  /// Every scenario in full (no pruning), tuned and start values.
  std::vector<ScenarioRun> training_runs, holdout_runs;
  std::vector<ScenarioRun> start_training_runs, start_holdout_runs;
  /// The tuning file's requirements and their checks on every scenario, in the order of
  /// the requirements, training then held-out.
  std::vector<Requirement> requirements;
  std::vector<RequirementCheck> requirement_checks;
  /// The tuned point under ±5 % drifts of each value (sensitivity.hpp); unset when the job
  /// was cut short.
  std::optional<Sensitivity> sensitivity;
  /// Whether the tuned values meet every hard requirement on every training scenario
  /// (and none diverged); true when there is no hard requirement.
  bool feasible() const { return feasible_on("training", true); }
  /// The same for the start values.
  bool start_feasible() const { return feasible_on("training", false); }
  /// The same on one set ("training", "holdout"), tuned or start values.
  bool feasible_on(const std::string& set, bool tuned) const;

  std::int64_t evaluations = 0;  ///< rows of evaluations.csv
  std::int64_t simulations = 0;  ///< what the budget counts
  std::int64_t pruned = 0, diverged = 0, failed = 0;
  long replayed_from_checkpoint = 0;
  double search_seconds = 0.0, seconds = 0.0;  ///< wall time of the searches, of the job
  /// Per stage of the job (the searches', then "report"), its wall and CPU time
  /// (utilisation over `threads`; the report's counts gnuplot's too, and can pass 100 %
  /// where the host has more cores than `threads`).
  std::vector<optimisers::StageTiming> timings;

  std::vector<ConvergencePoint> convergence;  ///< in the order of convergence.csv
  /// (search index, simulations it spent), in the order of the index; the start's
  /// evaluation (stage warm_start in evaluations.csv) belongs to no search.
  std::vector<std::pair<std::size_t, long>> search_simulations;
  /// The PNGs written, and why plots ("plots skipped: …") or the trace files ("trace files
  /// skipped: …") were not.
  std::vector<std::string> plots;
  /// Why the result may not be trusted as it stands: a budget small for the dimension
  /// (fewer than 50 evaluations per parameter), tuned values on a bound of their range or
  /// within 1 % of it (of the log range for a log-scaled value),
  /// no feasible point, a start that diverges, a tuned input that chatters more than the
  /// start's (TV(u) and ripple RMS both more than doubled), a 5 % drift that breaks a hard
  /// requirement.
  std::vector<std::string> warnings;

  std::vector<double> start_values() const;
  std::vector<double> tuned_values() const;

  /// The printed summary: the searches' table, the costs, the counts, the parameters.
  std::string brief_report() const;
  /// brief_report() and, per scenario, its cost and each channel's RMSE(e), start and
  /// tuned.
  std::string full_report() const;
};

/// How near `v.tuned` lies to a bound of its range, in the searches' coordinates (log10 for
/// a log-scaled value): "sits on its lower bound", "lies 0.036 % of its range from its
/// lower bound 1.01" (within 1 % of the range), "lies outside its range", or "" (farther
/// from both bounds, or not a number).
std::string bound_proximity(const TunedValue& v);

/// The summary's warnings (see TuningSummary::warnings), for an objective that runs
/// `simulations_per_evaluation` simulations per evaluation.
std::vector<std::string> result_warnings(const TuningSummary& summary,
                                         std::int64_t simulations_per_evaluation);

/// The checks of `requirements` on the runs of one set (start and tuned, in order).
std::vector<RequirementCheck> check_requirements(const std::vector<Requirement>& requirements,
                                                 const std::vector<ScenarioRun>& start,
                                                 const std::vector<ScenarioRun>& tuned,
                                                 const std::string& set);

/// The "requirements" entries of summary.json and gains.json: each requirement with its
/// checks.
nlohmann::json requirements_json(const TuningSummary& summary);

/// The "sensitivity" object of summary.json (null when the job was cut short): the drift,
/// the tuned cost and worst margins, and per drift the parameter, drift, value, clamped,
/// cost and worst margins (non-finite as null).
nlohmann::json sensitivity_json(const TuningSummary& summary);

/// summary.json: the summary with `nominal` (the nominal run as metrics.json writes its
/// status, end time and channels).
nlohmann::json summary_json(const TuningSummary& summary, const nlohmann::json& nominal);

/// The "scenarios" entries of summary.json and gains.json: name, set, weight, cost, status,
/// end time, reason and every channel's metrics (non-finite NMSE and no convergence time
/// as null).
nlohmann::json scenario_runs_json(const std::vector<ScenarioRun>& runs, const std::string& set);

/// The "stages" entries of summary.json and gains.json.
nlohmann::json stages_json(const std::vector<StageSummary>& stages);

/// The "stage_timings" entries of summary.json: stage, wall_seconds, cpu_seconds and
/// utilisation (CPU time over wall time × threads).
nlohmann::json timings_json(const TuningSummary& summary);

/// The "parameters" entries: path, value (tuned), start, min, max, scale.
nlohmann::json parameters_json(const std::vector<TunedValue>& parameters);

/// The keys every gains file of a job holds (gains_file.hpp's format): the versions, name,
/// plant and controller types, channels, the controller section of `tuned_doc`, the
/// parameters, how the job ran (seed, evaluations, simulations, interrupted), both source
/// documents, and an expression plant's identity. A tuning job and a Pareto job add their
/// own keys.
nlohmann::json gains_header(const TuningSpec& spec, const nlohmann::json& tuned_doc,
                            const std::vector<TunedValue>& parameters, std::uint64_t seed,
                            long evaluations, long simulations, bool interrupted,
                            const std::string& version);

/// The "cost" object: training, holdout, start_training, start_holdout, search_best
/// (non-finite values as null, training and start_training as they are).
nlohmann::json costs_json(const TuningCosts& cost);

}  // namespace syntune::tuner
