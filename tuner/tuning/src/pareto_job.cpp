#include "syntune/tuner/pareto_job.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <memory>
#include <numeric>
#include <optional>
#include <sstream>

#include "syntune/core/errors.hpp"
#include "syntune/core/trace.hpp"
#include "syntune/core/validation.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/optimisers/nsga2_search.hpp"
#include "syntune/optimisers/vector_through_residuals.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/pareto_checkpoint.hpp"
#include "syntune/tuner/pareto_objective.hpp"
#include "syntune/tuner/pareto_plot.hpp"
#include "syntune/tuner/tuning_job.hpp"

#include "checkpoint_input.hpp"
#include "report_text.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Clock = std::chrono::steady_clock;
using Seconds = std::chrono::duration<double>;

// What a checkpoint must match to be resumed: the tuning job's identity and NSGA-II's own
// settings.
json pareto_job_identity(const TuningSpec& spec) {
  json job = tuning_job_identity(spec);
  job["pareto"] = {{"population", spec.optimiser.population},
                   {"front_polish", spec.optimiser.front_polish}};
  return job;
}

// evaluations.csv: every evaluation in the order NSGA-II asked for it.
std::string evaluations_csv(const TuningSpec& spec, const Nsga2Result& r) {
  std::ostringstream csv;
  csv << "sequence,generation,polish";
  for (const TunedParameter& p : spec.space.parameters()) csv << "," << csv_text(p.path);
  for (const ObjectiveSpec& f : spec.objectives) csv << "," << csv_text(f.name);
  csv << ",feasible,rank,status\n";
  for (std::size_t i = 0; i < r.archive.size(); ++i) {
    const ParetoEvaluation& e = r.archive[i];
    csv << i << "," << e.generation << "," << e.polish;
    for (double v : spec.space.to_physical(e.z)) csv << "," << report_text::exact_number(v);
    for (std::size_t k = 0; k < spec.objectives.size(); ++k)
      csv << ","
          << (e.evaluation.feasible ? report_text::exact_number(e.evaluation.values[k])
                                    : std::string());
    csv << "," << (e.evaluation.feasible ? 1 : 0) << ","
        << (e.evaluation.feasible ? std::string() : report_text::exact_number(e.evaluation.rank))
        << "," << to_string(e.evaluation.status) << "\n";
  }
  return csv.str();
}

// pareto.csv: the front, one row per point.
std::string pareto_csv(const TuningSpec& spec, const ParetoSummary& s) {
  std::ostringstream csv;
  csv << "point,knee";
  for (const TunedParameter& p : spec.space.parameters()) csv << "," << csv_text(p.path);
  for (const ObjectiveSpec& f : spec.objectives) csv << "," << csv_text(f.name);
  for (const ObjectiveSpec& f : spec.objectives) csv << "," << csv_text("holdout " + f.name);
  csv << ",on_holdout_front,evaluation,generation,polish\n";
  for (std::size_t i = 0; i < s.front.size(); ++i) {
    const ParetoPoint& p = s.front[i];
    csv << i + 1 << "," << (i == s.knee ? 1 : 0);
    for (double v : p.values) csv << "," << report_text::exact_number(v);
    for (double v : p.training) csv << "," << report_text::exact_number(v);
    for (std::size_t k = 0; k < spec.objectives.size(); ++k)
      csv << "," << (p.holdout.empty() ? std::string() : report_text::exact_number(p.holdout[k]));
    csv << "," << (p.on_holdout_front ? 1 : 0) << "," << p.evaluation << "," << p.generation << ","
        << p.polish << "\n";
  }
  return csv.str();
}

// A front point's gains document: what simulate --gains replays.
json point_gains(const TuningSpec& spec, const ParetoSummary& s, std::size_t i,
                 const json& experiment, const std::string& version) {
  const ParetoPoint& p = s.front[i];
  std::vector<TunedValue> parameters = s.parameters;
  for (std::size_t k = 0; k < parameters.size(); ++k) parameters[k].tuned = p.values[k];
  json names = json::array();
  for (const ObjectiveSpec& f : s.objectives) names.push_back(f.name);
  json gains = gains_header(spec, experiment, parameters, s.seed, s.evaluations, s.simulations,
                            s.outcome != TuningOutcome::completed, version);
  gains["pareto"] = {{"point", i + 1},
                     {"knee", i == s.knee},
                     {"objectives", names},
                     {"training", p.training},
                     {"holdout", p.holdout.empty() ? json() : json(p.holdout)}};
  return gains;
}

