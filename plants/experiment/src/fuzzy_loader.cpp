#include "syntune/experiment/fuzzy_loader.hpp"

#include <cmath>
#include <sstream>

#include "syntune/core/controllers/fuzzy_mu.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"

namespace syntune {

namespace {

using nlohmann::json;

std::pair<double, double> pair_of(JsonObject& o, const std::string& key, double a, double b) {
  if (auto v = o.optional_numbers(key, 2)) return {(*v)[0], (*v)[1]};
  o.record(key, json::array({a, b}));
  return {a, b};
}

IntervalMembership load_set(JsonObject s) {
  const Location ctx = s.where();
  const std::string shape = s.choice(
      "shape", "gaussian_uncertain_sigma",
      {"gaussian_uncertain_sigma", "gaussian_uncertain_mean", "triangular", "trapezoidal"});
  const double height = s.number("height", 1.0);
  IntervalMembership m;
  if (shape == "gaussian_uncertain_sigma") {
    const double mean = s.number("mean", 0.0);
    const auto [lo, hi] = pair_of(s, "sigma", 0.15, 0.25);
    m = IntervalMembership::gaussian_uncertain_sigma(mean, lo, hi, height, ctx);
  } else if (shape == "gaussian_uncertain_mean") {
    const auto [m1, m2] = pair_of(s, "mean", 0.0, 0.0);
    m = IntervalMembership::gaussian_uncertain_mean(m1, m2, s.number("sigma", 0.2), height, ctx);
  } else {
    const bool tri = shape == "triangular";
    const auto p = s.optional_numbers("points", tri ? 3 : 4);
    if (!p) throw missing_key_error(s.where(), "points");
    const double scale = s.number("lower_scale", 1.0);
    const auto [lag_l, lag_r] = pair_of(s, "lower_lag", 0.0, 0.0);
    m = tri ? IntervalMembership::triangular((*p)[0], (*p)[1], (*p)[2], scale, lag_l, lag_r, height,
                                             ctx)
            : IntervalMembership::trapezoidal((*p)[0], (*p)[1], (*p)[2], (*p)[3], scale, lag_l,
                                              lag_r, height, ctx);
  }
  s.finish();
  return m;
}

// The sets in effect as a document (the defaults of FuzzyRuleBase::paper_default).
json describe_sets(const FuzzyInput& input) {
  json sets = json::array();
  for (std::size_t i = 0; i < input.sets.size(); ++i) {
    const IntervalMembership::Description d = input.sets[i].describe();
    json s = {{"name", input.set_names[i]}, {"height", d.height}};
    switch (d.shape) {
      case IntervalShape::gaussian_uncertain_sigma:
        s["shape"] = "gaussian_uncertain_sigma";
        s["mean"] = d.points[0];
        s["sigma"] = {d.sigma_lo, d.sigma_hi};
        break;
      case IntervalShape::gaussian_uncertain_mean:
        s["shape"] = "gaussian_uncertain_mean";
        s["mean"] = {d.points[0], d.points[1]};
        s["sigma"] = d.sigma_lo;
        break;
      case IntervalShape::triangular:
      case IntervalShape::trapezoidal: {
        const bool tri = d.shape == IntervalShape::triangular;
        s["shape"] = tri ? "triangular" : "trapezoidal";
        s["points"] = tri ? json{d.points[0], d.points[1], d.points[2]}
                          : json{d.points[0], d.points[1], d.points[2], d.points[3]};
        s["lower_scale"] = d.lower_scale;
        s["lower_lag"] = {d.lag_left, d.lag_right};
        break;
      }
    }
    sets.push_back(s);
  }
  return sets;
}

void load_input(JsonObject in, FuzzyInput& input) {
  input.scale = in.number("scale", input.scale);
  input.universe_max = in.number("universe_max", input.universe_max);
  require_in(input.scale, Range::positive(), in.where(), "scale");
  require_in(input.universe_max, Range::positive(), in.where(), "universe_max");
  if (const json* sets = in.get("sets")) {
    if (!sets->is_array() || sets->empty()) {
      throw InputError(in.where("sets"), "expected a non-empty array of sets");
    }
    input.sets.clear();
    input.set_names.clear();
    for (std::size_t i = 0; i < sets->size(); ++i) {
      json* slot = in.resolved_slot("sets");
      JsonObject s = in.child((*sets)[i], in.child_path("sets[" + std::to_string(i) + "]"),
                              slot ? &(*slot)[i] : nullptr);
      input.set_names.push_back(s.string("name", "set" + std::to_string(i + 1)));
      input.sets.push_back(load_set(std::move(s)));
    }
  } else {
    in.record("sets", describe_sets(input));
  }
  in.finish();
}

int index_of(const std::vector<std::string>& names, const std::string& name,
             const Location& where) {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return static_cast<int>(i);
  }
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw InputError(where, "unknown consequent '" + name + "' (known: " + known + ")");
}

}  // namespace

