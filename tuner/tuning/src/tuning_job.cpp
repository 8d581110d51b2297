#include "syntune/tuner/tuning_job.hpp"

#include <tbb/global_control.h>
#include <tbb/info.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <iomanip>
#include <map>
#include <mutex>
#include <sstream>
#include <unordered_map>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/run_report.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/optimisers/local_backend.hpp"
#include "syntune/optimisers/portfolio.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_plots.hpp"

namespace syntune::tuner {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

using Seconds = std::chrono::duration<double>;

EvaluationStatus status_from(const std::string& s) {
  if (s == "ok") return EvaluationStatus::ok;
  if (s == "diverged") return EvaluationStatus::diverged;
  if (s == "pruned") return EvaluationStatus::pruned;
  if (s == "failed") return EvaluationStatus::failed;
  throw InputError("checkpoint: unknown status '" + excerpt(s) + "'");
}

// The objective the optimisers see: answers calls computed before (a checkpoint) from
// its cache, and records every call it computes, for the next checkpoint.
class RecordingObjective final : public ForwardingObjective {
 public:
  struct Entry {
    std::vector<double> z;
    double prune_above;
    Evaluation evaluation;
  };

  RecordingObjective(const Objective& inner, const std::vector<Entry>& cached)
      : ForwardingObjective(inner) {
    for (const Entry& e : cached) cache_.emplace(evaluation_key(e.z, e.prune_above), e.evaluation);
    entries_ = cached;
  }
  Evaluation evaluate(std::span<const double> z, double prune_above) const override {
    const auto it = cache_.find(evaluation_key(z, prune_above));
    if (it != cache_.end()) {
      replayed_.fetch_add(1);
      return it->second;
    }
    const Evaluation e = inner_.evaluate(z, prune_above);
    std::lock_guard lock(mutex_);
    entries_.push_back({std::vector<double>(z.begin(), z.end()), prune_above, e});
    return e;
  }
  std::vector<Entry> snapshot() const {
    std::lock_guard lock(mutex_);
    return entries_;
  }
  long replayed() const { return replayed_.load(); }