std::vector<std::string> pareto_warnings(const ParetoSummary& s, std::size_t dimension) {
  std::vector<std::string> w;
  if (s.front.empty()) {
    w.push_back(
        "no feasible point: every evaluation diverged or broke a hard requirement; "
        "gains.json is not written");
    return w;
  }
  if (static_cast<double>(s.evaluations) < 50.0 * static_cast<double>(dimension)) {
    w.push_back(std::to_string(s.evaluations) + " evaluations for " + std::to_string(dimension) +
                " parameters (below 50 per parameter): the front is likely far from converged");
  }
  for (const TunedValue& v : s.parameters) {
    const std::string near = bound_proximity(v);
    if (near.empty()) continue;
    w.push_back("the knee's " + v.path + " = " + report_text::short_number(v.tuned) + " " + near +
                " (range [" + report_text::short_number(v.min) + ", " +
                report_text::short_number(v.max) + "])");
  }
  if (s.holdout_scenarios > 0 && s.holdout_front_size < s.front.size()) {
    w.push_back(std::to_string(s.front.size() - s.holdout_front_size) + " of " +
                std::to_string(s.front.size()) +
                " front points are infeasible or dominated on the held-out set");
  }
  return w;
}

}  // namespace

void check_pareto_budget(const TuningSpec& spec, const Location& where) {
  const OptimiserSpec& o = spec.optimiser;
  const auto s = static_cast<int>(spec.scenarios.size());
  const std::int64_t least = nsga2_minimum_budget(o.population, s, o.front_polish);
  if (o.portfolio.budget >= least) return;
  throw InputError(
      where,
      std::to_string(o.portfolio.budget) + " is below the " + std::to_string(least) +
          " simulations this Pareto job needs: NSGA-II gets (1 - front_polish) = " +
          std::to_string(static_cast<int>(std::lround(100 * (1 - o.front_polish)))) +
          " % of the budget and must pay for two populations (the first and one "
          "generation) of " +
          (o.population > 0 ? std::to_string(o.population) : std::string("at least 8")) +
          " evaluations of the " + std::to_string(s) + " training scenario(s), one simulation each",
      InputError::Form::equals);
}

