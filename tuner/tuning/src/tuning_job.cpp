#include "syntune/tuner/tuning_job.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_invoke.h>
#include <tbb/task_group.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <future>
#include <iomanip>
#include <map>
#include <mutex>
#include <optional>
#include <sstream>
#include <system_error>
#include <unordered_map>
#include <unordered_set>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/run_report.hpp"
#include "syntune/experiment/trace_csv.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/csv.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/optimisers/local_backend.hpp"
#include "syntune/optimisers/portfolio.hpp"
#include "syntune/optimisers/stop_reason.hpp"
#include "syntune/tuner/checkpoint.hpp"
#include "syntune/tuner/cost_scaling.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_plots.hpp"

#include "checkpoint_input.hpp"
#include "report_text.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Seconds = std::chrono::duration<double>;

}  // namespace

std::string tuning_objective_hash(const TuningSpec& spec) {
  json space = json::array();
  for (const TunedParameter& p : spec.space.parameters()) {
    space.push_back({p.path, p.min, p.max, p.scale == ParameterScale::log ? "log" : "linear"});
  }
  const auto resolved = [&](const std::vector<ScenarioSpec>& list) {
    json out = json::array();
    for (const ScenarioSpec& s : list) {
      out.push_back({s.name, s.weight, spec.load(spec.scenario_document(s), s.name).resolved});
    }
    return out;
  };
  const json objective = {{"base", spec.resolved},
                          {"space", space},
                          {"cost", spec.document.value("cost", json::object())},
                          {"requirements", spec.document.value("requirements", json::array())},
                          {"objectives", spec.document.value("objectives", json::array())},
                          // a warm start's values are exact points of the space (a log
                          // scale maps back to them bit for bit)
                          {"exact_points", spec.warm_start ? json(*spec.warm_start) : json()},
                          {"training", resolved(spec.scenarios)},
                          {"holdout", resolved(spec.holdout)}};
  return fnv1a64_hex(objective.dump());
}

std::string tuning_problem_hash(const TuningSpec& spec) {
  const json problem = {{"objective", tuning_objective_hash(spec)},
                        {"start", spec.warm_start ? *spec.warm_start : spec.space.start_values()}};
  return fnv1a64_hex(problem.dump());
}

json tuning_job_identity(const TuningSpec& spec) {
  const OptimiserSpec& opt = spec.optimiser;
  const PortfolioOptions& po = opt.portfolio;
  return {{"problem_fnv1a64", tuning_problem_hash(spec)},
          {"tuning", spec.document},
          {"base", spec.base},
          {"budget", po.budget},
          {"seed", po.seed},
          {"pipeline", opt.pipeline},
          {"algorithm", opt.algorithm},
          {"global", po.global_algorithms},
          {"seeds", po.seeds_per_algorithm},
          {"share", po.global_share},
          {"population_share", po.population_share},
          {"direct_stalls_at", po.direct_stalls_at},
          {"direct_max_parameters", po.direct_max_parameters},
          {"polish_algorithm", po.polish_algorithm},
          {"polish_step_jitter", po.polish_step_jitter},
          {"race", po.race_share},
          {"polish", po.polish_count},
          {"pruning", po.pruning}};
}

namespace {

PortfolioOptions portfolio_options(const TuningSpec& spec, Clock::time_point t0,
                                   const std::atomic<bool>* stop) {
  const OptimiserSpec& opt = spec.optimiser;
  PortfolioOptions po = opt.portfolio;
  if (opt.time_limit > 0) {
    po.deadline = t0 + std::chrono::duration_cast<Clock::duration>(Seconds(opt.time_limit));
  }
  po.stop = stop;
  // the start (the experiment's values, or a warm start's) is always a candidate, so a
  // job never returns gains worse than those it started from
  po.start = spec.space.to_internal(spec.warm_start ? *spec.warm_start : spec.space.start_values());
  return po;
}

// The observer of every evaluation: the trial log, the progress line and the periodic
// checkpoint written from the log. Called from several threads at once.
class JobRecorder {
 public:
  /// `carried`: the entries of the checkpoint this job resumes from.
  JobRecorder(const TuningJobOptions& options, json identity, long budget, std::size_t global_count,
              Clock::time_point t0, const std::vector<Trial>& carried)
      : options_(options),
        identity_(std::move(identity)),
        budget_(budget),
        global_count_(global_count),
        t0_(t0),
        carried_(carried),
        last_checkpoint_(Clock::now()) {}

