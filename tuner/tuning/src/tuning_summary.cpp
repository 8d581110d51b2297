#include "syntune/tuner/tuning_summary.hpp"

#include "syntune/tuner/gains_file.hpp"

#include "report_text.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

namespace syntune::tuner {

using namespace syntune::optimisers;

using nlohmann::json;

namespace {

// A tuned value within this share of its range (in the searches' coordinates) of a bound
// is said to lie at it: a search that presses against a bound ends within rounding of it
// or, for a local search that converges towards it, a little inside.
constexpr double kNearBoundShare = 0.01;

using report_text::one_line;
using report_text::short_number;

json finite_or_null(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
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

void stage_table(std::ostream& rep, const std::vector<StageSummary>& stages) {
  rep << std::left << std::setw(8) << "stage" << std::setw(7) << "search" << std::setw(16)
      << "algorithm" << std::right << std::setw(13) << "best cost" << std::setw(7) << "evals"
      << std::setw(7) << "sims" << std::setw(8) << "pruned"
      << "  stop\n";
  for (const StageSummary& s : stages) {
    rep << std::left << std::setw(8) << s.stage << std::setw(7) << s.search_index << std::setw(16)
        << s.algorithm << std::right << std::setw(13)
        << (std::isfinite(s.best_cost) ? short_number(s.best_cost) : std::string("-"))
        << std::setw(7) << s.evaluations << std::setw(7) << s.simulations << std::setw(8)
        << s.status_counts.pruned << "  " << s.stop_reason.text() << "\n";
  }
}

void parameter_table(std::ostream& rep, const std::vector<TunedValue>& parameters) {
  rep << std::left << std::setw(44) << "parameter" << std::right << std::setw(13) << "start"
      << std::setw(13) << "tuned"
      << "  range\n";
  for (const TunedValue& p : parameters) {
    rep << std::left << std::setw(44) << p.path << std::right << std::setw(13)
        << short_number(p.start) << std::setw(13) << short_number(p.tuned) << "  ["
        << short_number(p.min) << ", " << short_number(p.max) << "] " << to_string(p.scale) << "\n";
  }
}

void scenario_table(std::ostream& rep, const char* set, const std::vector<ScenarioRun>& start,
                    const std::vector<ScenarioRun>& tuned) {
  for (std::size_t s = 0; s < tuned.size() && s < start.size(); ++s) {
    rep << set << " scenario " << one_line(tuned[s].name) << ": cost "
        << short_number(start[s].cost) << " (start) -> " << short_number(tuned[s].cost)
        << " (tuned), " << to_string(tuned[s].result.status);
    for (std::size_t c = 0; c < tuned[s].result.channels.size(); ++c) {
      const double before =
          c < start[s].result.channels.size() ? start[s].result.channels[c].rmse_e : NAN;
      rep << "; RMSE e[" << c + 1 << "] " << short_number(before) << " -> "
          << short_number(tuned[s].result.channels[c].rmse_e);
    }
    rep << "\n";
  }
}

// A set of more than kListedScenarios scenarios (a Monte-Carlo draw) is summarised: per
// requirement its worst scenario (least margin) and how many met it; the costs by their
// median, 90th percentile (nearest rank) and worst.
constexpr std::size_t kListedScenarios = 4;

void requirement_table(std::ostream& rep, const std::vector<Requirement>& requirements,
                       const std::vector<RequirementCheck>& checks) {
  if (requirements.empty()) return;
  rep << std::left << std::setw(36) << "requirement" << std::setw(10) << "set" << std::setw(16)
      << "scenario" << std::right << std::setw(13) << "start" << std::setw(13) << "tuned"
      << std::setw(13) << "margin"
      << "\n";
  const auto row = [&](const RequirementCheck& c, const std::string& scenario,
                       const std::string& verdict) {
    const Requirement& r = requirements[c.requirement];
    rep << std::left << std::setw(36) << (r.label() + (r.hard ? " (hard)" : " (soft)"))
        << std::setw(10) << c.set << std::setw(16) << one_line(scenario) << std::right
        << std::setw(13) << short_number(c.start) << std::setw(13) << short_number(c.tuned)
        << std::setw(13) << short_number(c.margin) << "  " << verdict << "\n";
  };
  for (std::size_t i = 0; i < checks.size();) {
    std::size_t j = i;
    while (j < checks.size() && checks[j].requirement == checks[i].requirement &&
           checks[j].set == checks[i].set)
      ++j;
    if (j - i <= kListedScenarios) {
      for (std::size_t k = i; k < j; ++k)
        row(checks[k], checks[k].scenario, checks[k].met ? "met" : "NOT MET");
    } else {
      std::size_t worst = i, met = 0;
      for (std::size_t k = i; k < j; ++k) {
        met += checks[k].met;
        if (!(checks[k].margin >= checks[worst].margin)) worst = k;
      }
      row(checks[worst], "worst: " + checks[worst].scenario,
          "met on " + std::to_string(met) + " of " + std::to_string(j - i));
    }
    i = j;
  }
}

std::string cost_distribution(const std::vector<ScenarioRun>& runs) {
  std::vector<std::pair<double, std::string>> costs;
  for (const ScenarioRun& r : runs) costs.emplace_back(r.cost, r.name);
  std::stable_sort(costs.begin(), costs.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  const std::size_t n = costs.size();
  const double median =
      n % 2 ? costs[n / 2].first : 0.5 * (costs[n / 2 - 1].first + costs[n / 2].first);
  const std::size_t p90 = static_cast<std::size_t>(std::ceil(0.9 * static_cast<double>(n))) - 1;
  std::ostringstream os;
  os << "median " << short_number(median) << ", 90th percentile " << short_number(costs[p90].first)
     << ", worst " << short_number(costs.back().first) << " (" << one_line(costs.back().second)
     << ")";
  return os.str();
}

void distribution_lines(std::ostream& rep, const char* set, const std::vector<ScenarioRun>& start,
                        const std::vector<ScenarioRun>& tuned) {
  if (tuned.size() <= kListedScenarios || start.size() != tuned.size()) return;
  rep << set << " scenarios' costs (" << tuned.size() << "): start " << cost_distribution(start)
      << "; tuned " << cost_distribution(tuned) << "\n";
}

void diverging_start_warnings(const TuningSummary& s, std::vector<std::string>& out) {
  for (const auto& [set, runs] : {std::pair{"training", &s.start_training_runs},
                                  std::pair{"held-out", &s.start_holdout_runs}}) {
    std::size_t diverged = 0;
    const ScenarioRun* first = nullptr;
    for (const ScenarioRun& r : *runs) {
      if (!r.result.diverged()) continue;
      ++diverged;
      if (!first) first = &r;
    }
    if (!first) continue;
    std::ostringstream w;
    w << "the start diverges on " << diverged << " of " << runs->size() << " " << set
      << " scenario(s) (first '" << one_line(first->name)
      << "' at t = " << short_number(first->result.end_time)
      << " s): its costs are penalties, not figures to compare with";
    out.push_back(w.str());
  }
}

void chattering_warnings(const TuningSummary& s, std::vector<std::string>& out) {
  const std::size_t channels =
      s.training_runs.empty() ? 0 : s.training_runs[0].result.channels.size();
  for (std::size_t c = 0; c < channels; ++c) {
    // a smoothness requirement on the channel already bounds what it may do
    const bool bounded =
        std::any_of(s.requirements.begin(), s.requirements.end(), [&](const Requirement& r) {
          return r.channel == c && (r.metric == RequirementMetric::ripple_rms ||
                                    r.metric == RequirementMetric::ripple_peak_to_peak ||
                                    r.metric == RequirementMetric::total_variation ||
                                    r.metric == RequirementMetric::hf_power_share);
        });
    if (bounded) continue;
    const ScenarioRun* worst = nullptr;
    const ScenarioRun* worst_start = nullptr;
    double worst_ratio = 0.0;
    for (std::size_t k = 0; k < s.training_runs.size() && k < s.start_training_runs.size(); ++k) {
      const auto& tuned = s.training_runs[k].result.channels;
      const auto& start = s.start_training_runs[k].result.channels;
      // a start that diverged has partial metrics: no comparison
      if (c >= tuned.size() || c >= start.size() || s.start_training_runs[k].result.diverged())
        continue;
      const double tv = tuned[c].total_variation, tv0 = start[c].total_variation;
      const double rip = tuned[c].ripple_rms, rip0 = start[c].ripple_rms;
      if (!(tv > 2.0 * tv0 && rip > 2.0 * rip0)) continue;
      const double ratio = rip0 > 0.0 ? rip / rip0 : INFINITY;
      if (!worst || ratio > worst_ratio) {
        worst = &s.training_runs[k];
        worst_start = &s.start_training_runs[k];
        worst_ratio = ratio;
      }
    }
    if (!worst) continue;
    const ChannelMetrics& t = worst->result.channels[c];
    const ChannelMetrics& b = worst_start->result.channels[c];
    std::ostringstream w;
    w << "input " << c + 1 << " chatters more than at the start on scenario '"
      << one_line(worst->name) << "': TV(u) " << short_number(b.total_variation) << " -> "
      << short_number(t.total_variation) << ", ripple RMS " << short_number(b.ripple_rms) << " -> "
      << short_number(t.ripple_rms) << " (input units), HF share "
      << short_number(100.0 * b.hf_power_share) << " % -> "
      << short_number(100.0 * t.hf_power_share)
      << " %; a ripple_rms or total_variation requirement keeps it smooth";
    out.push_back(w.str());
  }
}

std::string drift_text(const TuningSummary& s, const ParameterDrift& d) {
  std::ostringstream w;
  w << "a " << (d.drift > 0 ? "+" : "") << short_number(100.0 * d.drift) << " % drift of "
    << s.parameters[d.parameter].path;
  return w.str();
}

// One warning per drift that diverges or breaks a hard requirement the tuned point meets.
void drift_warnings(const TuningSummary& s, std::vector<std::string>& out) {
  if (!s.sensitivity) return;
  const Sensitivity& sens = *s.sensitivity;
  for (const ParameterDrift& d : sens.drifts) {
    if (d.diverged) {
      out.push_back(drift_text(s, d) +
                    " diverges on a training scenario: the tuned point sits close to a "
                    "stability limit");
      continue;
    }
    std::ostringstream broken;
    for (std::size_t q = 0; q < s.requirements.size() && q < d.worst_margins.size(); ++q) {
      if (!s.requirements[q].hard || !(sens.worst_margins[q] >= 0.0) || d.worst_margins[q] >= 0.0)
        continue;
      broken << (broken.tellp() > 0 ? ", " : "") << s.requirements[q].label() << " (worst margin "
             << short_number(sens.worst_margins[q]) << " -> " << short_number(d.worst_margins[q])
             << ")";
    }
    if (broken.tellp() > 0)
      out.push_back(drift_text(s, d) + " breaks " + broken.str() + ": the margin is thin");
  }
}

void sensitivity_table(std::ostream& rep, const TuningSummary& s) {
  if (!s.sensitivity) return;
  const Sensitivity& sens = *s.sensitivity;
  rep << "sensitivity: training cost after a drift of each tuned value by -/+"
      << short_number(100.0 * sens.drift) << " % (" << sens.simulations
      << " simulations beyond the budget), tuned " << short_number(sens.cost) << "\n";
  const bool ranked = has_hard_requirement(s.requirements);
  for (std::size_t i = 0; i + 1 < sens.drifts.size(); i += 2) {
    rep << "  " << std::left << std::setw(40) << s.parameters[sens.drifts[i].parameter].path
        << std::right;
    for (std::size_t k = i; k < i + 2; ++k) {
      const ParameterDrift& d = sens.drifts[k];
      std::ostringstream cell;
      if (d.diverged) {
        cell << "diverges";
      } else if (ranked && !d.feasible) {
        cell << "infeasible";
      } else {
        double change = std::round(1000.0 * (d.cost - sens.cost) / std::abs(sens.cost)) / 10.0;
        if (change == 0.0) change = 0.0;  // no "-0.0"
        cell << short_number(d.cost) << " (" << (change >= 0 ? "+" : "") << std::fixed
             << std::setprecision(1) << change << " %)";
      }
      if (d.clamped) cell << " at bound";
      rep << " " << std::setw(26) << cell.str();
    }
    rep << "\n";
  }
}

}  // namespace

std::string bound_proximity(const TunedValue& v) {
  const bool log = v.scale == ParameterScale::log && v.min > 0 && v.tuned > 0;
  const auto coordinate = [log](double x) { return log ? std::log10(x) : x; };
  const double range = coordinate(v.max) - coordinate(v.min);
  if (!(range > 0)) return "";
  const double from_low = (coordinate(v.tuned) - coordinate(v.min)) / range,
               from_high = (coordinate(v.max) - coordinate(v.tuned)) / range;
  const bool low = from_low <= from_high;
  const double share = low ? from_low : from_high;
  if (share < 0) return "lies outside its range";
  if (!(share <= kNearBoundShare)) return "";  // NaN too
  std::ostringstream w;
  if (share < 5e-5) {  // 0.005 % of the range, the least the phrase below prints
    w << "sits on its " << (low ? "lower" : "upper") << " bound";
  } else {
    w << "lies " << std::setprecision(2) << std::defaultfloat << 100.0 * share << " % of its "
      << (log ? "log " : "") << "range from its " << (low ? "lower" : "upper") << " bound "
      << short_number(low ? v.min : v.max);
  }
  return w.str();
}

std::vector<std::string> result_warnings(const TuningSummary& s,
                                         std::int64_t simulations_per_evaluation) {
  std::vector<std::string> out;
  const std::size_t p = s.parameters.size();
  const std::int64_t affordable = s.budget / std::max<std::int64_t>(1, simulations_per_evaluation);
  if (affordable < static_cast<std::int64_t>(50 * p)) {
    std::ostringstream w;
    w << "the budget affords " << affordable << " evaluations for " << p
      << " parameters, below 50 per parameter (" << 50 * p
      << "): the tuned values are unlikely to be converged";
    out.push_back(w.str());
  }
  if (!s.feasible()) {
    double V = 0.0;
    for (const RequirementCheck& c : s.requirement_checks) {
      const Requirement& r = s.requirements[c.requirement];
      if (c.set == "training" && r.hard) V += std::max(0.0, -c.margin) / r.scale;
    }
    std::ostringstream w;
    w << "no feasible point found: the tuned values are the least-violating candidate the "
         "searches met (hard requirements NOT MET above; total normalised violation "
      << short_number(V) << " over the training scenarios)";
    out.push_back(w.str());
  }
  diverging_start_warnings(s, out);
  chattering_warnings(s, out);
  drift_warnings(s, out);
  for (const TunedValue& v : s.parameters) {
    const std::string near = bound_proximity(v);
    if (near.empty()) continue;
    out.push_back(v.path + " = " + short_number(v.tuned) + " " + near +
                  ": the best value may lie beyond the range [" + short_number(v.min) + ", " +
                  short_number(v.max) + "]");
  }
  return out;
}

const char* to_string(TuningOutcome outcome) {
  switch (outcome) {
    case TuningOutcome::interrupted:
      return "interrupted";
    case TuningOutcome::time_limit:
      return "time limit";
    case TuningOutcome::completed:
      break;
  }
  return "completed";
}

std::vector<double> TuningSummary::start_values() const {
  std::vector<double> v;
  for (const TunedValue& p : parameters) v.push_back(p.start);
  return v;
}

std::vector<double> TuningSummary::tuned_values() const {
  std::vector<double> v;
  for (const TunedValue& p : parameters) v.push_back(p.tuned);
  return v;
}

std::string TuningSummary::brief_report() const {
  std::ostringstream rep;
  rep << "syntune tune: " << one_line(name) << ": " << parameters.size() << " parameters, "
      << training_scenarios << " training and " << holdout_scenarios
      << " held-out scenario(s), budget " << budget << " simulations, " << threads
      << " thread(s)\n";
  stage_table(rep, stages);
  if (!cost_scales.empty()) {
    rep << "cost terms divided by their start values (normalise: start):";
    for (std::size_t i = 0; i < cost_scales.size(); ++i) {
      rep << (i ? "," : "") << " " << cost_scales[i].first << " "
          << (cost_scales[i].second > 0.0 ? short_number(cost_scales[i].second)
                                          : std::string("(0 at the start: not scaled)"));
    }
    rep << "\n";
  }
  // with hard requirements an infeasible candidate's "cost" is its rank (cost.hpp), above
  // the divergence penalty
  const bool ranked = has_hard_requirement(requirements);
  const auto state = [&](const char* set, bool tuned) {
    if (!ranked) return "";
    return feasible_on(set, tuned) ? ", feasible" : ", INFEASIBLE: a rank, not a cost";
  };
  rep << "cost on the training scenarios: " << short_number(cost.start_training) << " (start"
      << state("training", false) << ") -> " << short_number(cost.training) << " (tuned"
      << state("training", true) << ")\n";
  if (holdout_scenarios > 0) {
    rep << "cost on the held-out scenarios: " << short_number(cost.start_holdout) << " (start"
        << state("holdout", false) << ") -> " << short_number(cost.holdout) << " (tuned"
        << state("holdout", true) << ")\n";
  }
  rep << evaluations << " evaluations, " << simulations << " simulations in "
      << short_number(search_seconds) << " s ("
      << short_number(static_cast<double>(simulations) / search_seconds)
      << " simulations/s); pruned " << pruned << ", diverged " << diverged << ", failed " << failed;
  if (replayed_from_checkpoint > 0)
    rep << "; " << replayed_from_checkpoint << " from the checkpoint";
  rep << (outcome == TuningOutcome::interrupted  ? "; INTERRUPTED: best so far"
          : outcome == TuningOutcome::time_limit ? "; TIME LIMIT reached: best so far"
                                                 : "")
      << "\n";
  if (!timings.empty()) {
    rep << "threads busy (CPU time, this process's and its children's, / wall time x " << threads
        << (threads == 1 ? " thread" : " threads") << "):";
    for (std::size_t i = 0; i < timings.size(); ++i) {
      rep << (i ? "," : "") << " " << timings[i].stage << " "
          << static_cast<int>(std::lround(100.0 * timings[i].utilisation(threads))) << " % of "
          << short_number(timings[i].wall_seconds) << " s";
    }
    rep << "\n";
  }
  distribution_lines(rep, "training", start_training_runs, training_runs);
  distribution_lines(rep, "held-out", start_holdout_runs, holdout_runs);
  parameter_table(rep, parameters);
  requirement_table(rep, requirements, requirement_checks);
  sensitivity_table(rep, *this);
  for (const std::string& w : warnings) rep << "warning: " << w << "\n";
  for (const std::string& m : plots) rep << "plot " << m << "\n";
  return rep.str();
}

std::string TuningSummary::full_report() const {
  std::ostringstream rep;
  rep << brief_report();
  scenario_table(rep, "training", start_training_runs, training_runs);
  scenario_table(rep, "held-out", start_holdout_runs, holdout_runs);
  return rep.str();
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

json stages_json(const std::vector<StageSummary>& stages) {
  json out = json::array();
  for (const StageSummary& s : stages) {
    json j = {{"stage", s.stage},
              {"search", s.search_index},
              {"algorithm", s.algorithm},
              {"best_cost", finite_or_null(s.best_cost)},
              {"evaluations", s.evaluations},
              {"simulations", s.simulations},
              {"stop_reason", s.stop_reason.text()},
              {"status_counts",
               {{"ok", s.status_counts.ok},
                {"diverged", s.status_counts.diverged},
                {"pruned", s.status_counts.pruned},
                {"failed", s.status_counts.failed}}}};
    if (s.stage == "polish") {
      j["from_search"] = s.polish_from_warm_start ? json("warm start") : json(s.polish_from_search);
      j["from_cost"] = s.polish_from_cost;
    }
    out.push_back(std::move(j));
  }
  return out;
}

json parameters_json(const std::vector<TunedValue>& parameters) {
  json out = json::array();
  for (const TunedValue& p : parameters) {
    out.push_back({{"path", p.path},
                   {"value", p.tuned},
                   {"start", p.start},
                   {"min", p.min},
                   {"max", p.max},
                   {"scale", to_string(p.scale)}});
  }
  return out;
}

json gains_header(const TuningSpec& spec, const json& tuned_doc,
                  const std::vector<TunedValue>& parameters, std::uint64_t seed, long evaluations,
                  long simulations, bool interrupted, const std::string& version) {
  json gains = {{"syntune_gains", kGainsFormat},
                {"syntune_version", version},
                {"name", spec.name},
                {"plant_type", tuned_doc["plant"]["type"]},
                {"controller_type", tuned_doc["controller"]["type"]},
                {"channels", spec.channels},
                {"controller", tuned_doc["controller"]},
                {"parameters", parameters_json(parameters)},
                {"seed", seed},
                {"evaluations", evaluations},
                {"simulations", simulations},
                {"interrupted", interrupted},
                {"base_experiment", {{"source", spec.base_source}, {"document", spec.base}}},
                {"tuning_file", {{"source", spec.source}, {"document", spec.document}}}};
  const std::string equations = expression_plant_identity(spec.resolved["plant"]);
  if (!equations.empty()) gains["plant_equations"] = equations;
  return gains;
}

json costs_json(const TuningCosts& cost) {
  return {{"training", cost.training},
          {"holdout", finite_or_null(cost.holdout)},
          {"start_training", cost.start_training},
          {"start_holdout", finite_or_null(cost.start_holdout)},
          {"search_best", finite_or_null(cost.search_best)}};
}

json timings_json(const TuningSummary& s) {
  json out = json::array();
  for (const optimisers::StageTiming& t : s.timings) {
    out.push_back({{"stage", t.stage},
                   {"wall_seconds", t.wall_seconds},
                   {"cpu_seconds", t.cpu_seconds},
                   {"utilisation", t.utilisation(s.threads)}});
  }
  return out;
}

bool TuningSummary::feasible_on(const std::string& set, bool tuned) const {
  for (const RequirementCheck& c : requirement_checks) {
    if (c.set == set && requirements[c.requirement].hard && !(tuned ? c.met : c.start_met))
      return false;
  }
  return true;
}

std::vector<RequirementCheck> check_requirements(const std::vector<Requirement>& requirements,
                                                 const std::vector<ScenarioRun>& start,
                                                 const std::vector<ScenarioRun>& tuned,
                                                 const std::string& set) {
  std::vector<RequirementCheck> out;
  for (std::size_t q = 0; q < requirements.size(); ++q) {
    const Requirement& r = requirements[q];
    for (std::size_t s = 0; s < tuned.size(); ++s) {
      RequirementCheck c;
      c.requirement = q;
      c.set = set;
      c.scenario = tuned[s].name;
      const SimulationResult& t = tuned[s].result;
      c.tuned = r.value(t, t.end_time);
      if (s < start.size()) {
        const SimulationResult& b = start[s].result;
        c.start = r.value(b, b.end_time);
        c.start_met = !b.diverged() && r.margin_on(b, b.end_time) >= 0.0;
      }
      c.margin = r.margin_on(t, t.end_time);
      c.met = !t.diverged() && c.margin >= 0.0;
      out.push_back(c);
    }
  }
  return out;
}

json requirements_json(const TuningSummary& s) {
  json out = json::array();
  for (std::size_t q = 0; q < s.requirements.size(); ++q) {
    const Requirement& r = s.requirements[q];
    json checks = json::array();
    for (const RequirementCheck& c : s.requirement_checks) {
      if (c.requirement != q) continue;
      checks.push_back({{"set", c.set},
                        {"scenario", c.scenario},
                        {"start", finite_or_null(c.start)},
                        {"tuned", finite_or_null(c.tuned)},
                        {"margin", finite_or_null(c.margin)},
                        {"met", c.met},
                        {"start_met", c.start_met}});
    }
    out.push_back({{"requirement", r.label()},
                   {"metric", to_string(r.metric)},
                   {"channel", r.channel + 1},
                   {r.upper ? "max" : "min", r.limit},
                   {"kind", r.hard ? "hard" : "soft"},
                   {"weight", r.hard ? json(nullptr) : json(r.weight)},
                   {"scale", r.scale},
                   {"checks", checks}});
  }
  return out;
}

json sensitivity_json(const TuningSummary& s) {
  if (!s.sensitivity) return nullptr;
  const Sensitivity& sens = *s.sensitivity;
  json drifts = json::array();
  for (const ParameterDrift& d : sens.drifts) {
    json margins = json::array();
    for (double m : d.worst_margins) margins.push_back(finite_or_null(m));
    drifts.push_back({{"parameter", s.parameters[d.parameter].path},
                      {"drift", d.drift},
                      {"diverged", d.diverged},
                      {"feasible", d.feasible},
                      {"value", d.value},
                      {"clamped", d.clamped},
                      {"cost", finite_or_null(d.cost)},
                      {"worst_margins", margins}});
  }
  json margins = json::array();
  for (double m : sens.worst_margins) margins.push_back(finite_or_null(m));
  return {{"drift", sens.drift},
          {"cost", finite_or_null(sens.cost)},
          {"worst_margins", margins},
          {"simulations", sens.simulations},
          {"drifts", drifts}};
}

json summary_json(const TuningSummary& s, const json& nominal) {
  json scenarios = scenario_runs_json(s.training_runs, "training");
  for (const json& h : scenario_runs_json(s.holdout_runs, "holdout")) scenarios.push_back(h);
  json start_scenarios = scenario_runs_json(s.start_training_runs, "training");
  for (const json& h : scenario_runs_json(s.start_holdout_runs, "holdout"))
    start_scenarios.push_back(h);
  return {{"syntune_tuning_summary", 1},
          {"name", s.name},
          {"outcome", to_string(s.outcome)},
          {"stages", stages_json(s.stages)},
          {"cost", costs_json(s.cost)},
          {"parameters", parameters_json(s.parameters)},
          {"scenarios", scenarios},
          {"start_scenarios", start_scenarios},
          {"evaluations", s.evaluations},
          {"simulations", s.simulations},
          {"pruned", s.pruned},
          {"diverged", s.diverged},
          {"failed", s.failed},
          {"replayed_from_checkpoint", s.replayed_from_checkpoint},
          {"threads", s.threads},
          {"search_seconds", s.search_seconds},
          {"stage_timings", timings_json(s)},
          {"seconds", s.seconds},
          {"simulations_per_second",
           static_cast<double>(s.simulations) / std::max(s.search_seconds, 1e-9)},
          {"nominal", nominal},
          {"requirements", requirements_json(s)},
          {"sensitivity", sensitivity_json(s)},
          {"cost_scales",
           [&] {
             json scales = json::object();
             for (const auto& [term, value] : s.cost_scales) scales[term] = value;
             return scales;
           }()},
          {"feasible", s.feasible()},
          {"start_feasible", s.start_feasible()},
          {"holdout_feasible",
           s.holdout_scenarios > 0 ? json(s.feasible_on("holdout", true)) : json(nullptr)},
          {"warnings", s.warnings}};
}

}  // namespace syntune::tuner
