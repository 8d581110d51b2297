#include "syntune/tuner/pareto_summary.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <set>
#include <sstream>

#include "report_text.hpp"

namespace syntune::tuner {

using nlohmann::json;
using report_text::one_line;
using report_text::short_number;

namespace {

json number_or_null(double v) {
  return std::isfinite(v) ? json(v) : json();
}

json vector_json(const optimisers::ObjectiveVector& v) {
  if (v.empty()) return json();
  return json(v);
}

// The rows the report shows: at most `limit`, evenly spread over the sorted front, the
// first, the last and the knee always among them.
std::vector<std::size_t> shown_rows(std::size_t n, std::size_t knee, std::size_t limit) {
  std::set<std::size_t> rows;
  if (n <= limit) {
    for (std::size_t i = 0; i < n; ++i) rows.insert(i);
  } else {
    for (std::size_t k = 0; k + 1 < limit; ++k) rows.insert(k * (n - 1) / (limit - 2));
    rows.insert(n - 1);
    rows.insert(knee);
  }
  return {rows.begin(), rows.end()};
}

}  // namespace

std::string objective_definition(const ObjectiveSpec& f) {
  std::ostringstream os;
  os << (f.worst_case ? "worst scenario's " : "scenario-weighted mean of ");
  for (std::size_t i = 0; i < f.channels.size(); ++i) {
    os << (i ? " + " : "") << to_string(f.metric) << "[" << f.channels[i] + 1 << "]";
  }
  return os.str();
}

std::string ParetoSummary::brief_report() const {
  std::ostringstream rep;
  rep << "syntune tune: " << one_line(name) << ": Pareto front of " << objectives.size()
      << " objectives, " << parameters.size() << " parameters, " << training_scenarios
      << " training and " << holdout_scenarios << " held-out scenario(s)\n";
  rep << "NSGA-II (pagmo2): population " << population << ", " << generations << " generation(s)";
  if (polishes > 0)
    rep << ", then " << polishes << " Nelder-Mead polishes of the front's ends and knee ("
        << polish_simulations << " simulations)";
  rep << "; " << evaluations << " evaluations = " << simulations << " of " << budget
      << " simulations, seed " << seed << ", " << threads << " thread(s), stop: " << stop << "\n";
  if (replayed_from_checkpoint > 0)
    rep << "resumed: " << replayed_from_checkpoint
        << " calls answered from the checkpoint, at no simulation\n";
  for (const ObjectiveSpec& f : objectives) {
    rep << "  objective " << one_line(f.name) << " = " << objective_definition(f) << "\n";
  }
  const auto values = [&](const optimisers::ObjectiveVector& v) {
    if (v.empty()) return std::string("infeasible");
    std::string s;
    for (std::size_t k = 0; k < v.size(); ++k)
      s += (k ? ", " : "") + one_line(objectives[k].name) + " " + short_number(v[k]);
    return s;
  };
  rep << "start: training " << values(start_training);
  if (holdout_scenarios > 0) rep << "; held-out " << values(start_holdout);
  rep << "\n";
  if (front.empty()) {
    rep << "no feasible point: " << infeasible << " of " << evaluations
        << " evaluations diverged or broke a hard requirement\n";
  } else {
    rep << "front: " << front.size() << " non-dominated point(s) of " << evaluations
        << " evaluations (" << infeasible << " infeasible); hypervolume "
        << short_number(hypervolume) << " up to (" << values(reference) << ")"
        << (reference_given ? " (given)" : "") << "\n";
    if (holdout_scenarios > 0) {
      rep << "held-out: " << holdout_front_size << " of the " << front.size()
          << " points stay feasible and non-dominated; hypervolume "
          << short_number(holdout_hypervolume) << " up to (" << values(holdout_reference) << ")\n";
    }
    rep << std::setw(7) << "point";
    for (const ObjectiveSpec& f : objectives)
      rep << std::setw(14) << one_line(f.name).substr(0, 13);
    if (holdout_scenarios > 0) {
      for (const ObjectiveSpec& f : objectives)
        rep << std::setw(14) << ("h/o " + one_line(f.name)).substr(0, 13);
    }
    rep << "\n";
    for (std::size_t i : shown_rows(front.size(), knee, 15)) {
      const ParetoPoint& p = front[i];
      rep << std::setw(6) << i + 1 << (i == knee ? "*" : " ");
      for (double v : p.training) rep << std::setw(14) << short_number(v);
      if (holdout_scenarios > 0) {
        for (std::size_t k = 0; k < objectives.size(); ++k) {
          rep << std::setw(14)
              << (p.holdout.empty() ? std::string("infeasible") : short_number(p.holdout[k]));
        }
      }
      rep << "\n";
    }
    rep << "knee (*): point " << knee + 1
        << ", the closest to the ideal with each objective scaled to [0, 1] over the front:\n";
    for (const TunedValue& v : parameters) {
      rep << "  " << std::left << std::setw(28) << one_line(v.path) << std::right << std::setw(13)
          << short_number(v.start) << " -> " << std::setw(13) << short_number(v.tuned) << "  ["
          << short_number(v.min) << ", " << short_number(v.max) << "]\n";
    }
  }
  for (const std::string& w : warnings) rep << "warning: " << one_line(w) << "\n";
  return rep.str();
}

json pareto_summary_json(const ParetoSummary& s) {
  json objectives = json::array();
  for (const ObjectiveSpec& f : s.objectives) {
    json channels = json::array();
    for (std::size_t c : f.channels) channels.push_back(c + 1);
    objectives.push_back({{"name", f.name},
                          {"metric", to_string(f.metric)},
                          {"channels", channels},
                          {"aggregate", f.worst_case ? "max" : "mean"},
                          {"definition", objective_definition(f)}});
  }
  json front = json::array();
  for (std::size_t i = 0; i < s.front.size(); ++i) {
    const ParetoPoint& p = s.front[i];
    front.push_back({{"point", i + 1},
                     {"knee", i == s.knee},
                     {"values", p.values},
                     {"training", p.training},
                     {"holdout", vector_json(p.holdout)},
                     {"on_holdout_front", p.on_holdout_front},
                     {"evaluation", p.evaluation},
                     {"generation", p.generation},
                     {"polish", p.polish},
                     {"gains", "gains_point_" + std::to_string(i + 1) + ".json"}});
  }
  return {
      {"kind", "pareto"},
      {"name", s.name},
      {"outcome", to_string(s.outcome)},
      {"stop", s.stop},
      {"objectives", objectives},
      {"parameters", parameters_json(s.parameters)},
      {"start",
       {{"training", vector_json(s.start_training)}, {"holdout", vector_json(s.start_holdout)}}},
      {"front", front},
      {"knee", s.front.empty() ? json() : json(s.knee + 1)},
      {"hypervolume",
       {{"training", s.hypervolume},
        {"reference", vector_json(s.reference)},
        {"reference_given", s.reference_given},
        {"holdout", number_or_null(s.holdout_hypervolume)},
        {"holdout_reference", vector_json(s.holdout_reference)},
        {"holdout_front_size", s.holdout_front_size}}},
      {"optimiser",
       {{"algorithm", "nsga2 (pagmo2)"},
        {"population", s.population},
        {"generations", s.generations},
        {"polishes", s.polishes},
        {"front_polish", s.front_polish},
        {"polish_simulations", s.polish_simulations},
        {"seed", s.seed}}},
      {"training_scenarios", s.training_scenarios},
      {"holdout_scenarios", s.holdout_scenarios},
      {"evaluations", s.evaluations},
      {"infeasible", s.infeasible},
      {"simulations", s.simulations},
      {"replayed_from_checkpoint", s.replayed_from_checkpoint},
      {"budget", s.budget},
      {"threads", s.threads},
      {"seconds", s.seconds},
      {"warnings", s.warnings}};
}

}  // namespace syntune::tuner
