#include "syntune/tuner/tuning_spec.hpp"

#include <algorithm>
#include <cmath>
#include <functional>

#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/optimisers/nlopt_search.hpp"
#include "syntune/optimisers/nsga2_search.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/monte_carlo.hpp"
#include "syntune/tuner/requirement.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

using nlohmann::json;

extern const char* default_tuning_json();  // default_tuning.cpp (generated)

namespace {

constexpr std::size_t kMaxScenarios = 1000;

std::vector<ScenarioSpec> load_scenarios(JsonObject& root, const std::string& key,
                                         bool default_nominal) {
  const json* list = root.get(key);
  if (!list) {
    if (!default_nominal) return {};
    return {ScenarioSpec{"nominal", 1.0, json::object()}};
  }
  if (!list->is_array()) throw InputError(root.where(key), "expected an array of scenarios");
  if (list->empty() && default_nominal) {
    throw InputError(root.where(key), "expected at least one scenario");
  }
  std::vector<ScenarioSpec> out;
  for (std::size_t i = 0; i < list->size(); ++i) {
    const Location at = root.where(key).index(i);
    const json& e = (*list)[i];
    if (!e.is_object()) throw InputError(at, "expected an object");
    ScenarioSpec s;
    s.name = key + std::to_string(i + 1);
    const json* monte_carlo = nullptr;
    for (auto it = e.begin(); it != e.end(); ++it) {
      if (it.key() == "monte_carlo") {
        monte_carlo = &*it;
      } else if (it.key() == "name") {
        if (!it->is_string()) throw InputError(at.key("name"), "expected a string");
        s.name = it->get<std::string>();
      } else if (it.key() == "weight") {
        if (!it->is_number()) throw InputError(at.key("weight"), "expected a number");
        s.weight = it->get<double>();
        // bounded so that sums and shares over up to 1000 scenarios stay finite and > 0
        require_in(s.weight, Range::closed(1e-9, 1e9), at, "weight");
      } else {
        s.patch[it.key()] = *it;
      }
    }
    std::vector<ScenarioSpec> entries;
    if (monte_carlo) {  // monte_carlo.hpp: `count` draws named name#k, weight/count each
      JsonObject mc(*monte_carlo, root.source(), at.key("monte_carlo").path);
      const MonteCarloSpec spec = load_monte_carlo(mc);
      const std::vector<json> patches = monte_carlo_patches(spec, s.patch);
      for (std::size_t k = 0; k < patches.size(); ++k) {
        entries.push_back({s.name + "#" + std::to_string(k + 1),
                           s.weight / static_cast<double>(spec.count), patches[k], i,
                           static_cast<long>(k + 1)});
      }
    } else {
      s.entry = i;
      entries.push_back(std::move(s));
    }
    for (ScenarioSpec& entry : entries) {
      for (const ScenarioSpec& other : out) {
        if (other.name == entry.name) {
          throw InputError(at.key("name"), "'" + entry.name + "' is used twice",
                           InputError::Form::equals);
        }
      }
      out.push_back(std::move(entry));
    }
  }
  return out;
}

// An entry's "metric": one of requirement_metric_names(), all of them listed when missing.
RequirementMetric read_metric(JsonObject& entry) {
  const std::vector<std::string>& names = requirement_metric_names();
  if (!entry.has("metric")) {
    std::string allowed;
    for (const std::string& n : names) allowed += (allowed.empty() ? "" : ", ") + n;
    throw InputError(entry.where("metric"), "missing: one of " + allowed);
  }
  const std::string metric = entry.choice("metric", "", names);
  return static_cast<RequirementMetric>(std::find(names.begin(), names.end(), metric) -
                                        names.begin());
}

// "requirements": [{"metric", "channel" (1-based), "max" | "min", "kind", "weight", "scale"}]
std::vector<Requirement> load_requirements(JsonObject& root, int channels) {
  std::vector<Requirement> out;
  const json* list = root.get("requirements");
  if (!list) return out;
  if (!list->is_array()) throw InputError(root.where("requirements"), "expected an array");
  for (std::size_t i = 0; i < list->size(); ++i) {
    JsonObject r((*list)[i], root.source(),
                 root.child_path("requirements[" + std::to_string(i) + "]"));
    Requirement q;
    q.metric = read_metric(r);
    q.channel = static_cast<std::size_t>(r.integer("channel", 1, 1, channels) - 1);
    const std::optional<double> max = r.optional_number("max"), min = r.optional_number("min");
    if (max.has_value() == min.has_value())
      throw InputError(r.where(), "give exactly one of \"max\" and \"min\"");
    q.upper = max.has_value();
    q.limit = max ? *max : *min;
    require_in(q.limit, Range::closed(-1e12, 1e12), r.where(), q.upper ? "max" : "min");
    q.hard = r.choice("kind", "hard", {"hard", "soft"}) == "hard";
    q.weight = r.number("weight", 1.0);
    require_in(q.weight, Range{0.0, 1e12, true, false}, r.where(), "weight");
    if (q.hard && r.has("weight"))
      throw InputError(r.where("weight"),
                       "a hard requirement has no weight (\"kind\": \"soft\" has)");
    q.scale = r.number("scale", q.limit != 0.0 ? std::abs(q.limit) : 1.0);
    require_in(q.scale, Range::closed(1e-12, 1e12), r.where(), "scale");
    r.finish();
    out.push_back(q);
  }
  return out;
}

// "objectives": [{"name", "metric", "channels" (1-based, default all), "aggregate",
// "reference"}] (objective_spec.hpp); a name is none of `tuned_columns` (the tuned
// parameters' paths, columns of pareto.csv too)
std::vector<ObjectiveSpec> load_objectives(JsonObject& root, int channels,
                                           const std::vector<std::string>& tuned_columns) {
  std::vector<ObjectiveSpec> out;
  const json* list = root.get("objectives");
  if (!list) return out;
  if (!list->is_array() || list->size() < 2 || list->size() > 3)
    throw InputError(root.where("objectives"), "expected an array of 2 or 3 objectives");
  for (std::size_t i = 0; i < list->size(); ++i) {
    JsonObject o((*list)[i], root.source(),
                 root.child_path("objectives[" + std::to_string(i) + "]"));
    ObjectiveSpec f;
    // a given name is judged before the metric, so that validate reads it beside a bad
    // metric: its stand-in for the entry keeps a name judged here, and a later entry of
    // that name is still named
    const auto judge_name = [&](const std::string& name) {
      if (name.empty() || name.size() > 64)
        throw InputError(o.where("name"), "expected 1 to 64 characters");
      if (std::any_of(name.begin(), name.end(),
                      [](char c) { return static_cast<unsigned char>(c) < 0x20 || c == 0x7f; }))
        throw InputError(o.where("name"), "a name is one line of text: no control characters");
      // pareto.csv and evaluations.csv name a column after each objective
      static const std::vector<std::string> reserved = {
          "point",    "knee", "sequence", "generation",       "polish",
          "feasible", "rank", "status",   "on_holdout_front", "evaluation"};
      if (std::count(reserved.begin(), reserved.end(), name) || name.rfind("holdout ", 0) == 0)
        throw InputError(o.where("name"),
                         "'" + excerpt(name) +
                             "' would repeat a column of pareto.csv or evaluations.csv "
                             "(reserved: point, knee, sequence, generation, polish, feasible, "
                             "rank, status, on_holdout_front, evaluation, and names starting "
                             "'holdout ')");
      for (const ObjectiveSpec& e : out) {
        if (e.name == name)
          throw InputError(o.where("name"), "'" + excerpt(name) + "' names an earlier objective");
      }
      if (std::count(tuned_columns.begin(), tuned_columns.end(), name))
        throw InputError(o.where("name"),
                         "'" + excerpt(name) + "' is a tuned parameter's column already");
    };
    const bool named = o.has("name");
    if (named) {
      f.name = o.string("name", "");
      judge_name(f.name);
    }
    f.metric = read_metric(o);
    const std::string metric = to_string(f.metric);
    if (!named) {
      f.name = o.string("name", metric);  // recorded as the default it is
      judge_name(f.name);
    }
    if (const json* ch = o.get("channels")) {
      const std::vector<json> items =
          ch->is_array() ? ch->get<std::vector<json>>() : std::vector<json>{*ch};
      if (items.empty()) throw InputError(o.where("channels"), "expected at least one channel");
      for (const json& c : items) {
        if (!c.is_number_integer() || c.get<long long>() < 1 || c.get<long long>() > channels)
          throw InputError(o.where("channels"),
                           "expected channel numbers in [1, " + std::to_string(channels) + "]");
        const auto k = static_cast<std::size_t>(c.get<long long>() - 1);
        if (std::count(f.channels.begin(), f.channels.end(), k))
          throw InputError(o.where("channels"), "channel " + std::to_string(k + 1) + " twice");
        f.channels.push_back(k);
      }
    } else {
      for (int c = 0; c < channels; ++c) f.channels.push_back(static_cast<std::size_t>(c));
    }
    f.worst_case = o.choice("aggregate", "mean", {"mean", "max"}) == "max";
    if (const std::optional<double> r = o.optional_number("reference")) {
      require_in(*r, Range::closed(-1e12, 1e12), o.where(), "reference");
      f.reference = *r;
    }
    if (needs_step_reference(f.metric))
      throw InputError(o.where("metric"), metric +
                                              " is a requirement, not an objective: it "
                                              "needs a step-like reference on every scenario");
    o.finish();
    out.push_back(f);
  }
  const std::size_t given = static_cast<std::size_t>(std::count_if(
      out.begin(), out.end(), [](const ObjectiveSpec& f) { return f.reference.has_value(); }));
  if (given != 0 && given != out.size())
    throw InputError(root.where("objectives"),
                     "give a \"reference\" for every objective or for none");
  return out;
}

CostSpec load_cost(JsonObject c, int channels, std::vector<Requirement> requirements,
                   bool objectives_given) {
  CostSpec cost;
  cost.requirements = std::move(requirements);
  const auto load_channel = [&](JsonObject w) {
    ChannelCostWeights out;
    out.rmse_e = w.number("rmse_e", 0.0);
    out.rmse_de = w.number("rmse_de", 0.0);
    out.nmse_percent = w.number("nmse_percent", 0.0);
    out.iae = w.number("iae", 0.0);
    out.itae = w.number("itae", 0.0);
    w.finish();
    const std::pair<double, const char*> weights[] = {{out.rmse_e, "rmse_e"},
                                                      {out.rmse_de, "rmse_de"},
                                                      {out.nmse_percent, "nmse_percent"},
                                                      {out.iae, "iae"},
                                                      {out.itae, "itae"}};
    for (const auto& [v, key] : weights) require_in(v, Range::closed(0.0, 1e12), w.where(), key);
    return out;
  };
  const json* ch = c.get("channels");
  if (!ch) {
    cost.channels.assign(static_cast<std::size_t>(channels), ChannelCostWeights{1.0});
  } else if (ch->is_object()) {
    cost.channels.assign(static_cast<std::size_t>(channels),
                         load_channel(JsonObject(*ch, c.source(), c.child_path("channels"))));
  } else if (ch->is_array() && ch->size() == static_cast<std::size_t>(channels)) {
    for (std::size_t j = 0; j < ch->size(); ++j) {
      cost.channels.push_back(load_channel(
          JsonObject((*ch)[j], c.source(), c.child_path("channels[" + std::to_string(j) + "]"))));
    }
  } else {
    throw InputError(c.where("channels"), "expected an object (every channel) or an array of " +
                                              std::to_string(channels) + " objects");
  }
  cost.effort = c.number("effort", 0.0);
  cost.total_variation = c.number("total_variation", 0.0);
  require_in(cost.effort, Range::closed(0.0, 1e12), c.where(), "effort");
  require_in(cost.total_variation, Range::closed(0.0, 1e12), c.where(), "total_variation");
  if (auto mu = c.object("max_u")) {
    cost.max_u_limit = mu->number("limit", 0.0);
    cost.max_u_weight = mu->number("weight", 1.0);
    mu->finish();
    require_in(cost.max_u_limit, Range::non_negative(), mu->where(), "limit");
    require_in(cost.max_u_weight, Range::closed(0.0, 1e12), mu->where(), "weight");
  }
  const std::string agg = c.choice("aggregate", "mean", {"mean", "max", "cvar"});
  cost.aggregation = agg == "mean"  ? Aggregation::mean
                     : agg == "max" ? Aggregation::max
                                    : Aggregation::cvar;
  cost.cvar_alpha = c.number("cvar_alpha", 0.2);
  require_in(cost.cvar_alpha, Range{0.0, 1.0, true, false}, c.where(), "cvar_alpha");
  cost.normalise_at_start = c.choice("normalise", "none", {"none", "start"}) == "start";
  cost.divergence_penalty = c.number("divergence_penalty", 1000.0);
  require_in(cost.divergence_penalty, Range::closed(1e-6, 1e12), c.where(), "divergence_penalty");
  c.finish();
  bool any = cost.effort > 0 || cost.total_variation > 0 || cost.max_u_weight > 0;
  for (const auto& w : cost.channels)
    any |= w.rmse_e > 0 || w.rmse_de > 0 || w.nmse_percent > 0 || w.iae > 0 || w.itae > 0;
  for (const Requirement& q : cost.requirements) any |= !q.hard;
  if (!any && !objectives_given)
    throw InputError(c.where(), "every cost weight is 0; nothing to minimise");
  return cost;
}

OptimiserSpec load_optimiser(JsonObject o, bool objectives_given) {
  OptimiserSpec s;
  PortfolioOptions& po = s.portfolio;
  if (objectives_given) {
    s.pipeline = o.choice("pipeline", "nsga2", {"nsga2"});
    const long n = o.integer("population", 0, 0, 1000);
    if (n != 0 && (n < 8 || n % 4 != 0))
      throw InputError(o.where("population"),
                       "expected 0 (from the budget) or a multiple of 4 in [8, 1000]");
    s.population = static_cast<int>(n);
    s.front_polish = o.number("front_polish", s.front_polish);
    require_in(s.front_polish, Range::closed(0.0, 0.9), o.where(), "front_polish");
  } else {
    s.pipeline = o.choice("pipeline", "portfolio", {"portfolio", "single"});
  }
  s.algorithm = o.string("algorithm", s.algorithm);
  if (const json* g = o.get("global")) {
    if (!g->is_array() || g->empty()) {
      throw InputError(o.where("global"), "expected a non-empty array of algorithm names");
    }
    po.global_algorithms.clear();
    for (const json& a : *g) {
      if (!a.is_string()) throw InputError(o.where("global"), "expected algorithm names");
      po.global_algorithms.push_back(a.get<std::string>());
    }
  }
  po.seeds_per_algorithm =
      static_cast<int>(o.integer("seeds_per_algorithm", po.seeds_per_algorithm, 1, 64));
  po.global_share = o.number("global_share", po.global_share);
  require_in(po.global_share, Range{0.0, 1.0, true, false}, o.where(), "global_share");
  po.population_share = o.number("population_share", po.population_share);
  require_in(po.population_share, Range{0.0, 1.0, true, false}, o.where(), "population_share");
  po.direct_stalls_at =
      o.integer("direct_stalls_at", static_cast<long>(po.direct_stalls_at), 0, 1000000);
  po.direct_max_parameters =
      o.integer("direct_max_parameters", static_cast<long>(po.direct_max_parameters), 0, 1000000);
  po.race_share = o.number("race_share", po.race_share);
  require_in(po.race_share, Range{0.0, 1.0, true, false}, o.where(), "race_share");
  po.polish_count = static_cast<int>(o.integer("polish_candidates", po.polish_count, 0, 64));
  po.polish_algorithm = o.string("polish", po.polish_algorithm);
  po.budget = o.integer("budget", static_cast<long>(po.budget), 1, 100000000);
  s.time_limit = o.number("time_limit", 0.0);
  require_in(s.time_limit, Range::closed(0.0, 1e7), o.where(), "time_limit");
  po.seed = static_cast<std::uint64_t>(
      o.integer("seed", static_cast<long>(po.seed), 0, 9000000000000000L));
  s.threads = static_cast<int>(o.integer("threads", 0, 0, 1024));
  po.pruning = o.boolean("pruning", po.pruning);
  o.finish();
  const std::vector<std::string>& names = nlopt_algorithm_names();
  const auto check = [&](const std::string& name, const std::string& key) {
    if (std::find(names.begin(), names.end(), name) != names.end()) return;
    std::string list;
    for (const std::string& n : names) list += (list.empty() ? "" : ", ") + n;
    throw InputError(o.where(key), "'" + excerpt(name) + "' is not one of " + list,
                     InputError::Form::equals);
  };
  check(s.algorithm, "algorithm");
  if (po.polish_algorithm != kCeresPolish && po.polish_algorithm != kGradientPolish &&
      (!std::count(names.begin(), names.end(), po.polish_algorithm) ||
       is_global_algorithm(po.polish_algorithm))) {
    std::string list;
    for (const std::string& n : names)
      if (!is_global_algorithm(n)) list += n + ", ";
    throw InputError(o.where("polish"),
                     "'" + excerpt(po.polish_algorithm) + "' is not one of " + list +
                         kGradientPolish + ", " + kCeresPolish,
                     InputError::Form::equals);
  }
  if (o.has("global"))
    for (const std::string& g : po.global_algorithms) check(g, "global");
  return s;
}

std::vector<TunedParameter> load_parameter_list(JsonObject& root) {
  const json& list = root.require("parameters");
  if (list.is_string()) {
    if (list.get<std::string>() != "default") {
      throw InputError(root.where("parameters"),
                       "'" + excerpt(list.get<std::string>()) +
                           "': expected a list of parameters or \"default\"",
                       InputError::Form::equals);
    }
    return {};  // filled by the caller from the resolved document
  }
  if (!list.is_array() || list.empty()) {
    throw InputError(root.where("parameters"),
                     "expected a non-empty array of {path, min, max} or \"default\"");
  }
  std::vector<TunedParameter> out;
  for (std::size_t i = 0; i < list.size(); ++i) {
    JsonObject p(list[i], root.source(), root.child_path("parameters[" + std::to_string(i) + "]"));
    TunedParameter t;
    t.path = p.string("path", "");
    if (t.path.empty()) throw InputError(p.where("path"), "missing (e.g. \"controller.c1\")");
    const auto lo = p.optional_number("min"), hi = p.optional_number("max");
    if (!lo || !hi) throw InputError(p.where(), "give min and max");
    t.min = *lo;
    t.max = *hi;
    t.scale = p.choice("scale", "linear", {"linear", "log"}) == "log" ? ParameterScale::log
                                                                      : ParameterScale::linear;
    t.start = p.optional_number("start").value_or(NAN);
    p.finish();
    out.push_back(t);
  }
  return out;
}

// The value `patch` holds at `path` (dotted, as an error names it), or nullptr.
const json* in_patch(const json& patch, const std::string& path) {
  if (path.empty()) return &patch;
  try {
    return DocumentPath::parse(path).find(patch);
  } catch (const std::invalid_argument&) {
    return nullptr;  // not a path of the dotted form: nothing to look up
  }
}

// Whether `path` (an error's, in the patched experiment) is a value `patch` sets itself: a
// number, string or list there. An object there is merged into the base's, whose other
// keys are the base's own.
bool set_by_patch(const json& patch, const std::string& path) {
  const json* value = path.empty() ? nullptr : in_patch(patch, path);
  return value && !value->is_object();
}

// The values `patch` sets beside the one at `path` (under its section: `scenario.Ts`'s
// section is `scenario`), as " (its experiment_patch sets scenario.horizon)": a check of
// two fields may fail on the base's value because of the patch's. Empty when it sets none.
std::string patch_note(const json& patch, const std::string& path) {
  const std::size_t dot = path.find_last_of('.');
  const std::string section = dot == std::string::npos ? std::string() : path.substr(0, dot);
  const json* under = in_patch(patch, section);
  if (!under || !under->is_object()) return "";
  std::vector<std::string> set;
  std::size_t count = 0;
  const std::function<void(const json&, const std::string&)> walk = [&](const json& v,
                                                                        const std::string& at) {
    if (!v.is_object()) {
      if (++count <= 3) set.push_back(at);
      return;
    }
    for (const auto& [k, child] : v.items()) walk(child, at.empty() ? k : at + "." + k);
  };
  walk(*under, section);
  if (set.empty()) return "";
  std::string out = "; its experiment_patch sets ";
  for (std::size_t i = 0; i < set.size(); ++i) out += (i ? ", " : "") + excerpt(set[i], 80);
  if (count > set.size()) out += " and " + std::to_string(count - set.size()) + " more there";
  return out;
}

// The base experiment (a path relative to `directory`, or inline) with its patch applied,
// loaded once: its resolved form and channel count go into `spec`.
Experiment load_base_experiment(JsonObject& root, const std::filesystem::path& directory,
                                TuningSpec& spec) {
  const std::string& source = spec.source;
  const json& ex = root.require("experiment");
  if (ex.is_string()) {
    const std::filesystem::path p = directory / ex.get<std::string>();
    try {
      spec.base = read_json_file(p);
      record_input_file(p);
    } catch (const InputError& e) {
      throw e.within(root.where("experiment"));
    }
    spec.base_source = p.filename().string();
  } else if (ex.is_object()) {
    spec.base = ex;
    spec.base_source = source + ": experiment";
  } else {
    throw InputError(root.where("experiment"),
                     "expected a path (string) or an inline experiment (object)");
  }
  const json* patch = root.get("experiment_patch");
  if (patch) {
    if (!patch->is_object()) throw InputError(root.where("experiment_patch"), "expected an object");
    spec.base.merge_patch(*patch);
  }
  return [&] {
    try {
      return spec.load(spec.base, spec.base_source);
    } catch (const InputError& e) {
      // a value the patch set is the tuning file's, named where the patch sets it
      if (patch && e.where().source == spec.base_source && set_by_patch(*patch, e.where().path))
        throw e.relocated(Location(source, "experiment_patch." + e.where().path));
      const std::string note =
          patch && e.where().source == spec.base_source ? patch_note(*patch, e.where().path) : "";
      throw e.noted(" (the base experiment of " + source + note + ")");
    }
  }();
}

// Each scenario is loaded once here, so that a bad patch is an input error now, named at
// its entry: the patch's keys are the scenario section's, so an error at scenario.KEY of
// the patched experiment is at LIST[i].KEY of the tuning file.
// Every scenario loads; and where a requirement needs a step-like reference (overshoot,
// rise time), every scenario gives its channel one.
void check_scenarios(const TuningSpec& spec, const std::vector<Requirement>& requirements) {
  const std::string& source = spec.source;
  for (const auto& [list, name] :
       {std::pair{&spec.scenarios, "scenarios"}, std::pair{&spec.holdout, "holdout"}}) {
    for (const ScenarioSpec& s : *list) {
      const std::string patched = source + ": scenario '" + s.name + "'";
      try {
        const Experiment ex = spec.load(spec.scenario_document(s), patched);
        for (std::size_t q = 0; q < requirements.size(); ++q) {
          const std::size_t c = requirements[q].channel;
          if (!needs_step_reference(requirements[q].metric) || c >= ex.scenario.references.size() ||
              ex.scenario.references[c].step_target(ex.scenario.horizon))
            continue;
          throw InputError(Location(source, "requirements").index(q).key("metric"),
                           std::string(to_string(requirements[q].metric)) +
                               " needs a step-like reference (a constant or steps of one sign, "
                               "no sines); " +
                               name + " scenario '" + s.name + "' gives channel " +
                               std::to_string(c + 1) + " another one");
        }
      } catch (const InputError& e) {
        if (e.where().source == source) throw;  // a requirement's, already located
        const Location entry = Location(source, name).index(s.entry);
        const std::string& path = e.where().path;
        const std::string section = "scenario";
        const std::string draw =
            s.draw > 0 ? " (Monte-Carlo draw #" + std::to_string(s.draw) + " of this entry)" : "";
        if (e.where().source == patched && path.rfind(section + ".", 0) == 0) {
          throw e.relocated(entry.key(path.substr(section.size() + 1))).noted(draw);
        }
        throw e.within(entry).noted(" (a scenario patch of " + source + ")" + draw);
      }
    }
  }
}

// The parameter space (a list, or "default" for the law's own), with every bound checked
// against the loader now, not as a failed search later.
void load_space(JsonObject& root, const Experiment& base, TuningSpec& spec) {
  const std::string& source = spec.source;
  std::vector<TunedParameter> parameters = load_parameter_list(root);
  const bool defaults = parameters.empty();
  if (defaults) parameters = default_parameters(spec.resolved, root.where("parameters"));
  spec.space = ParameterSpace(std::move(parameters), spec.resolved, spec.channels, source);

  // a bound the loader would refuse is an input error now, not a failed search later
  const std::vector<double> start = spec.space.start_values();
  const std::vector<int> orders = base.plant->shape().channel_orders;
  struct Probe {
    std::string path;    ///< where in the tuning file the values come from
    std::string detail;  ///< which values
    InputError::Form form = InputError::Form::colon;
  };
  const auto check = [&](const std::vector<double>& values, const Probe& what) {
    json doc = spec.experiment_with(values);
    try {
      JsonObject c(doc["controller"], source, "controller");
      (void)load_controller(c, orders);
    } catch (const InputError& e) {
      throw InputError(Location(source, what.path),
                       what.detail + ": the loader refuses it: " + e.what(), what.form);
    }
  };
  check(start, {"parameters", "the start values"});
  if (defaults) {
    // a default range is clipped to what the loader accepts with the others at their start
    // (e.g. alpha1 for n >= 3, whose alpha chain must stay in (1, 2)): bisection between
    // the start and the refused bound
    const auto accepted = [&](const std::vector<double>& v) {
      try {
        check(v, {});
        return true;
      } catch (const InputError&) {
        return false;
      }
    };
    std::vector<TunedParameter> clipped = spec.space.parameters();
    for (std::size_t i = 0; i < clipped.size(); ++i) {
      for (const bool upper : {false, true}) {
        std::vector<double> v = start;
        double& bound = upper ? clipped[i].max : clipped[i].min;
        v[i] = bound;
        if (accepted(v)) continue;
        double good = start[i], bad = bound;
        for (int k = 0; k < 40; ++k) {
          v[i] = 0.5 * (good + bad);
          (accepted(v) ? good : bad) = v[i];
        }
        bound = good;
      }
    }
    spec.space = ParameterSpace(std::move(clipped), spec.resolved, spec.channels, source);
  }
  for (std::size_t i = 0; i < spec.space.size(); ++i) {
    for (const bool upper : {false, true}) {
      std::vector<double> v = start;
      const TunedParameter& p = spec.space.parameters()[i];
      v[i] = upper ? p.max : p.min;
      check(v, {"parameters[" + std::to_string(i) + "]." + (upper ? "max" : "min"),
                message_number(v[i]) + " (" + p.path + ", others at their start)",
                InputError::Form::equals});
    }
  }
}

// warm_start: the values of a gains file (relative to `directory`), each within its range.
void load_warm_start(JsonObject& root, const std::filesystem::path& directory, TuningSpec& spec) {
  const std::string& source = spec.source;
  if (const json* w = root.get("warm_start")) {
    if (!w->is_string()) throw InputError(root.where("warm_start"), "expected a gains file path");
    const std::filesystem::path p = directory / w->get<std::string>();
    // errors about the gains file name it; the prefix says which key of this file led there
    json expanded;
    try {
      const json gains = read_json_file(p);
      record_input_file(p);
      const json applied = apply_gains(spec.base, spec.base_source, gains, p.filename().string(),
                                       spec.plant_registry());
      expanded = spec.load(applied, p.filename().string()).resolved;
      ParameterSpace probe(spec.space.parameters(), expanded, spec.channels, source);
    } catch (const InputError& e) {
      throw e.within(root.where("warm_start"));
    }
    std::vector<double> values;
    for (std::size_t i = 0; i < spec.space.size(); ++i) {
      const TunedParameter& tp = spec.space.parameters()[i];
      const json* node = DocumentPath::parse(tp.path).find(expanded);
      const double v = node->is_number() ? node->get<double>() : (*node)[0].get<double>();
      if (v < tp.min || v > tp.max) {
        throw InputError(root.where("warm_start"), tp.path + " = " + message_number(v) + " in " +
                                                       p.filename().string() + " lies outside [" +
                                                       message_number(tp.min) + ", " +
                                                       message_number(tp.max) + "]");
      }
      values.push_back(v);
    }
    spec.warm_start = values;
    spec.space.add_exact_point(values);
  }
}

}  // namespace