FuzzyRuleBase load_rule_base(JsonObject& mu) {
  const double gamma = mu.number("gamma", 0.003);
  require_in(gamma, Range::positive(), mu.where(), "gamma");
  FuzzyRuleBase rb = FuzzyRuleBase::paper_default(gamma);
  rb.t_norm = mu.choice("t_norm", "product", {"product", "minimum"}) == "product" ? TNorm::product
                                                                                  : TNorm::minimum;
  {
    JsonObject inputs = mu.section("inputs");
    load_input(inputs.section("e"), rb.inputs[0]);
    load_input(inputs.section("de"), rb.inputs[1]);
    inputs.finish();
  }
  if (const json* cons = mu.get("consequents")) {
    if (!cons->is_array() || cons->empty()) {
      throw InputError(mu.where("consequents"), "expected a non-empty array");
    }
    rb.consequents.clear();
    for (std::size_t i = 0; i < cons->size(); ++i) {
      json* slot = mu.resolved_slot("consequents");
      JsonObject c = mu.child((*cons)[i], mu.child_path("consequents[" + std::to_string(i) + "]"),
                              slot ? &(*slot)[i] : nullptr);
      ConsequentSet set;
      set.name = c.string("name", "y" + std::to_string(i + 1));
      const auto iv = c.optional_numbers("interval", 2);
      if (!iv) throw missing_key_error(c.where(), "interval");
      c.finish();
      require_in((*iv)[0], Range::positive(), c.where(), "interval[0]");
      require_in((*iv)[1], Range::at_least((*iv)[0]), c.where(), "interval[1]");
      set.lower = gamma * (*iv)[0];
      set.upper = gamma * (*iv)[1];
      rb.consequents.push_back(set);
    }
  } else {
    json list = json::array();
    for (const ConsequentSet& set : rb.consequents) {
      list.push_back({{"name", set.name}, {"interval", {set.lower / gamma, set.upper / gamma}}});
    }
    mu.record("consequents", list);
  }
  std::vector<std::string> names;
  for (const auto& c : rb.consequents) names.push_back(c.name);
  if (const json* rules = mu.get("rules")) {
    const Location where = mu.where("rules");
    if (!rules->is_array()) throw InputError(where, "expected an array of rows");
    rb.table.clear();
    for (std::size_t i = 0; i < rules->size(); ++i) {
      const json& row = (*rules)[i];
      if (!row.is_array()) throw InputError(where.index(i), "expected an array");
      std::vector<int> r;
      for (std::size_t j = 0; j < row.size(); ++j) {
        if (!row[j].is_string()) {
          throw InputError(where.index(i).index(j), "expected a consequent name");
        }
        r.push_back(index_of(names, row[j].get<std::string>(), where.index(i).index(j)));
      }
      rb.table.push_back(r);
    }
  } else if (rb.table.size() != rb.inputs[0].sets.size() ||
             rb.table[0].size() != rb.inputs[1].sets.size()) {
    throw InputError(mu.where(), "the sets differ from Table 1's 3 x 3; give 'rules'");
  } else {
    for (const auto& row : rb.table) {
      for (int k : row) {
        if (k >= static_cast<int>(names.size())) {
          throw InputError(mu.where("consequents"),
                           std::to_string(names.size()) +
                               " consequents, but Table 1's rules use 3; give 'rules'");
        }
      }
    }
    json table = json::array();
    for (const auto& row : rb.table) {
      json r = json::array();
      for (int k : row) r.push_back(names[static_cast<std::size_t>(k)]);
      table.push_back(r);
    }
    mu.record("rules", table);
  }
  const double fallback = mu.number("fallback", 0.5);
  require_in(fallback, Range::positive(), mu.where(), "fallback");
  rb.fallback = gamma * fallback;
  if (!(rb.fallback > 0.0 && std::isfinite(rb.fallback))) {
    std::ostringstream os;
    os << gamma << " with fallback = " << fallback
       << ": gamma * fallback (the mu used when no rule fires) is " << rb.fallback
       << ", not a positive finite number; choose a gamma that keeps it so";
    throw InputError(mu.where("gamma"), os.str(), InputError::Form::equals);
  }
  rb.validate(mu.where());
  return rb;
}

std::shared_ptr<const MuSchedule> load_mu_schedule(JsonObject& mu) {
  const std::string type = mu.choice("type", "manual", {"manual", "it2", "type1"});
  if (type == "manual") {
    const double value = mu.number("value", 0.002);
    mu.finish();
    require_in(value, Range::positive(), mu.where(), "value");
    return std::make_shared<ManualMu>(value);
  }
  FuzzyRuleBase rb = load_rule_base(mu);
  std::shared_ptr<const FuzzySystem> system;
  if (type == "it2") {
    std::vector<std::string> names = type_reducer_names();
    system = std::make_shared<IntervalType2FuzzySystem>(
        std::move(rb), make_type_reducer(mu.choice("reducer", "km", names)));
  } else {
    system = std::make_shared<Type1FuzzySystem>(std::move(rb));
  }
  mu.finish();
  return std::make_shared<FuzzyMu>(system);
}

}  // namespace syntune