  void observe(const EvaluationRecord& r) {
    // a continued search replays its race from memory: those calls ran no simulation
    // and are in the log already under the race's search
    if (!Trial::is_trial(r)) return;
    std::lock_guard guard(mutex_);
    trials_.push_back(Trial::from(r));
    simulations_ += r.evaluation.simulations;
    if (r.evaluation.status != EvaluationStatus::pruned) best_ = std::min(best_, r.evaluation.cost);
    if (r.search_index != Candidate::warm_start && r.search_index >= global_count_) {
      stage_ = "polish";
    }
    progress(false);
    if (Seconds(Clock::now() - last_checkpoint_).count() >= options_.checkpoint_interval) {
      last_checkpoint_ = Clock::now();
      write_checkpoint();
    }
  }
  // While the searches run, under the mutex (from observe); after them, from the one thread.
  // The entries of the resumed checkpoint that this run has not reached yet stay in it: a
  // resume interrupted before it replays them all (on another thread count the chains reach
  // their points in another order) loses none of the work it resumed.
  void write_checkpoint() const {
    std::vector<Trial> entries = trials_;
    std::unordered_set<std::string> written;
    for (const Trial& t : trials_) written.insert(evaluation_key(t.z, t.prune_above));
    for (const Trial& t : carried_) {
      if (!written.count(evaluation_key(t.z, t.prune_above))) entries.push_back(t);
    }
    write_file_atomically(options_.out_dir / "checkpoint.json",
                          checkpoint_json(identity_, entries).dump() + "\n");
  }
  void enter_report_stage() {
    std::lock_guard guard(mutex_);
    stage_ = "report";
    progress(true);
  }
  // after the searches: no other thread calls any more
  std::vector<Trial>& trials() { return trials_; }
  long simulations() const { return simulations_; }

 private:
  void progress(bool force) {
    if (!options_.progress) return;
    const auto now = Clock::now();
    if (!force && Seconds(now - last_progress_).count() < options_.progress_interval) return;
    last_progress_ = now;
    options_.progress({stage_, simulations_, budget_, best_, Seconds(now - t0_).count()});
  }