json TuningSpec::scenario_document(const ScenarioSpec& s) const {
  json doc = base;
  if (!doc.contains("scenario") || !doc["scenario"].is_object()) doc["scenario"] = json::object();
  doc["scenario"].merge_patch(s.patch);
  return doc;
}

json TuningSpec::experiment_with(const std::vector<double>& values) const {
  json doc = resolved;
  space.apply_values(values, doc);
  return doc;
}

PortfolioOptions tuning_portfolio_defaults() {
  PortfolioOptions po;
  po.budget = 400;
  po.seed = 1;
  return po;
}

Experiment TuningSpec::load(const json& experiment, const std::string& where) const {
  return load_experiment(experiment, where, plant_registry());
}

TuningSpec load_tuning(const json& document, const std::string& source,
                       const std::filesystem::path& directory,
                       std::shared_ptr<const PlantRegistry> plants) {
  TuningSpec spec;
  spec.plants = std::move(plants);
  spec.source = source;
  spec.document = document;
  JsonObject root(document, source, "");
  const long version = root.integer("syntune_tuning", 1, 1, 1);
  (void)version;
  spec.name = root.string("name", "tuning");
  spec.description = root.string("description", "");

  const Experiment base = load_base_experiment(root, directory, spec);
  spec.resolved = base.resolved;
  spec.channels = base.plant->channel_count();
  spec.scenarios = load_scenarios(root, "scenarios", true);
  spec.holdout = load_scenarios(root, "holdout", false);
  // every scenario is built (and run per evaluation): a bound on the whole job, checked
  // before any is loaded
  if (const std::size_t total = spec.scenarios.size() + spec.holdout.size();
      total > kMaxScenarios) {
    throw InputError(
        root.where(spec.holdout.size() > spec.scenarios.size() ? "holdout" : "scenarios"),
        "the training and held-out scenarios number " + std::to_string(total) +
            " with their Monte-Carlo draws; at most " + std::to_string(kMaxScenarios) +
            " together are allowed");
  }
  std::vector<Requirement> requirements = load_requirements(root, spec.channels);
  check_scenarios(spec, requirements);
  load_space(root, base, spec);
  std::vector<std::string> tuned_columns;
  for (const TunedParameter& p : spec.space.parameters()) tuned_columns.push_back(p.path);
  spec.objectives = load_objectives(root, spec.channels, tuned_columns);
  spec.cost = load_cost(root.section("cost"), spec.channels, std::move(requirements),
                        !spec.objectives.empty());
  spec.optimiser = load_optimiser(root.section("optimiser"), !spec.objectives.empty());

  load_warm_start(root, directory, spec);
  root.finish();
  // gains.json, summary.json and the checkpoint embed these documents kEmbeddingDepth
  // levels down: refused now if that would give a file syntune cannot read back
  for (const auto& [what, doc] : {std::pair{"the tuning file", &spec.document},
                                  std::pair{"the base experiment", &spec.base}}) {
    const int depth = json_depth(*doc);
    if (depth + kEmbeddingDepth > kMaxJsonDepth + 1) {
      throw InputError(Location(source, ""),
                       std::string(what) + " is nested " + std::to_string(depth) +
                           " levels deep; the files a job writes embed it " +
                           std::to_string(kEmbeddingDepth) + " levels deeper and syntune reads " +
                           std::to_string(kMaxJsonDepth + 1) + " at most, so it may have " +
                           std::to_string(kMaxJsonDepth + 1 - kEmbeddingDepth));
    }
  }
  return spec;
}

TuningSpec load_tuning_file(const std::filesystem::path& path,
                            std::shared_ptr<const PlantRegistry> plants) {
  json doc = read_json_file(path);
  record_input_file(path);
  return load_tuning(std::move(doc), path.filename().string(), path.parent_path(),
                     std::move(plants));
}

TuningSpec load_default_tuning() {
  json doc = json::parse(default_tuning_json());
  doc["experiment"] = json::parse(default_experiment_json());
  return load_tuning(doc, "default tuning (experiments/robot2dof/tune_fintsc.json)", ".");
}

}  // namespace syntune::tuner