ParetoJobResult run_pareto_job(const TuningSpec& spec, const TuningJobOptions& options) {
  const auto t0 = Clock::now();
  if (spec.objectives.size() < 2)
    throw InputError(Location(spec.source, "objectives"), "a Pareto job needs 2 or 3 objectives");
  const OptimiserSpec& opt = spec.optimiser;
  const fs::path out = options.out_dir;

  ParetoObjective training(spec, spec.scenarios);
  std::optional<ParetoObjective> holdout;
  if (!spec.holdout.empty()) holdout.emplace(spec, spec.holdout);
  // NSGA-II's part of the budget (nsga2_search.hpp: the rest polishes the front)
  const auto nsga_budget = static_cast<std::int64_t>(
      std::floor((1.0 - opt.front_polish) * static_cast<double>(opt.portfolio.budget)));
  const std::int64_t evaluations = nsga_budget / training.simulations_per_evaluation();
  const int population = opt.population > 0 ? opt.population : nsga2_population(evaluations);
  check_pareto_budget(spec, Location(spec.source, "optimiser.budget"));
  if (options.resume_dir) detail::require_resume_folder(*options.resume_dir);
  refuse_file_as_folder(out);
  const std::vector<fs::path> made_here = folders_to_make(out);
  prepare_output_folder(out);  // its errors name the folder and the reason
  FolderLock lock(out);
  NewFolderCleanup made(out, made_here);  // a refused resume leaves no new folder
  refuse_taken_output_names(out, {"checkpoint.json", "evaluations.csv", "pareto.csv", "gains.json",
                                  "tuned_experiment.json", "base_experiment.json", "summary.json",
                                  "gains_point_*", "*.png", "*.gnuplot"});

  const int threads = tuning_job_threads(spec, options.min_threads);
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));

  const json identity = pareto_job_identity(spec);
  std::vector<ParetoEvaluation> cached;
  if (options.resume_dir) cached = read_pareto_checkpoint(*options.resume_dir, identity, training);
  // not before a checkpoint was found good: a refused resume leaves the folder as it was
  ResultSet set(out, "summary.json");
  made.keep();
  const std::optional<Clock::time_point> deadline =
      opt.time_limit > 0
          ? std::optional(t0 + std::chrono::duration_cast<Clock::duration>(Seconds(opt.time_limit)))
          : std::nullopt;
  // a remote evaluator (TuningJobOptions::evaluator_for: the MPI workers) carries the vector
  // evaluations through its residual channel (vector_through_residuals.hpp); it ends its
  // workers' simulations on the stop and the deadline, as training.interrupt_with does here
  const VectorThroughResiduals carried(training);
  const SimulationInterrupt interrupt{options.stop, deadline};
  const std::shared_ptr<const Objective> remote =
      options.evaluator_for ? options.evaluator_for(spec, carried, interrupt) : nullptr;
  std::optional<VectorFromResiduals> from_remote;
  if (remote) from_remote.emplace(*remote, training.objective_count());
  const VectorObjective& evaluator =
      from_remote ? static_cast<const VectorObjective&>(*from_remote) : training;
  if (evaluator.dimension() != training.dimension() ||
      evaluator.simulations_per_evaluation() != training.simulations_per_evaluation())
    throw std::logic_error("TuningJobOptions::evaluator_for: not this job's objective");
  const ReplayingVectorObjective replaying(evaluator, cached);
  auto last_checkpoint = Clock::now();
  const auto write_checkpoint = [&] {
    last_checkpoint = Clock::now();
    write_file_atomically(out / "checkpoint.json",
                          pareto_checkpoint_json(identity, replaying.known()).dump() + "\n");
  };

  const std::vector<double> start_values =
      spec.warm_start ? *spec.warm_start : spec.space.start_values();
  Nsga2Options no;
  no.budget = opt.portfolio.budget;
  no.population = population;
  no.polish_share = opt.front_polish;
  no.seed = opt.portfolio.seed;
  no.start = spec.space.to_internal(start_values);
  no.stop = options.stop;
  no.deadline = deadline;
  double last_progress = -1e9;
  no.progress = [&](long simulations) {  // after each batch, on the search's own thread
    if (Seconds(Clock::now() - last_checkpoint).count() >= options.checkpoint_interval)
      write_checkpoint();
    const double elapsed = Seconds(Clock::now() - t0).count();
    if (!options.progress || elapsed - last_progress < options.progress_interval) return;
    last_progress = elapsed;
    options.progress(
        {"nsga2", simulations, static_cast<long>(opt.portfolio.budget), INFINITY, elapsed});
  };
  // Ctrl-C and the time limit end the simulations in flight, not only the search between
  // generations; the report's runs below are never cut
  training.interrupt_with(interrupt);
  const Nsga2Result search = run_nsga2(replaying, no);
  training.interrupt_with({});

  ParetoSummary s;
  s.name = spec.name;
  s.outcome = options.stop && options.stop->load()             ? TuningOutcome::interrupted
              : search.stop.kind == StopReason::Kind::deadline ? TuningOutcome::time_limit
                                                               : TuningOutcome::completed;
  s.stop = search.stop.text();
  s.replayed_from_checkpoint = replaying.replayed();
  if (s.outcome != TuningOutcome::completed) write_checkpoint();
  s.objectives = spec.objectives;
  s.training_scenarios = spec.scenarios.size();
  s.holdout_scenarios = spec.holdout.size();
  s.population = search.population;
  s.generations = search.generations;
  s.polishes = search.polishes;
  s.polish_simulations = search.polish_simulations;
  s.front_polish = opt.front_polish;
  s.evaluations = static_cast<long>(search.archive.size());
  s.simulations = search.simulations;
  s.budget = static_cast<long>(opt.portfolio.budget);
  s.seed = opt.portfolio.seed;
  s.threads = threads;
  std::vector<ObjectiveVector> feasible;
  for (const ParetoEvaluation& e : search.archive) {
    if (e.evaluation.feasible)
      feasible.push_back(e.evaluation.values);
    else
      ++s.infeasible;
  }

  // the front, sorted by objective 1, 2, 3; then every point on the held-out set
  std::vector<std::size_t> order = search.front;
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return search.archive[a].evaluation.values < search.archive[b].evaluation.values;
  });
  for (std::size_t i : order) {
    ParetoPoint p;
    p.values = spec.space.to_physical(search.archive[i].z);
    p.training = search.archive[i].evaluation.values;
    p.evaluation = static_cast<long>(i);
    p.generation = search.archive[i].generation;
    p.polish = search.archive[i].polish;
    s.front.push_back(std::move(p));
  }
  if (holdout) {
    tbb::parallel_for(std::size_t{0}, s.front.size(), [&](std::size_t i) {
      const VectorEvaluation e = holdout->values_of(s.front[i].values).evaluation;
      if (e.feasible) s.front[i].holdout = e.values;
    });
  }
  const VectorEvaluation start_training = training.values_of(start_values).evaluation;
  if (start_training.feasible) s.start_training = start_training.values;
  if (holdout) {
    const VectorEvaluation e = holdout->values_of(start_values).evaluation;
    if (e.feasible) s.start_holdout = e.values;
  }

  // hypervolumes, references and the knee
  s.reference_given = spec.objectives.front().reference.has_value();
  std::vector<ObjectiveVector> training_front, holdout_values;
  std::vector<std::size_t> holdout_index;
  for (std::size_t i = 0; i < s.front.size(); ++i) {
    training_front.push_back(s.front[i].training);
    if (!s.front[i].holdout.empty()) {
      holdout_values.push_back(s.front[i].holdout);
      holdout_index.push_back(i);
    }
  }
  const auto reference_for = [&](std::vector<ObjectiveVector> points,
                                 const ObjectiveVector& start) {
    if (s.reference_given) {
      ObjectiveVector r;
      for (const ObjectiveSpec& f : spec.objectives) r.push_back(*f.reference);
      return r;
    }
    if (!start.empty()) points.push_back(start);
    return reference_point(points);
  };
  if (!s.front.empty()) {
    s.knee = knee_index(training_front);
    s.reference = reference_for(training_front, s.start_training);
    s.hypervolume = hypervolume(training_front, s.reference);
  }
  if (holdout) {
    const std::vector<std::size_t> kept = non_dominated(holdout_values);
    std::vector<ObjectiveVector> holdout_front;
    for (std::size_t k : kept) {
      s.front[holdout_index[k]].on_holdout_front = true;
      holdout_front.push_back(holdout_values[k]);
    }
    s.holdout_front_size = kept.size();
    if (!holdout_front.empty()) {
      s.holdout_reference = reference_for(holdout_front, s.start_holdout);
      s.holdout_hypervolume = hypervolume(holdout_front, s.holdout_reference);
    } else {
      s.holdout_hypervolume = 0.0;
    }
  }
  for (std::size_t i = 0; i < spec.space.size(); ++i) {
    const TunedParameter& p = spec.space.parameters()[i];
    const double knee_value = s.front.empty() ? start_values[i] : s.front[s.knee].values[i];
    s.parameters.push_back({p.path, start_values[i], knee_value, p.min, p.max, p.scale});
  }
  s.warnings = pareto_warnings(s, spec.space.size());
  if (s.outcome != TuningOutcome::completed)
    s.warnings.push_back("stopped before the budget was spent (" + s.stop +
                         "): the front is the one found so far");
  if (!s.front.empty() && s.hypervolume == 0.0)
    s.warnings.push_back("no front point dominates the reference point: the hypervolume is 0");
  if (holdout && !s.holdout_reference.empty() && s.holdout_hypervolume == 0.0)
    s.warnings.push_back(
        "no held-out front point dominates the held-out reference: its "
        "hypervolume is 0");
  // what a Pareto job reads of the optimiser and cost sections; anything else is ignored
  const auto ignored = [&](const char* section, const std::vector<std::string>& used) {
    const json& doc = spec.document;
    if (!doc.contains(section) || !doc[section].is_object()) return;
    std::string keys;
    for (auto it = doc[section].begin(); it != doc[section].end(); ++it) {
      if (std::find(used.begin(), used.end(), it.key()) == used.end())
        keys += (keys.empty() ? "" : ", ") + it.key();
    }
    if (!keys.empty())
      s.warnings.push_back(std::string(section) + " keys a Pareto job ignores: " + keys);
  };
  ignored("optimiser",
          {"pipeline", "budget", "seed", "threads", "time_limit", "population", "front_polish"});
  ignored("cost", {"divergence_penalty"});

  // the files; summary.json last
  set.write("evaluations.csv", evaluations_csv(spec, search));
  set.write("pareto.csv", pareto_csv(spec, s));
  set.write("base_experiment.json", spec.base.dump(2) + "\n");
  ParetoJobResult result;
  for (std::size_t i = 0; i < s.front.size(); ++i) {
    const json experiment = spec.experiment_with(s.front[i].values);
    const json gains = point_gains(spec, s, i, experiment, options.syntune_version);
    set.write("gains_point_" + std::to_string(i + 1) + ".json", gains.dump(2) + "\n");
    if (i == s.knee) {
      set.write("gains.json", gains.dump(2) + "\n");
      set.write("tuned_experiment.json", experiment.dump(2) + "\n");
      result.gains = gains;
    }
  }
  json plots = json::array();
  if (options.plots && !s.front.empty()) {
    try {
      const fs::path png = plot_pareto_front(out, s, feasible);
      set.adopt("pareto.gnuplot");
      set.adopt(png.filename().string());
      plots.push_back(png.string());
      s.plotted = true;
    } catch (const std::exception& e) {
      plots.push_back(std::string("plots skipped: ") + e.what());
    }
  }
  s.seconds = Seconds(Clock::now() - t0).count();
  json summary = pareto_summary_json(s);
  summary["plots"] = plots;
  summary["problem_fnv1a64"] = tuning_problem_hash(spec);
  set.finish(summary);  // last: the set is complete
  if (s.outcome == TuningOutcome::completed) {
    std::error_code ec;
    fs::remove(out / "checkpoint.json", ec);
  }

  result.outcome = s.outcome;
  result.report = s.brief_report();
  result.summary = std::move(s);
  return result;
}

}  // namespace syntune::tuner