  const TuningJobOptions& options_;
  const json identity_;
  const long budget_;
  const std::size_t global_count_;
  const Clock::time_point t0_;
  const std::vector<Trial>& carried_;
  std::mutex mutex_;
  std::vector<Trial> trials_;
  long simulations_ = 0;
  double best_ = INFINITY;
  std::string stage_ = "global";
  Clock::time_point last_progress_ = Clock::now() - std::chrono::hours(1);
  Clock::time_point last_checkpoint_;
};

StageSummary stage_summary(const SearchOutcome& o, const std::string& stage) {
  StageSummary s;
  static_cast<SearchTotals&>(s) = o;
  s.stage = stage;
  return s;
}

// What the searches found.
struct SearchStages {
  std::vector<StageSummary> stages;
  std::vector<double> best_z;
  double best_cost = INFINITY;
  bool interrupted = false;
  std::vector<std::string> algorithm_of;  // per global search index
  std::vector<StageTiming> timings;
};

SearchStages run_searches(const TuningSpec& spec, const Objective& objective,
                          const PortfolioOptions& po, std::size_t global_count) {
  LocalBackend backend;
  SearchStages out;
  out.algorithm_of.resize(global_count);
  try {
    if (spec.optimiser.pipeline == "single") {
      const StageClock clock;
      const NloptSearchResult r =
          run_single_algorithm(objective, backend, spec.optimiser.algorithm, po);
      out.timings.push_back(clock.stop("single"));
      out.stages.push_back(stage_summary(r, "single"));
      out.best_z = r.best_z;
      out.best_cost = r.best_cost;
      out.interrupted = r.stop_reason.from_outside();
      out.algorithm_of[0] = r.algorithm;
      return out;
    }
    const PortfolioResult r = run_portfolio(objective, backend, po);
    // what ran (the plan the job made beforehand assumed the start cost a full evaluation)
    out.algorithm_of.assign(r.global.size(), std::string());
    for (const NloptSearchResult& g : r.global) {
      out.stages.push_back(stage_summary(g, "global"));
      if (g.search_index < out.algorithm_of.size()) out.algorithm_of[g.search_index] = g.algorithm;
    }
    for (const PolishRun& p : r.polish) {
      StageSummary s = stage_summary(p.outcome(), "polish");
      s.polish_from_warm_start = p.candidate.search_index == Candidate::warm_start;
      s.polish_from_search = p.candidate.search_index;
      s.polish_from_cost = p.candidate.cost;
      out.stages.push_back(std::move(s));
    }
    out.best_z = r.best_z;
    out.best_cost = r.best_cost;
    out.interrupted = r.interrupted;
    out.timings = r.timings;
  } catch (const std::invalid_argument& e) {
    throw InputError(Location(spec.source, "optimiser"), e.what());
  }
  return out;
}

// The evaluations and their pruned, failed and diverged counts.
void count_trials(const std::vector<Trial>& trials, TuningSummary& summary) {
  for (const Trial& r : trials) {
    summary.pruned += r.evaluation.status == EvaluationStatus::pruned;
    summary.failed += r.evaluation.status == EvaluationStatus::failed;
    summary.diverged += r.evaluation.status == EvaluationStatus::diverged;
  }
  summary.evaluations = static_cast<std::int64_t>(trials.size());
}

// The convergence log, from the sorted trials: per search, each improvement of its best
// exact cost with the simulations it had spent by then.
std::vector<ConvergencePoint> convergence_log(const std::vector<Trial>& trials,
                                              const SearchStages& searches) {
  const std::size_t global_count = searches.algorithm_of.size();
  std::vector<ConvergencePoint> log;
  std::unordered_map<std::size_t, std::pair<std::int64_t, double>> state;
  for (const Trial& r : trials) {
    if (r.search == Candidate::warm_start) continue;
    auto [it, fresh] = state.try_emplace(r.search, 0, INFINITY);
    it->second.first += r.evaluation.simulations;
    if (r.evaluation.status != EvaluationStatus::pruned && r.evaluation.cost < it->second.second) {
      it->second.second = r.evaluation.cost;
      const bool global = r.search < global_count;
      const std::string label = global ? searches.algorithm_of[r.search]
                                       : "polish " + std::to_string(r.search - global_count + 1);
      log.push_back({r.search, label, static_cast<long>(it->second.first), r.evaluation.cost});
    }
  }
  return log;
}

// evaluations.csv: every trial, in the order of the sorted log.
void write_evaluations(ResultSet& set, const TuningSpec& spec, const std::vector<Trial>& trials,
                       const SearchStages& searches) {
  const std::size_t global_count = searches.algorithm_of.size();
  std::ostringstream csv;
  csv << "stage,search,algorithm,sequence";
  for (const TunedParameter& p : spec.space.parameters()) csv << "," << csv_text(p.path);
  csv << ",cost,status\n";
  for (const Trial& r : trials) {
    const bool warm = r.search == Candidate::warm_start;
    const bool global = !warm && r.search < global_count;
    csv << (warm     ? "warm_start"
            : global ? "global"
                     : "polish")
        << "," << (warm ? std::string("-") : std::to_string(r.search)) << ","
        << (global ? searches.algorithm_of[r.search]
            : warm ? std::string("-")
                   : std::string("polish"))
        << "," << r.sequence;
    for (double v : spec.space.to_physical(r.z)) csv << "," << report_text::exact_number(v);
    csv << "," << report_text::exact_number(r.evaluation.cost) << ","
        << to_string(r.evaluation.status) << "\n";
  }
  set.write("evaluations.csv", csv.str());
}

// convergence.csv: the convergence log, one row per point.
void write_convergence(ResultSet& set, const std::vector<ConvergencePoint>& log) {
  std::ostringstream csv;
  csv << "search,label,simulations,best_cost\n";
  for (const ConvergencePoint& p : log) {
    csv << p.search << "," << csv_text(p.label) << "," << p.simulations << ","
        << report_text::exact_number(p.best_cost) << "\n";
  }
  set.write("convergence.csv", csv.str());
}

// The start and the tuned values with their bounds (no simulation).
void list_parameters(const TuningSpec& spec, const std::vector<double>& best_z,
                     TuningSummary& summary) {
  const std::vector<double> start_values =
      spec.warm_start ? *spec.warm_start : spec.space.start_values();
  const std::vector<double> tuned_values =
      best_z.empty() ? start_values : spec.space.to_physical(best_z);
  for (std::size_t i = 0; i < spec.space.size(); ++i) {
    const TunedParameter& p = spec.space.parameters()[i];
    summary.parameters.push_back({p.path, start_values[i], tuned_values[i], p.min, p.max, p.scale});
  }
}

// What the report stage's runs give: the start and the tuned values, every scenario in full
// (no pruning).
struct ReportRuns {
  std::vector<ScenarioRun> start_training, start_holdout, training, holdout;
  TuningCosts cost;  // all but search_best
};

ReportRuns report_runs(const ExperimentObjective& training,
                       const std::optional<ExperimentObjective>& holdout,
                       const std::vector<double>& start_values,
                       const std::vector<double>& tuned_values) {
  ReportRuns r;
  // the start and the tuned values side by side (each writes only its own fields)
  tbb::parallel_invoke(
      [&] {
        r.start_training = training.report(start_values, &r.cost.start_training);
        if (holdout) r.start_holdout = holdout->report(start_values, &r.cost.start_holdout);
      },
      [&] {
        r.training = training.report(tuned_values, &r.cost.training);
        if (holdout) r.holdout = holdout->report(tuned_values, &r.cost.holdout);
      });
  return r;
}

void add_report_runs(const TuningSpec& spec, ReportRuns r, TuningSummary& summary) {
  summary.start_training_runs = std::move(r.start_training);
  summary.start_holdout_runs = std::move(r.start_holdout);
  summary.training_runs = std::move(r.training);
  summary.holdout_runs = std::move(r.holdout);
  r.cost.search_best = summary.cost.search_best;
  summary.cost = r.cost;
  summary.requirements = spec.cost.requirements;
  summary.requirement_checks = check_requirements(summary.requirements, summary.start_training_runs,
                                                  summary.training_runs, "training");
  for (RequirementCheck& c : check_requirements(summary.requirements, summary.start_holdout_runs,
                                                summary.holdout_runs, "holdout")) {
    summary.requirement_checks.push_back(std::move(c));
  }
}

json gains_json(const TuningSpec& spec, const TuningSummary& summary, const json& tuned_doc,
                const json& nominal, const std::string& version) {
  json scenarios = scenario_runs_json(summary.training_runs, "training");
  for (const json& h : scenario_runs_json(summary.holdout_runs, "holdout")) scenarios.push_back(h);
  json gains = gains_header(spec, tuned_doc, summary.parameters, spec.optimiser.portfolio.seed,
                            summary.evaluations, summary.simulations,
                            summary.outcome != TuningOutcome::completed, version);
  gains["cost"] = costs_json(summary.cost);
  gains["scenarios"] = scenarios;
  gains["requirements"] = requirements_json(summary);
  gains["feasible"] = summary.feasible();
  gains["nominal"] = nominal;
  gains["optimiser"] = {{"pipeline", spec.optimiser.pipeline},
                        {"stages", stages_json(summary.stages)}};
  return gains;
}

// The nominal runs of the base experiment with the start and the tuned values (exactly
// what `simulate` runs), and their trace files' text when the job plots.
struct NominalRuns {
  json tuned_doc;
  Experiment tuned_ex;
  SimulationResult tuned, start;
  std::string tuned_csv, start_csv;
};

NominalRuns run_nominal(const TuningSpec& spec, const TuningJobOptions& options,
                        const std::vector<double>& start_values,
                        const std::vector<double>& tuned_values) {
  NominalRuns n;
  n.tuned_doc = spec.experiment_with(tuned_values);
  n.tuned_ex = spec.load(n.tuned_doc, "tuned_experiment.json");
  const Experiment start_ex = spec.load(spec.experiment_with(start_values), "start experiment");
  RunOptions ro = n.tuned_ex.run_options;
  ro.record_trace = options.plots;
  // the two runs, and their trace files, side by side (each writes only its own)
  tbb::parallel_invoke(
      [&] {
        n.tuned = simulate(n.tuned_ex.closed_loop(), n.tuned_ex.scenario, ro);
        if (options.plots) n.tuned_csv = trace_to_csv(n.tuned.trace);
      },
      [&] {
        n.start = simulate(start_ex.closed_loop(), start_ex.scenario, ro);
        if (options.plots) n.start_csv = trace_to_csv(n.start.trace);
      });
  return n;
}

// One gnuplot drawing: the files it writes (its script first), and why it failed, if it
// did.
struct Drawing {
  std::vector<std::string> files;
  std::string error;
};

template <typename Draw>
Drawing draw(std::vector<std::string> files, const Draw& d) {
  Drawing out{std::move(files), {}};
  try {
    d();
  } catch (const std::exception& e) {
    out.error = e.what();
  }
  return out;
}

// The plots of a job, drawn by two gnuplot processes. With two threads or more they are
// drawn while the caller goes on (the report's runs, the trace files, the sensitivity), on
// two threads of their own that mostly wait for gnuplot; wait() joins them. With one
// thread, or where no thread can be started, wait() draws them, one after the other.
class JobPlots {
 public:
  JobPlots(const NominalRuns& nominal, const std::vector<ConvergencePoint>& convergence,
           const fs::path& out, int threads) {
    std::vector<std::string> tuned_files{"tuning.gnuplot"};
    for (const std::string& name :
         plot_file_names("tracking_", nominal.tuned_ex.plant->shape().output_names, ".png"))
      tuned_files.push_back(name);
    tuned_files.push_back("control.png");
    const auto tuned = [&nominal, out, files = std::move(tuned_files)] {
      return draw(files, [&] {
        plot_tuned_against_start(nominal.tuned_ex, out, nominal.start.trace, nominal.tuned.trace);
      });
    };
    const auto progress = [&convergence, out] {
      return draw({"convergence.gnuplot", "convergence.png"},
                  [&] { plot_convergence(out, convergence); });
    };
    const auto start = [threads](const auto& task) {
      if (threads >= 2) {
        try {
          return std::async(std::launch::async, task);
        } catch (const std::system_error&) {  // no thread to be had: draw at wait()
        }
      }
      return std::async(std::launch::deferred, task);
    };
    tuned_ = start(tuned);
    convergence_ = start(progress);
  }
  /// What gnuplot drew, the tracking and control plots first.
  std::vector<Drawing> wait() { return {tuned_.get(), convergence_.get()}; }