 private:
  std::unordered_map<std::string, Evaluation> cache_;  // read-only once built
  mutable std::mutex mutex_;
  mutable std::vector<Entry> entries_;
  mutable std::atomic<long> replayed_{0};
};

json checkpoint_json(const json& job, const std::vector<RecordingObjective::Entry>& entries) {
  json list = json::array();
  for (const auto& e : entries) {
    list.push_back({e.z, std::isfinite(e.prune_above) ? json(e.prune_above) : json(nullptr),
                    e.evaluation.cost, to_string(e.evaluation.status), e.evaluation.simulations});
  }
  return {{"syntune_checkpoint", 1}, {"job", job}, {"evaluations", list}};
}

std::vector<RecordingObjective::Entry> read_checkpoint(const fs::path& dir, const json& job,
                                                       std::size_t dimension) {
  const fs::path path = dir / "checkpoint.json";
  if (!fs::exists(path)) {
    throw InputError("--resume " + dir.string() + ": no checkpoint.json in that folder");
  }
  const json doc = read_json_file(path);
  const std::string where = path.string();
  if (!doc.is_object() || doc.value("syntune_checkpoint", 0) != 1 || !doc.contains("evaluations") ||
      !doc["evaluations"].is_array()) {
    throw InputError(where + ": not a syntune checkpoint (format 1)");
  }
  if (doc["job"] != job) {
    throw InputError(where +
                     ": written by another job (tuning file, base experiment, budget, seed or "
                     "optimiser differ); resume with the same settings");
  }
  std::vector<RecordingObjective::Entry> out;
  for (const json& e : doc["evaluations"]) {
    if (!e.is_array() || e.size() != 5 || !e[0].is_array() || e[0].size() != dimension ||
        !e[2].is_number() || !e[3].is_string() || !e[4].is_number_integer()) {
      throw InputError(where + ": malformed evaluation entry");
    }
    RecordingObjective::Entry entry;
    for (const json& v : e[0]) {
      if (!v.is_number()) throw InputError(where + ": malformed evaluation entry");
      entry.z.push_back(v.get<double>());
    }
    entry.prune_above = e[1].is_null() ? INFINITY : e[1].get<double>();
    entry.evaluation = {e[2].get<double>(), status_from(e[3].get<std::string>()), e[4].get<int>()};
    out.push_back(std::move(entry));
  }
  return out;
}

struct Row {
  std::size_t search;
  std::int64_t sequence;
  std::vector<double> z;
  Evaluation evaluation;
};

std::string number(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

std::string short_number(double v) {
  std::ostringstream os;
  os << std::setprecision(6) << v;
  return os.str();
}

json metrics_json(const SimulationResult& r) {
  json channels = json::array();
  for (const ChannelMetrics& m : r.channels) {
    channels.push_back(
        {{"rmse_e", m.rmse_e},
         {"rmse_de", m.rmse_de},
         {"nmse_percent", std::isfinite(m.nmse_percent) ? json(m.nmse_percent) : json(nullptr)},
         {"iae", m.iae},
         {"itae", m.itae},
         {"effort", m.effort},
         {"total_variation", m.total_variation},
         {"hf_power_share", m.hf_power_share},
         {"max_abs_u", m.max_abs_u},
         {"convergence_time", m.convergence_time ? json(*m.convergence_time) : json(nullptr)}});
  }
  return channels;
}

json scenario_runs_json(const std::vector<ScenarioRun>& runs, const std::string& set) {
  json out = json::array();
  for (const ScenarioRun& r : runs) {
    out.push_back({{"name", r.name},
                   {"set", set},
                   {"weight", r.weight},
                   {"cost", r.cost},
                   {"status", to_string(r.result.status)},
                   {"end_time", r.result.end_time},
                   {"reason", r.result.reason},
                   {"metrics", metrics_json(r.result)}});
  }
  return out;
}

json outcome_json(const SearchOutcome& o, const std::string& stage) {
  return {{"stage", stage},
          {"search", o.search_index},
          {"algorithm", o.algorithm},
          {"best_cost", std::isfinite(o.best_cost) ? json(o.best_cost) : json(nullptr)},
          {"evaluations", o.evaluations},
          {"simulations", o.simulations},
          {"stop_reason", o.stop_reason},
          {"status_counts",
           {{"ok", o.status_counts.ok},
            {"diverged", o.status_counts.diverged},
            {"pruned", o.status_counts.pruned},
            {"failed", o.status_counts.failed}}}};
}

}  // namespace

TuningJobResult run_tuning_job(const TuningSpec& spec, const TuningJobOptions& options) {
  const auto t0 = Clock::now();
  const OptimiserSpec& opt = spec.optimiser;
  const fs::path out = options.out_dir;
  if (fs::exists(out) && !fs::is_directory(out)) {
    throw InputError("-o " + out.string() + ": exists and is not a folder");
  }
  fs::create_directories(out);
  FolderLock lock(out);  // also proves the folder is writable, before any simulation

  const int threads = opt.threads > 0 ? opt.threads : std::max(1, tbb::info::default_concurrency());
  tbb::global_control parallelism(tbb::global_control::max_allowed_parallelism,
                                  static_cast<std::size_t>(threads));

  const ExperimentObjective training(spec, spec.scenarios);
  std::optional<ExperimentObjective> holdout;
  if (!spec.holdout.empty()) holdout.emplace(spec, spec.holdout);

  // what must match for a checkpoint to be resumed
  const json job = {{"tuning", spec.document},
                    {"base", spec.base},
                    {"budget", opt.budget},
                    {"seed", opt.seed},
                    {"pipeline", opt.pipeline},
                    {"algorithm", opt.algorithm},
                    {"global", opt.global},
                    {"seeds", opt.seeds_per_algorithm},
                    {"share", opt.global_share},
                    {"race", opt.race_share},
                    {"polish", opt.polish_candidates},
                    {"pruning", opt.pruning}};
  std::vector<RecordingObjective::Entry> cached;
  if (options.resume_dir) cached = read_checkpoint(*options.resume_dir, job, spec.space.size());
  RecordingObjective objective(training, cached);

  // ---- observer: rows for evaluations.csv, progress, checkpoints
  std::mutex mutex;
  std::vector<Row> rows;
  long simulations = 0;
  double best = INFINITY;
  auto last_progress = Clock::now() - std::chrono::hours(1);
  auto last_checkpoint = Clock::now();
  std::string stage = "global";
  const auto report_progress = [&](bool force) {
    if (!options.progress) return;
    const auto now = Clock::now();
    if (!force && Seconds(now - last_progress).count() < options.progress_interval) return;
    last_progress = now;
    options.progress({stage, simulations, opt.budget, best, Seconds(now - t0).count()});
  };
  const auto write_checkpoint = [&] {
    write_file_atomically(out / "checkpoint.json",
                          checkpoint_json(job, objective.snapshot()).dump() + "\n");
  };

  PortfolioOptions po;
  if (!opt.global.empty()) po.global_algorithms = opt.global;
  po.seeds_per_algorithm = opt.seeds_per_algorithm;
  po.global_share = opt.global_share;
  po.race_share = opt.race_share;
  po.polish_count = opt.polish_candidates;
  po.budget = opt.budget;
  po.seed = opt.seed;
  if (opt.time_limit > 0) {
    po.deadline = t0 + std::chrono::duration_cast<Clock::duration>(Seconds(opt.time_limit));
  }
  po.stop = options.stop;
  po.pruning = opt.pruning;
  // the start (the experiment's values, or a warm start's) is always a candidate, so a
  // job never returns gains worse than those it started from
  po.start = spec.space.to_internal(spec.warm_start ? *spec.warm_start : spec.space.start_values());
  // search indices below global_count are the global stage (racers and continuation)
  const std::size_t global_count = [&] {
    if (opt.pipeline == "single") return std::size_t{1};
    const PortfolioPlan plan =
        plan_portfolio(objective, po, po.start ? objective.simulations_per_evaluation() : 0);
    return plan.racers + (plan.continues ? 1 : 0);
  }();
  po.observer = [&](const EvaluationRecord& r) {
    // a continued search replays its race from memory: those calls ran no simulation
    // and are already in the file under the race's search
    if (r.evaluation.simulations == 0 && r.evaluation.status != EvaluationStatus::failed) return;
    std::lock_guard guard(mutex);
    rows.push_back(
        {r.search_index, r.sequence, std::vector<double>(r.z.begin(), r.z.end()), r.evaluation});
    simulations += r.evaluation.simulations;
    if (r.evaluation.status != EvaluationStatus::pruned) best = std::min(best, r.evaluation.cost);
    if (r.search_index != Candidate::warm_start && r.search_index >= global_count) stage = "polish";
    report_progress(false);
    if (Seconds(Clock::now() - last_checkpoint).count() >= options.checkpoint_interval) {
      last_checkpoint = Clock::now();
      write_checkpoint();
    }
  };

  LocalBackend backend;
  std::vector<json> stages;
  std::vector<double> best_z;
  double best_cost = INFINITY;
  bool interrupted = false;
  std::vector<std::string> algorithm_of(global_count);
  std::map<std::size_t, long> per_search;  // simulations of each search
  const auto stage_of = [&](const SearchOutcome& o, const std::string& name) {
    per_search[o.search_index] += o.simulations;
    return outcome_json(o, name);
  };
  try {
    if (opt.pipeline == "single") {
      const NloptSearchResult r = run_single_algorithm(objective, backend, opt.algorithm, po);
      stages.push_back(stage_of(r, "single"));
      best_z = r.best_z;
      best_cost = r.best_cost;
      interrupted = r.stop_reason == "interrupted" || r.stop_reason == "deadline";
      algorithm_of[0] = r.algorithm;
    } else {
      const PortfolioResult r = run_portfolio(objective, backend, po);
      for (const NloptSearchResult& g : r.global) {
        stages.push_back(stage_of(g, "global"));
        if (g.search_index < algorithm_of.size()) algorithm_of[g.search_index] = g.algorithm;
      }
      for (const PolishRun& p : r.polish) {
        json j = stage_of(p.outcome(), "polish");
        j["from_search"] = p.candidate.search_index == Candidate::warm_start
                               ? json("warm start")
                               : json(p.candidate.search_index);
        j["from_cost"] = p.candidate.cost;
        stages.push_back(j);
      }
      best_z = r.best_z;
      best_cost = r.best_cost;
      interrupted = r.interrupted;
    }
  } catch (const std::invalid_argument& e) {
    throw InputError(spec.source + ": optimiser: " + e.what());
  }
  if (options.stop && options.stop->load()) interrupted = true;
  const double search_seconds = Seconds(Clock::now() - t0).count();
  {
    std::lock_guard guard(mutex);
    stage = "report";
    report_progress(true);
  }
  write_checkpoint();

  // ---- the result, in full on every scenario (no pruning)
  const std::vector<double> start_values =
      spec.warm_start ? *spec.warm_start : spec.space.start_values();
  const std::vector<double> tuned_values =
      best_z.empty() ? start_values : spec.space.to_physical(best_z);
  double train_start = 0, train_tuned = 0, hold_start = NAN, hold_tuned = NAN;
  const auto train_start_runs = training.report(start_values, &train_start);
  const auto train_tuned_runs = training.report(tuned_values, &train_tuned);
  std::vector<ScenarioRun> hold_start_runs, hold_tuned_runs;
  if (holdout) {
    hold_start_runs = holdout->report(start_values, &hold_start);
    hold_tuned_runs = holdout->report(tuned_values, &hold_tuned);
  }

  // ---- nominal runs of the base experiment: exactly what `simulate` runs
  const json tuned_doc = spec.experiment_with(tuned_values);
  const json start_doc = spec.experiment_with(start_values);
  const Experiment tuned_ex = spec.load(tuned_doc, "tuned_experiment.json");
  const Experiment start_ex = spec.load(start_doc, "start experiment");
  RunOptions ro = tuned_ex.run_options;
  ro.record_trace = options.plots;
  const SimulationResult tuned_nominal = simulate(tuned_ex.closed_loop(), tuned_ex.scenario, ro);
  const SimulationResult start_nominal = simulate(start_ex.closed_loop(), start_ex.scenario, ro);
  const json nominal = result_to_json(tuned_ex, tuned_nominal);

  // ---- evaluations.csv, sorted: the file does not depend on scheduling
  std::sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) {
    const auto sa = a.search == Candidate::warm_start ? 0 : a.search + 1;
    const auto sb = b.search == Candidate::warm_start ? 0 : b.search + 1;
    return sa != sb ? sa < sb : a.sequence < b.sequence;
  });
  std::int64_t pruned = 0, failed = 0, diverged = 0;
  {
    std::ostringstream csv;
    csv << "stage,search,algorithm,sequence";
    for (const TunedParameter& p : spec.space.parameters()) csv << "," << csv_field(p.path);
    csv << ",cost,status\n";
    for (const Row& r : rows) {
      const bool warm = r.search == Candidate::warm_start;
      const bool global = !warm && r.search < global_count;
      csv << (warm     ? "warm_start"
              : global ? "global"
                       : "polish")
          << "," << (warm ? std::string("-") : std::to_string(r.search)) << ","
          << (global ? algorithm_of[r.search]
              : warm ? std::string("-")
                     : std::string("polish"))
          << "," << r.sequence;
      for (double v : spec.space.to_physical(r.z)) csv << "," << number(v);
      csv << "," << number(r.evaluation.cost) << "," << to_string(r.evaluation.status) << "\n";
      pruned += r.evaluation.status == EvaluationStatus::pruned;
      failed += r.evaluation.status == EvaluationStatus::failed;
      diverged += r.evaluation.status == EvaluationStatus::diverged;
    }
    write_file_atomically(out / "evaluations.csv", csv.str());
  }
  // convergence.csv: best so far against simulations, per search
  std::vector<ConvergencePoint> convergence;
  {
    std::ostringstream csv;
    csv << "search,label,simulations,best_cost\n";
    std::unordered_map<std::size_t, std::pair<std::int64_t, double>> state;
    std::vector<std::size_t> order;
    for (const Row& r : rows) {
      if (r.search == Candidate::warm_start) continue;
      auto [it, fresh] = state.try_emplace(r.search, 0, INFINITY);
      if (fresh) order.push_back(r.search);
      it->second.first += r.evaluation.simulations;
      if (r.evaluation.status != EvaluationStatus::pruned &&
          r.evaluation.cost < it->second.second) {
        it->second.second = r.evaluation.cost;
        const bool global = r.search < global_count;
        const std::string label = global ? algorithm_of[r.search]
                                         : "polish " + std::to_string(r.search - global_count + 1);
        csv << r.search << "," << csv_field(label) << "," << it->second.first << ","
            << number(r.evaluation.cost) << "\n";
        convergence.push_back(
            {r.search, label, static_cast<long>(it->second.first), r.evaluation.cost});
      }
    }
    write_file_atomically(out / "convergence.csv", csv.str());
  }

  // ---- gains.json, tuned_experiment.json, base_experiment.json
  json parameters = json::array();
  for (std::size_t i = 0; i < spec.space.size(); ++i) {
    const TunedParameter& p = spec.space.parameters()[i];
    parameters.push_back({{"path", p.path},
                          {"value", tuned_values[i]},
                          {"start", start_values[i]},
                          {"min", p.min},
                          {"max", p.max},
                          {"scale", to_string(p.scale)}});
  }
  json scenarios = scenario_runs_json(train_tuned_runs, "training");
  for (const json& h : scenario_runs_json(hold_tuned_runs, "holdout")) scenarios.push_back(h);
  const auto finite_or_null = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  json cost = {{"training", train_tuned},
               {"holdout", finite_or_null(hold_tuned)},
               {"start_training", train_start},
               {"start_holdout", finite_or_null(hold_start)},
               {"search_best", finite_or_null(best_cost)}};
  const long evaluations = static_cast<long>(rows.size());
  json gains = {{"syntune_gains", kGainsFormat},
                {"syntune_version", options.syntune_version},
                {"name", spec.name},
                {"plant_type", tuned_doc["plant"]["type"]},
                {"controller_type", tuned_doc["controller"]["type"]},
                {"channels", spec.channels},
                {"controller", tuned_doc["controller"]},
                {"parameters", parameters},
                {"cost", cost},
                {"scenarios", scenarios},
                {"nominal",
                 {{"status", nominal["status"]},
                  {"end_time", nominal["end_time"]},
                  {"channels", nominal["channels"]}}},
                {"optimiser", {{"pipeline", opt.pipeline}, {"stages", stages}}},
                {"seed", opt.seed},
                {"evaluations", evaluations},
                {"simulations", simulations},
                {"interrupted", interrupted},
                {"base_experiment", {{"source", spec.base_source}, {"document", spec.base}}},
                {"tuning_file", {{"source", spec.source}, {"document", spec.document}}}};
  write_file_atomically(out / "tuned_experiment.json", tuned_doc.dump(2) + "\n");
  write_file_atomically(out / "base_experiment.json", spec.base.dump(2) + "\n");
  write_file_atomically(out / "gains.json", gains.dump(2) + "\n");

  // ---- plots (gnuplot missing or failing is reported, not fatal)
  std::vector<std::string> plot_messages;
  if (options.plots) {
    try {
      write_file_atomically(out / "trace_start.csv", trace_to_csv(start_nominal.trace));
      write_file_atomically(out / "trace_tuned.csv", trace_to_csv(tuned_nominal.trace));
      for (const fs::path& p : plot_tuned_against_start(tuned_ex, out))
        plot_messages.push_back(p.string());
      plot_messages.push_back(plot_convergence(out).string());
    } catch (const std::exception& e) {
      plot_messages.push_back(std::string("plots skipped: ") + e.what());
    }
  }

  // ---- the printed summary
  const double seconds = Seconds(Clock::now() - t0).count();
  std::ostringstream rep;
  rep << "syntune tune: " << spec.name << ": " << spec.space.size() << " parameters, "
      << spec.scenarios.size() << " training and " << spec.holdout.size()
      << " held-out scenario(s), budget " << opt.budget << " simulations, " << threads
      << " thread(s)\n";
  rep << std::left << std::setw(8) << "stage" << std::setw(7) << "search" << std::setw(16)
      << "algorithm" << std::right << std::setw(13) << "best cost" << std::setw(7) << "evals"
      << std::setw(7) << "sims" << std::setw(8) << "pruned"
      << "  stop\n";
  for (const json& s : stages) {
    rep << std::left << std::setw(8) << s["stage"].get<std::string>() << std::setw(7)
        << s["search"].get<std::size_t>() << std::setw(16) << s["algorithm"].get<std::string>()
        << std::right << std::setw(13)
        << (s["best_cost"].is_null() ? std::string("-") : short_number(s["best_cost"]))
        << std::setw(7) << s["evaluations"].get<long>() << std::setw(7)
        << s["simulations"].get<long>() << std::setw(8) << s["status_counts"]["pruned"].get<long>()
        << "  " << s["stop_reason"].get<std::string>() << "\n";
  }
  rep << "cost on the training scenarios: " << short_number(train_start) << " (start) -> "
      << short_number(train_tuned) << " (tuned)\n";
  if (holdout) {
    rep << "cost on the held-out scenarios: " << short_number(hold_start) << " (start) -> "
        << short_number(hold_tuned) << " (tuned)\n";
  }
  rep << evaluations << " evaluations, " << simulations << " simulations in "
      << short_number(search_seconds) << " s ("
      << short_number(static_cast<double>(simulations) / search_seconds)
      << " simulations/s); pruned " << pruned << ", diverged " << diverged << ", failed " << failed;
  if (objective.replayed() > 0) rep << "; " << objective.replayed() << " from the checkpoint";
  rep << (interrupted ? "; INTERRUPTED: best so far" : "") << "\n";
  rep << std::left << std::setw(44) << "parameter" << std::right << std::setw(13) << "start"
      << std::setw(13) << "tuned"
      << "  range\n";
  for (std::size_t i = 0; i < spec.space.size(); ++i) {
    const TunedParameter& p = spec.space.parameters()[i];
    rep << std::left << std::setw(44) << p.path << std::right << std::setw(13)
        << short_number(start_values[i]) << std::setw(13) << short_number(tuned_values[i]) << "  ["
        << short_number(p.min) << ", " << short_number(p.max) << "] " << to_string(p.scale) << "\n";
  }
  for (const std::string& m : plot_messages) rep << "plot " << m << "\n";

  json summary = {
      {"syntune_tuning_summary", 1},
      {"name", spec.name},
      {"outcome", interrupted ? "interrupted" : "completed"},
      {"stages", stages},
      {"cost", cost},
      {"parameters", parameters},
      {"scenarios", scenarios},
      {"start_scenarios", scenario_runs_json(train_start_runs, "training")},
      {"evaluations", evaluations},
      {"simulations", simulations},
      {"pruned", pruned},
      {"diverged", diverged},
      {"failed", failed},
      {"replayed_from_checkpoint", objective.replayed()},
      {"threads", threads},
      {"search_seconds", search_seconds},
      {"seconds", seconds},
      {"simulations_per_second", static_cast<double>(simulations) / std::max(search_seconds, 1e-9)},
      {"nominal", gains["nominal"]}};
  for (const json& h : scenario_runs_json(hold_start_runs, "holdout"))
    summary["start_scenarios"].push_back(h);
  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");  // last: the set is complete
  if (!interrupted) {
    std::error_code ec;
    fs::remove(out / "checkpoint.json", ec);
  }

  TuningJobResult result;
  result.outcome = interrupted ? TuningOutcome::interrupted : TuningOutcome::completed;
  result.summary = std::move(summary);
  result.report = rep.str();
  result.resumed_evaluations = objective.replayed();
  result.start_values = start_values;
  result.tuned_values = tuned_values;
  result.training_cost = train_tuned;
  result.start_training_cost = train_start;
  result.holdout_cost = std::isfinite(hold_tuned) ? hold_tuned : NAN;
  result.start_holdout_cost = std::isfinite(hold_start) ? hold_start : NAN;
  result.simulations = simulations;
  result.training_runs = train_tuned_runs;
  result.holdout_runs = hold_tuned_runs;
  result.convergence = std::move(convergence);
  result.search_simulations.assign(per_search.begin(), per_search.end());
  return result;
}

}  // namespace syntune::tuner