 private:
  std::future<Drawing> tuned_, convergence_;
};

// The experiment files, gains.json, and what the plots drew joining the set. Returns the
// nominal run's figures as metrics.json writes them, and the gains document.
struct Results {
  json nominal;
  json gains;
};

Results write_results(const TuningSpec& spec, const TuningJobOptions& options,
                      const NominalRuns& runs, std::optional<JobPlots>& plots,
                      TuningSummary& summary, ResultSet& set) {
  const json metrics = result_to_json(runs.tuned_ex, runs.tuned);
  const json nominal = {{"status", metrics["status"]},
                        {"end_time", metrics["end_time"]},
                        {"channels", metrics["channels"]}};
  set.write("tuned_experiment.json", runs.tuned_doc.dump(2) + "\n");
  set.write("base_experiment.json", spec.base.dump(2) + "\n");
  json gains = gains_json(spec, summary, runs.tuned_doc, nominal, options.syntune_version);
  set.write("gains.json", gains.dump(2) + "\n");
  // the scripts and the PNGs gnuplot drew join the set as they are on disk, those a failed
  // drawing wrote too (so that the next run in the folder removes them); gnuplot missing or
  // failing is reported (once when both failed alike), never fatal
  if (plots) {
    std::string said;
    for (const Drawing& d : plots->wait()) {
      std::string error = d.error;
      for (std::size_t k = 0; k < d.files.size(); ++k) {
        const fs::path file = set.dir() / d.files[k];
        // only what this run drew: a file of that name the folder held before stays the
        // folder's own
        if (!set.changed_since_opened(d.files[k])) {
          if (error.empty()) error = d.files[k] + ": gnuplot did not write it";
          continue;
        }
        try {
          set.adopt(d.files[k]);
        } catch (const std::exception& e) {
          if (error.empty()) error = e.what();
          continue;
        }
        if (k > 0 && d.error.empty()) summary.plots.push_back(file.string());
      }
      if (!error.empty() && error != said) summary.plots.push_back("plots skipped: " + error);
      if (!error.empty()) said = error;
    }
  }
  return {nominal, std::move(gains)};
}

}  // namespace

int tuning_job_threads(const TuningSpec& spec, int min_threads) {
  return std::max(min_threads, spec.optimiser.threads > 0
                                   ? spec.optimiser.threads
                                   : std::max(1, tbb::info::default_concurrency()));
}

TuningJobResult run_tuning_job(const TuningSpec& input, const TuningJobOptions& options) {
  const auto t0 = Clock::now();
  if (!input.objectives.empty()) {
    throw InputError(Location(input.source, "objectives"),
                     "a tuning file with objectives is a Pareto job (run_pareto_job, "
                     "pareto_job.hpp), not a single-cost one");
  }
  // the thread limit first: normalising runs the start (its scenarios side by side)
  const int threads = tuning_job_threads(input, options.min_threads);
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));
  TuningSpec spec = input;  // "normalise": "start" scales its weights (cost_scaling.hpp)
  const std::vector<CostScale> cost_scales = normalise_cost_at_start(spec);
  const OptimiserSpec& opt = spec.optimiser;
  const fs::path out = options.out_dir;
  // a budget that cannot pay for one evaluation (one simulation per training scenario)
  // would "complete" and return the start as tuned
  if (opt.portfolio.budget < static_cast<std::int64_t>(spec.scenarios.size())) {
    throw InputError(Location(spec.source, "optimiser.budget"),
                     std::to_string(opt.portfolio.budget) +
                         " simulations cannot pay for one evaluation of the " +
                         std::to_string(spec.scenarios.size()) +
                         " training scenarios (one simulation each)",
                     InputError::Form::equals);
  }
  if (options.resume_dir) detail::require_resume_folder(*options.resume_dir);
  refuse_file_as_folder(out);
  const std::vector<fs::path> made_here = folders_to_make(out);
  prepare_output_folder(out);  // its errors name the folder and the reason
  FolderLock lock(out);        // also proves the folder is writable, before any simulation
  NewFolderCleanup made(out, made_here);  // a refused resume leaves no new folder
  refuse_taken_output_names(
      out, {"checkpoint.json", "evaluations.csv", "convergence.csv", "gains.json",
            "tuned_experiment.json", "base_experiment.json", "trace_start.csv", "trace_tuned.csv",
            "summary.json", "*.png", "*.gnuplot"});

  ExperimentObjective training(spec, spec.scenarios);
  std::optional<ExperimentObjective> holdout;
  if (!spec.holdout.empty()) holdout.emplace(spec, spec.holdout);

  const json identity = tuning_job_identity(spec);
  std::vector<Trial> cached;
  if (options.resume_dir) cached = read_checkpoint(*options.resume_dir, identity, training);
  // the earlier set's files go, none of it stays; not before a checkpoint was found good, so
  // that a refused resume leaves the folder as it was
  ResultSet set(out, "summary.json");
  made.keep();
  PortfolioOptions po = portfolio_options(spec, t0, options.stop);
  // Ctrl-C and the time limit end a simulation in flight, not only the searches between
  // evaluations (a remote evaluator's: its workers' simulations); the report's runs below
  // are never cut
  const SimulationInterrupt interrupt{options.stop, po.deadline};
  const std::shared_ptr<const Objective> remote =
      options.evaluator_for ? options.evaluator_for(spec, training, interrupt) : nullptr;
  const Objective& evaluator = remote ? *remote : training;
  if (evaluator.dimension() != training.dimension() ||
      evaluator.simulations_per_evaluation() != training.simulations_per_evaluation() ||
      evaluator.residual_count() != training.residual_count()) {
    throw std::logic_error("TuningJobOptions::evaluator_for: not this job's objective");
  }
  const ReplayingObjective objective(evaluator, cached);

  // search indices below global_count are the global stage (racers and continuation)
  const std::size_t global_count = [&] {
    if (opt.pipeline == "single") return std::size_t{1};
    const std::int64_t warm = po.start ? objective.simulations_per_evaluation() : 0;
    if (po.race_share >= 1.0) return plan_chains(objective, po, warm).size();
    const PortfolioPlan plan =
        plan_portfolio(objective, po, po.start ? objective.simulations_per_evaluation() : 0);
    return plan.racers + (plan.continues ? 1 : 0);
  }();
  JobRecorder recorder(options, identity, static_cast<long>(opt.portfolio.budget), global_count, t0,
                       cached);
  po.observer = [&](const EvaluationRecord& r) { recorder.observe(r); };

  if (!remote) training.interrupt_with(interrupt);
  const SearchStages searches = run_searches(spec, objective, po, global_count);
  training.interrupt_with({});
  TuningSummary summary;
  summary.name = spec.name;
  summary.cost_scales = cost_scales;
  // the stop flag first: a search cut short with it unset met the job's own deadline
  summary.outcome = options.stop && options.stop->load() ? TuningOutcome::interrupted
                    : searches.interrupted               ? TuningOutcome::time_limit
                                                         : TuningOutcome::completed;
  summary.training_scenarios = spec.scenarios.size();
  summary.holdout_scenarios = spec.holdout.size();
  summary.budget = static_cast<long>(opt.portfolio.budget);
  summary.threads = threads;
  summary.stages = searches.stages;
  summary.timings = searches.timings;
  summary.cost.search_best = searches.best_cost;
  summary.search_seconds = Seconds(Clock::now() - t0).count();
  summary.simulations = recorder.simulations();
  summary.replayed_from_checkpoint = objective.replayed();
  std::map<std::size_t, long> per_search;
  for (const StageSummary& s : summary.stages) per_search[s.search_index] += s.simulations;
  summary.search_simulations.assign(per_search.begin(), per_search.end());
  recorder.enter_report_stage();
  const StageClock report_clock;  // to the last file but summary.json
  recorder.write_checkpoint();

  list_parameters(spec, searches.best_z, summary);
  sort_trials(recorder.trials());
  count_trials(recorder.trials(), summary);
  summary.convergence = convergence_log(recorder.trials(), searches);
  // the nominal runs beside the report's; the plots are drawn from the nominal runs in
  // memory as soon as they end, while the report's runs go on, the trace files are written
  // and the sensitivity runs. Declared in this order so that, if anything throws, `plots`
  // goes first: its futures wait for gnuplot before the nominal runs it draws from go.
  NominalRuns nominal;
  std::optional<JobPlots> plots;
  ReportRuns report;
  const std::vector<double> start_values = summary.start_values();
  const std::vector<double> tuned_values = summary.tuned_values();
  tbb::parallel_invoke([&] { report = report_runs(training, holdout, start_values, tuned_values); },
                       [&] {
                         nominal = run_nominal(spec, options, start_values, tuned_values);
                         // not when the report's runs threw: the job fails, drawing nothing
                         if (options.plots && !tbb::is_current_task_group_canceling())
                           plots.emplace(nominal, summary.convergence, out, threads);
                       });
  add_report_runs(spec, std::move(report), summary);
  if (options.plots) {
    try {
      set.write("trace_start.csv", nominal.start_csv);
      set.write("trace_tuned.csv", nominal.tuned_csv);
    } catch (const std::exception& e) {
      summary.plots.push_back(std::string("trace files skipped: ") + e.what());
    }
  }
  if (summary.outcome == TuningOutcome::completed) {
    std::vector<double> min, max;
    for (const TunedValue& v : summary.parameters) {
      min.push_back(v.min);
      max.push_back(v.max);
    }
    summary.sensitivity =
        sensitivity_at(training, spec.cost.requirements, summary.tuned_values(), min, max);
  }
  summary.warnings = result_warnings(summary, training.simulations_per_evaluation());
  write_evaluations(set, spec, recorder.trials(), searches);
  write_convergence(set, summary.convergence);
  Results results = write_results(spec, options, nominal, plots, summary, set);
  summary.timings.push_back(report_clock.stop("report"));
  summary.seconds = Seconds(Clock::now() - t0).count();
  set.finish(summary_json(summary, results.nominal));  // last: the set is complete
  if (summary.outcome == TuningOutcome::completed) {
    std::error_code ec;
    fs::remove(out / "checkpoint.json", ec);
  }

  TuningJobResult result;
  result.outcome = summary.outcome;
  result.report = summary.brief_report();
  result.resumed_evaluations = summary.replayed_from_checkpoint;
  result.gains = std::move(results.gains);
  result.summary = std::move(summary);
  return result;
}

}  // namespace syntune::tuner
