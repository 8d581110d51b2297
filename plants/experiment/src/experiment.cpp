#include "syntune/experiment/experiment.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>
#include <set>
#include <sstream>

#include "syntune/core/controllers/fintsc.hpp"
#include "syntune/core/controllers/fintsc_nth.hpp"
#include "syntune/core/controllers/mu_schedule.hpp"
#include "syntune/core/controllers/ntsmc.hpp"
#include "syntune/core/controllers/synergetic.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"
#include "syntune/experiment/fuzzy_loader.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/plants/expression_plant.hpp"
#include "syntune/plants/plant_registry.hpp"

namespace syntune {

namespace {

using nlohmann::json;

// Runs `build` for each channel j; an InputError from a per-channel gain gets the
// channel appended so the user knows which entry of an array is wrong.
template <class Build>
auto for_each_channel(int channels, Build&& build) {
  std::vector<std::shared_ptr<const ChannelLaw>> laws;
  for (int j = 0; j < channels; ++j) {
    try {
      laws.push_back(build(j));
    } catch (const InputError& e) {
      if (channels == 1) throw;
      throw e.noted(" (channel " + std::to_string(j + 1) + ")");
    }
  }
  return laws;
}

// "mu": one object for every channel, or an array of one per channel.
std::vector<std::shared_ptr<const MuSchedule>> load_mu(JsonObject& controller, int channels) {
  const nlohmann::json* v = controller.get("mu");
  if (!v || v->is_object()) {  // absent: the defaults of load_mu_schedule (a manual µ)
    JsonObject mu = controller.section("mu");
    return std::vector<std::shared_ptr<const MuSchedule>>(channels, load_mu_schedule(mu));
  }
  if (!v->is_array() || static_cast<int>(v->size()) != channels) {
    throw InputError(controller.where("mu"), "expected an object or an array of " +
                                                 std::to_string(channels) +
                                                 " objects (one per channel)");
  }
  std::vector<std::shared_ptr<const MuSchedule>> out;
  for (int j = 0; j < channels; ++j) {
    nlohmann::json* slot = controller.resolved_slot("mu");
    JsonObject mu =
        controller.child((*v)[j], controller.child_path("mu[" + std::to_string(j) + "]"),
                         slot ? &(*slot)[j] : nullptr);
    out.push_back(load_mu_schedule(mu));
  }
  return out;
}

}  // namespace

namespace {

// The FINTSC coefficients c of every channel: one array for every channel, an array of
// arrays per channel, or keys c1..cn; absent, the paper's (the arm, n = 2; the actuator,
// n = 3).
std::vector<std::vector<double>> load_fintsc_coefficients(JsonObject& c,
                                                          const std::vector<int>& orders) {
  const int m = static_cast<int>(orders.size());
  const std::size_t n = orders.size();
  const int max_order = *std::max_element(orders.begin(), orders.end());
  std::vector<std::vector<double>> cs(n);
  if (const json* cv = c.get("c")) {
    const bool nested = cv->is_array() && !cv->empty() && (*cv)[0].is_array();
    for (int j = 0; j < m; ++j) {
      const json& row = nested ? (cv->size() == n ? (*cv)[j] : json()) : *cv;
      if (!row.is_array() || row.size() != static_cast<std::size_t>(orders[j])) {
        throw InputError(c.where("c"), "expected " + std::to_string(orders[j]) +
                                           " coefficients c1..cn" +
                                           (m > 1 ? " for channel " + std::to_string(j + 1) : "") +
                                           " (or one array per channel)");
      }
      for (const json& v : row) {
        if (!v.is_number()) throw InputError(c.where("c"), "expected numbers");
        cs[j].push_back(v.get<double>());
      }
    }
  } else {
    // absent: the paper's coefficients for the arm (n = 2) and the actuator (n = 3)
    for (int i = 1; i <= max_order; ++i) {
      const std::string key = "c" + std::to_string(i);
      const bool has = c.has(key);
      const auto v = c.optional_numbers(key, n);
      json resolved = json::array();
      for (int j = 0; j < m; ++j) {
        if (i > orders[j]) {
          resolved.push_back(0.0);
          continue;
        }
        const std::vector<double> paper = FintscNGains::paper_coefficients(orders[j]);
        if (!has && paper.empty()) {
          throw InputError(c.where(), "give c (or c1..c" + std::to_string(orders[j]) +
                                          ") for relative degree " + std::to_string(orders[j]));
        }
        cs[j].push_back(has ? (*v)[j] : paper[i - 1]);
        resolved.push_back(cs[j].back());
      }
      if (!has) {
        const bool uniform = std::all_of(resolved.begin(), resolved.end(),
                                         [&](const json& x) { return x == resolved[0]; });
        c.record(key, uniform ? resolved[0] : resolved);
      }
    }
  }
  return cs;
}

std::vector<std::shared_ptr<const ChannelLaw>> load_fintsc_laws(JsonObject& c,
                                                                const std::vector<int>& orders) {
  const int m = static_cast<int>(orders.size());
  const std::size_t n = orders.size();
  const int max_order = *std::max_element(orders.begin(), orders.end());
  const FintscNGains d;
  const bool c_keys = !c.has("c");  // c1..cn: errors name those keys, not c[i]
  const std::vector<std::vector<double>> cs = load_fintsc_coefficients(c, orders);
  const auto a1 = c.numbers("alpha1", n, max_order == 2 ? 1.1064 : d.alpha1);
  const auto nr = c.numbers("nu_over_rho", n, d.nu_over_rho);
  const auto eta_d = c.numbers("eta_d", n, d.eta_d);
  const auto eps = c.numbers("epsilon_s", n, d.epsilon_s);
  const auto eps_g = c.numbers("epsilon_g", n, d.epsilon_g);
  const std::string form_name = c.choice("surface", "exact", {"exact", "paper", "nonsingular"});
  const SurfaceForm form = form_name == "exact"   ? SurfaceForm::exact
                           : form_name == "paper" ? SurfaceForm::paper
                                                  : SurfaceForm::nonsingular;
  const auto mu = load_mu(c, m);
  c.finish();
  return for_each_channel(m, [&](int j) -> std::shared_ptr<const ChannelLaw> {
    FintscNGains g{cs[j], a1[j], nr[j], eta_d[j], eps[j], eps_g[j], form};
    if (c_keys) {  // the ranges of FintscNGains::validate: c1..c(n-1) >= 0, cn > 0
      for (int i = 0; i < orders[j]; ++i) {
        require_in(cs[j][i], i + 1 < orders[j] ? Range::non_negative() : Range::positive(),
                   c.where(), "c" + std::to_string(i + 1));
      }
    }
    g.validate(c.where());
    // n = 2, exact or nonsingular: eq. (7) itself (fintsc.hpp), identical and cheaper
    if (orders[j] == 2 && form != SurfaceForm::paper) {
      FintscGains g2{cs[j][0], cs[j][1], a1[j], nr[j], eta_d[j], eps[j]};
      return std::make_shared<Fintsc>(g2, mu[j]);
    }
    return std::make_shared<FintscN>(g, mu[j]);
  });
}

std::vector<std::shared_ptr<const ChannelLaw>> load_ntsmc_laws(JsonObject& c,
                                                               const std::vector<int>& orders) {
  const int m = static_cast<int>(orders.size());
  const std::size_t n = orders.size();
  const bool any_second = std::count(orders.begin(), orders.end(), 2) > 0;
  const NtsmcGains d;
  const bool any_third = std::count(orders.begin(), orders.end(), 3) > 0;
  // second order: beta, p_over_q; third order: beta2, p2_over_q2, beta3, p3_over_q3
  std::vector<double> beta(n, d.beta), pq(n, d.p_over_q), beta3(n, d.beta3), pq3(n, d.p3_over_q3),
      eps(n, d.epsilon);
  if (any_second) {
    beta = c.numbers("beta", n, d.beta);
    pq = c.numbers("p_over_q", n, d.p_over_q);
  }
  std::vector<double> beta2 = beta, pq2 = pq;
  if (any_third) {
    beta2 = c.numbers("beta2", n, NtsmcGains::default_beta2);
    pq2 = c.numbers("p2_over_q2", n, NtsmcGains::default_p2_over_q2);
    beta3 = c.numbers("beta3", n, d.beta3);
    pq3 = c.numbers("p3_over_q3", n, d.p3_over_q3);
    eps = c.numbers("epsilon", n, d.epsilon);
  }
  const auto eta = c.numbers("eta", n, d.eta);
  const auto eta_d = c.numbers("eta_d", n, d.eta_d);
  const auto phi = c.numbers("phi", n, d.phi);
  const std::string sw = c.choice("switch", "sign", {"sign", "sat", "tanh"});
  c.finish();
  const SwitchFunction f = sw == "sign"  ? SwitchFunction::sign
                           : sw == "sat" ? SwitchFunction::sat
                                         : SwitchFunction::tanh;
  return for_each_channel(m, [&](int j) {
    const bool third = orders[j] == 3;
    if (third) {  // they fill NtsmcGains' beta and p_over_q: errors name the file's keys
      require_in(beta2[j], Range::positive(), c.where(), "beta2");
      require_in(pq2[j], Range::open(1.0, 2.0), c.where(), "p2_over_q2");
    }
    NtsmcGains g{third ? beta2[j] : beta[j],
                 third ? pq2[j] : pq[j],
                 eta[j],
                 eta_d[j],
                 f,
                 phi[j],
                 beta3[j],
                 pq3[j],
                 eps[j]};
    g.validate(c.where());
    return std::make_shared<Ntsmc>(g, orders[j]);
  });
}

std::vector<std::shared_ptr<const ChannelLaw>> load_synergetic_laws(
    JsonObject& c, const std::vector<int>& orders) {
  const int m = static_cast<int>(orders.size());
  const std::size_t n = orders.size();
  const SynergeticGains d;
  const auto lambda = c.numbers("lambda", n, d.lambda);
  const auto T = c.numbers("T", n, d.T);
  c.finish();
  return for_each_channel(m, [&](int j) {
    SynergeticGains g{lambda[j], T[j]};
    g.validate(c.where());
    return std::make_shared<Synergetic>(g, orders[j]);
  });
}

}  // namespace

std::shared_ptr<const Controller> load_controller(JsonObject& c, const std::vector<int>& orders) {
  auto controller = std::make_shared<Controller>();
  controller->name = c.choice("type", "fintsc", {"fintsc", "ntsmc", "synergetic"});
  try {
    controller->laws = controller->name == "fintsc"  ? load_fintsc_laws(c, orders)
                       : controller->name == "ntsmc" ? load_ntsmc_laws(c, orders)
                                                     : load_synergetic_laws(c, orders);
  } catch (const InputError& e) {
    // a law that refuses the plant's relative degree names no key: it is the type's
    if (e.located()) throw;
    throw e.within(c.where("type"));
  }
  return controller;
}

namespace {

Reference load_reference(JsonObject r) {
  const double offset = r.number("offset", 0.0);
  std::vector<Reference::Sine> sines;
  std::vector<Reference::SmoothStep> steps;
  if (const json* list = r.get("sines")) {
    if (!list->is_array()) throw InputError(r.where("sines"), "expected an array");
    for (std::size_t i = 0; i < list->size(); ++i) {
      json* slot = r.resolved_slot("sines");
      JsonObject s = r.child((*list)[i], r.child_path("sines[" + std::to_string(i) + "]"),
                             slot ? &(*slot)[i] : nullptr);
      Reference::Sine sine{s.number("amplitude", 1.0), s.number("frequency", 1.0),
                           s.number("phase", 0.0)};
      s.finish();
      require_in(sine.amplitude, Range{}, s.where(), "amplitude");
      require_in(sine.frequency, Range::non_negative(), s.where(), "frequency");
      require_in(sine.phase, Range{}, s.where(), "phase");
      sines.push_back(sine);
    }
  }
  if (const json* list = r.get("steps")) {
    if (!list->is_array()) throw InputError(r.where("steps"), "expected an array");
    for (std::size_t i = 0; i < list->size(); ++i) {
      json* slot = r.resolved_slot("steps");
      JsonObject s = r.child((*list)[i], r.child_path("steps[" + std::to_string(i) + "]"),
                             slot ? &(*slot)[i] : nullptr);
      Reference::SmoothStep step{s.number("t_start", 0.0), s.number("t_end", 1.0),
                                 s.number("height", 1.0)};
      s.finish();
      require_in(step.t_start, Range::non_negative(), s.where(), "t_start");
      require_in(step.t_end, Range{step.t_start, INFINITY, true, true}, s.where(), "t_end");
      require_in(step.height, Range{}, s.where(), "height");
      steps.push_back(step);
    }
  }
  r.finish();
  require_in(offset, Range{}, r.where(), "offset");
  return Reference(offset, std::move(sines), std::move(steps));
}

// One disturbance term (recursive for "sum").
void load_disturbance_term(JsonObject d, std::vector<Disturbance::Sine>& sines,
                           std::vector<Disturbance::UniformNoise>& noises) {
  const std::string type = d.choice(
      "type", "none", {"none", "switched_sine", "sin_minus_3cos", "sine", "uniform_noise", "sum"});
  if (type == "none") {
  } else if (type == "switched_sine" || type == "sine") {
    // ζ·sin(ω·t + φ) for t ≥ t_on (paper Fig. 6: ζ·sin 3t after 5 s)
    const double zeta = d.number("zeta", 1.0), w = d.number("frequency", 3.0);
    const double phase = d.number("phase", 0.0);
    const double t_on = d.number("t_on", type == "switched_sine" ? 5.0 : 0.0);
    require_in(w, Range::non_negative(), d.where(), "frequency");
    require_in(t_on, Range::non_negative(), d.where(), "t_on");
    require_in(zeta, Range{}, d.where(), "zeta");
    sines.push_back({zeta, w, phase, t_on});
  } else if (type == "sin_minus_3cos") {
    // ζ·(sin ωt − 3·cos ωt) (paper Fig. 13, ω = 3)
    const double zeta = d.number("zeta", 0.1), w = d.number("frequency", 3.0);
    const double t_on = d.number("t_on", 0.0);
    require_in(w, Range::non_negative(), d.where(), "frequency");
    require_in(t_on, Range::non_negative(), d.where(), "t_on");
    require_in(zeta, Range{}, d.where(), "zeta");
    sines.push_back({zeta, w, 0.0, t_on});
    sines.push_back({3.0 * zeta, w, -std::numbers::pi / 2, t_on});
  } else if (type == "uniform_noise") {
    const double a = d.number("amplitude", 0.1), t_on = d.number("t_on", 0.0);
    require_in(a, Range::non_negative(), d.where(), "amplitude");
    require_in(t_on, Range::non_negative(), d.where(), "t_on");
    noises.push_back({a, t_on});
  } else {
    const json& terms = d.require("terms");
    if (!terms.is_array()) throw InputError(d.where("terms"), "expected an array");
    json* slot = d.resolved_slot("terms");
    for (std::size_t i = 0; i < terms.size(); ++i) {
      load_disturbance_term(d.child(terms[i], d.child_path("terms[" + std::to_string(i) + "]"),
                                    slot ? &(*slot)[i] : nullptr),
                            sines, noises);
    }
  }
  d.finish();
}

Disturbance load_disturbance(JsonObject d) {
  std::vector<Disturbance::Sine> sines;
  std::vector<Disturbance::UniformNoise> noises;
  load_disturbance_term(std::move(d), sines, noises);
  return Disturbance(std::move(sines), std::move(noises));
}

// An object (same for every channel) or an array of one object per channel; when
// absent, `fallback` (a document) is read as if the file had it.
template <class T, class Load>
std::vector<T> per_channel(JsonObject& parent, const std::string& key, int m, Load&& load,
                           const json& fallback) {
  const json* v = parent.get(key);
  if (!v) {
    T one = load(parent.child(fallback, parent.child_path(key), parent.resolved_slot(key)));
    return std::vector<T>(m, one);
  }
  if (v->is_object()) {
    T one = load(parent.child(*v, parent.child_path(key), parent.resolved_slot(key)));
    return std::vector<T>(m, one);
  }
  if (!v->is_array() || static_cast<int>(v->size()) != m) {
    throw InputError(parent.where(key), "expected an object or an array of " + std::to_string(m) +
                                            " objects (one per channel)");
  }
  std::vector<T> out;
  json* slot = parent.resolved_slot(key);
  for (int j = 0; j < m; ++j) {
    out.push_back(load(parent.child((*v)[j], parent.child_path(key) + "[" + std::to_string(j) + "]",
                                    slot ? &(*slot)[j] : nullptr)));
  }
  return out;
}

// "channels": [{"output": "x", "input": "u", "order": 2, "f": "...", "b": "1" | [..]}].
// With `model` (true_dynamics), output, input and order come from the model and only
// f and b may be given.
std::vector<ExpressionChannel> load_expression_channels(
    JsonObject& section, const std::vector<ExpressionChannel>* model) {
  const json& list = section.require("channels");
  if (!list.is_array() || list.empty()) {
    throw InputError(section.where("channels"), "expected a non-empty array of channels");
  }
  if (model && list.size() != model->size()) {
    throw InputError(section.where("channels"), "expected " + std::to_string(model->size()) +
                                                    " channels, as in plant.channels");
  }
  std::vector<ExpressionChannel> out;
  for (std::size_t j = 0; j < list.size(); ++j) {
    json* slot = section.resolved_slot("channels");
    JsonObject c = section.child(list[j], section.child_path("channels[" + std::to_string(j) + "]"),
                                 slot ? &(*slot)[j] : nullptr);
    ExpressionChannel ch = model ? (*model)[j] : ExpressionChannel{};
    if (!model) {
      ch.output = c.string("output", list.size() == 1 ? "y" : "y" + std::to_string(j + 1));
      ch.input = c.string("input", list.size() == 1 ? "u" : "u" + std::to_string(j + 1));
      ch.output_unit = c.string("output_unit", "");
      ch.input_unit = c.string("input_unit", "");
      const long order = c.integer("order", 2, 1, kMaxOrder);
      ch.order = static_cast<int>(order);
      if (const json* names = c.get("states")) {
        if (!names->is_array()) throw InputError(c.where("states"), "expected an array of names");
        for (const json& nm : *names) {
          if (!nm.is_string()) throw InputError(c.where("states"), "expected names (strings)");
          ch.states.push_back(nm.get<std::string>());
        }
      }
    }
    ch.f = c.string("f", model ? ch.f : "0");
    if (const json* b = c.get("b")) {
      ch.b.clear();
      if (b->is_string()) {
        ch.b.push_back(b->get<std::string>());
      } else if (b->is_array()) {
        for (const json& e : *b) {
          if (!e.is_string()) throw InputError(c.where("b"), "expected expressions (strings)");
          ch.b.push_back(e.get<std::string>());
        }
      } else {
        throw InputError(c.where("b"), "expected an expression or an array of expressions");
      }
    }
    c.finish();
    out.push_back(ch);
  }
  return out;
}

StateVector to_state(const std::vector<double>& v) {
  StateVector s(static_cast<Eigen::Index>(v.size()));
  for (std::size_t i = 0; i < v.size(); ++i) s[static_cast<Eigen::Index>(i)] = v[i];
  return s;
}

// The registry and the plants' constructors know neither the file nor the key: add them.
template <class Build>
auto in_context(const Location& where, Build&& build, const std::string& note = "") {
  try {
    return build();
  } catch (const InputError& e) {
    throw e.within(where).noted(note);
  }
}

// plant.parameters: a built-in plant's, each within its range, over its defaults; an
// expression plant's, declared by the file. (The resolved document records them.)
ParameterTable load_plant_parameters(JsonObject& plant, const PlantFactory* factory) {
  const bool expression = factory == nullptr;
  ParameterTable nominal;
  if (expression) {
    std::vector<Parameter> declared;
    if (auto params = plant.object("parameters")) {
      for (const auto& [key, value] : params->raw().items()) {
        const double v = params->number(key, 0.0);
        require_in(v, Range{}, params->where(), key);
        declared.push_back({key, v, "", "user parameter", -INFINITY, INFINITY});
      }
      params->finish();
    }
    nominal = ParameterTable(std::move(declared));
  } else {
    nominal = factory->default_parameters();
    if (auto params = plant.object("parameters")) {
      for (const Parameter& p : nominal.entries()) {
        if (auto v = params->optional_number(p.name))
          nominal.set(p.name, *v, params->where(p.name));
      }
      params->finish();
    }
    json resolved_parameters = json::object();
    for (const Parameter& p : nominal.entries()) resolved_parameters[p.name] = p.value;
    plant.record("parameters", resolved_parameters);
  }
  return nominal;
}

// The true plant's parameters: the nominal ones scaled by scenario.mismatch.
ParameterTable true_parameters(JsonObject& sc, const ParameterTable& nominal) {
  ParameterTable truth = nominal;
  if (auto mismatch = sc.object("mismatch")) {
    for (const Parameter& p : nominal.entries()) {
      if (auto f = mismatch->optional_number(p.name)) {
        require_in(*f, Range::positive(), mismatch->where(), p.name);
        try {
          truth.set(p.name, p.value * *f, mismatch->where(p.name));
        } catch (const InputError& e) {
          throw e.noted(" (true value)");
        }
      }
    }
    mismatch->finish();
  }
  return truth;
}

// The controller's model (nominal parameters) and the true plant.
void build_plants(JsonObject& plant, JsonObject& sc, const PlantFactory* factory,
                  const ParameterTable& nominal, const ParameterTable& truth, Experiment& ex) {
  const bool expression = factory == nullptr;
  if (expression) {
    const std::string name = plant.string("name", "user plant");
    const std::vector<ExpressionChannel> model_channels = load_expression_channels(plant, nullptr);
    std::vector<ExpressionChannel> true_channels = model_channels;
    if (auto truth_section = plant.object("true_dynamics")) {
      true_channels = load_expression_channels(*truth_section, &model_channels);
      truth_section->finish();
    }
    const auto model =
        std::make_shared<ExpressionPlant>(name, model_channels, nominal, plant.where());
    const auto real =
        std::make_shared<ExpressionPlant>(name, true_channels, truth, plant.where("true_dynamics"));
    // a parameter no expression reads has no effect: most often a misspelt name
    std::set<std::string> read = model->parameters_read();
    read.merge(real->parameters_read());
    for (const Parameter& q : nominal.entries()) {
      if (!read.contains(q.name)) {
        throw InputError(plant.where("parameters").key(q.name),
                         "no expression reads it (the f and b of channels and of "
                         "true_dynamics); remove it, or check the names the expressions use");
      }
    }
    ex.model = model;
    ex.plant = real;
  } else {
    ex.model = in_context(plant.where("parameters"), [&] { return factory->make(nominal); });
    ex.plant = in_context(
        sc.where("mismatch"), [&] { return factory->make(truth); }, " (the true plant)");
  }
}

// plant.initial_state or plant.initial_outputs, over the factory's default state; an
// expression plant's right-hand sides must be finite there.
std::vector<double> load_initial_state(JsonObject& plant, const Experiment& ex,
                                       const PlantFactory* factory, const ParameterTable& nominal) {
  const bool expression = factory == nullptr;
  const int nx = ex.plant->state_dim();
  const std::size_t nxs = static_cast<std::size_t>(nx);
  std::vector<double> x0(nxs, 0.0);
  if (factory) {
    const StateVector d =
        factory->initial_state ? factory->initial_state(nominal) : factory->default_initial_state;
    if (d.size() == nx) x0.assign(d.data(), d.data() + nx);
  }
  const bool has_state = plant.has("initial_state"), has_outputs = plant.has("initial_outputs");
  if (has_state && has_outputs) {
    throw InputError(plant.where(), "give initial_state or initial_outputs, not both");
  }
  if (auto v = plant.optional_numbers("initial_state", nxs)) x0 = *v;
  if (const json* outs = plant.get("initial_outputs")) {
    if (!outs->is_array()) throw InputError(plant.where("initial_outputs"), "expected an array");
    std::vector<double> y;
    for (const json& v : *outs) {
      if (!v.is_number()) throw InputError(plant.where("initial_outputs"), "expected numbers");
      y.push_back(v.get<double>());
    }
    if (expression) {  // the states are the output derivatives themselves
      if (y.size() != nxs) {
        throw InputError(plant.where("initial_outputs"),
                         "expected " + std::to_string(nx) + " values");
      }
      x0 = y;
    } else {
      if (!factory->state_from_outputs) {
        throw InputError(plant.where("initial_outputs"),
                         "plant '" + factory->type + "' takes initial_state only");
      }
      try {
        const StateVector x = factory->state_from_outputs(nominal, y);
        x0.assign(x.data(), x.data() + x.size());
      } catch (const InputError& e) {
        throw e.within(plant.where("initial_outputs"));
      }
    }
  }
  for (int i = 0; i < nx; ++i) {
    require_in(x0[i], Range{}, plant.where(), "initial_state[" + std::to_string(i) + "]");
  }
  if (!has_outputs) plant.record("initial_state", x0);
  if (expression) {
    const StateVector xs = to_state(x0);
    static_cast<const ExpressionPlant&>(*ex.model).check_finite(0.0, xs);
    static_cast<const ExpressionPlant&>(*ex.plant).check_finite(0.0, xs);
  }
  return x0;
}

// plant.limits over the plant's default limits.
PlantLimits load_limits(std::optional<JsonObject>& limits, const Plant& true_plant) {
  const int nx = true_plant.state_dim();
  const int m = true_plant.channel_count();
  const std::size_t mm = static_cast<std::size_t>(m);
  PlantLimits out = true_plant.default_limits();
  if (limits) {
    const auto lo = limits->numbers("input_min", mm, -INFINITY);
    const auto hi = limits->numbers("input_max", mm, INFINITY);
    for (int j = 0; j < m; ++j) {
      if (!(lo[j] < hi[j])) {
        throw InputError(limits->where("input_min"),
                         "must be below input_max for channel " + std::to_string(j + 1),
                         InputError::Form::phrase);
      }
      out.input_min[j] = lo[j];
      out.input_max[j] = hi[j];
    }
    if (auto b = limits->optional_numbers("state_bound", static_cast<std::size_t>(nx))) {
      for (int i = 0; i < nx; ++i) {
        require_in((*b)[i], Range::positive(), limits->where(), "state_bound");
        out.state_bound[i] = (*b)[i];
      }
    }
    out.input_hard_bound = limits->number("input_hard_bound", out.input_hard_bound);
    require_in(out.input_hard_bound, Range::positive(), limits->where(), "input_hard_bound");
    limits->finish();
  }

  return out;
}

// The scenario section (the mismatch is read with the plant): horizon, sample time,
// mode, integrator, references, disturbances, noises and seed.
void load_scenario(JsonObject& sc, const Plant& true_plant, const std::vector<double>& x0,
                   Scenario& s) {
  const int nx = true_plant.state_dim();
  const int m = true_plant.channel_count();
  s.initial_state = to_state(x0);
  s.horizon = sc.number("horizon", 20.0);
  s.Ts = sc.number("Ts", 1e-3);
  require_in(s.horizon, Range::open(0.0, 1e7), sc.where(), "horizon");
  require_in(s.Ts, Range::positive(), sc.where(), "Ts");
  if (s.Ts > s.horizon) {  // before anything that depends on Ts (the chatter cut-off) fails
    throw InputError(
        sc.where("Ts"),
        message_number(s.Ts) + " must not exceed the horizon " + message_number(s.horizon),
        InputError::Form::equals);
  }
  if (s.horizon / s.Ts > 1e9) {
    throw InputError(sc.where("Ts"), "horizon/Ts exceeds 1e9 samples");
  }
  s.mode = sc.choice("mode", "sampled", {"sampled", "continuous"}) == "sampled"
               ? ControlMode::sampled
               : ControlMode::continuous;
  {
    std::optional<JsonObject> in = sc.section("integrator");
    s.integrator.kind = in->choice("type", "rk4", {"rk4", "dormand_prince"}) == "rk4"
                            ? IntegratorKind::rk4
                            : IntegratorKind::dormand_prince;
    const long k = in->integer("substeps", 1, 1, 1000000);
    s.integrator.substeps = static_cast<int>(k);
    s.integrator.dormand_prince.rtol = in->number("rtol", s.integrator.dormand_prince.rtol);
    s.integrator.dormand_prince.atol = in->number("atol", s.integrator.dormand_prince.atol);
    s.integrator.dormand_prince.max_steps =
        in->integer("max_steps", s.integrator.dormand_prince.max_steps, 1, 1000000000);
    require_in(s.integrator.dormand_prince.rtol, Range::positive(), in->where(), "rtol");
    require_in(s.integrator.dormand_prince.atol, Range::positive(), in->where(), "atol");
    require_in(static_cast<double>(s.integrator.dormand_prince.max_steps), Range::closed(1, 1e9),
               in->where(), "max_steps");
    in->finish();
  }
  static const json default_reference = json::parse(R"({"sines": [{}]})");  // sin t
  static const json no_disturbance = json::parse(R"({"type": "none"})");
  s.references = per_channel<Reference>(sc, "reference", m, load_reference, default_reference);
  s.disturbances = per_channel<Disturbance>(sc, "disturbance", m, load_disturbance, no_disturbance);
  if (auto noise = sc.object("measurement_noise")) {
    const auto a = noise->numbers("amplitude", static_cast<std::size_t>(nx), 0.0);
    noise->finish();
    for (int i = 0; i < nx; ++i)
      require_in(a[i], Range::non_negative(), noise->where(), "amplitude");
    s.measurement_noise = to_state(a);
  }
  if (auto noise = sc.object("fuzzy_input_noise")) {
    const auto a = noise->numbers("amplitude", 2, 0.0);
    noise->finish();
    for (int k = 0; k < 2; ++k)
      require_in(a[k], Range::non_negative(), noise->where(), "amplitude");
    s.mu_input_noise = {a[0], a[1]};
  }
  const long seed = sc.integer("seed", 1, 0, 9000000000000000L);
  s.seed = static_cast<std::uint64_t>(seed);
  sc.finish();
}

// The outputs section: trace, plot and the metric options.
void load_outputs(JsonObject& out, double Ts, Experiment& ex) {
  ex.outputs.trace = out.boolean("trace", true);
  ex.outputs.plot = out.boolean("plot", false);
  const long every = out.integer("trace_every", 1, 1, 1000000000);
  ex.run_options.trace_every = static_cast<int>(every);
  ex.run_options.metrics.convergence_band = out.number("convergence_band", 0.01);
  ex.run_options.metrics.chatter_cutoff_hz = out.number("chatter_cutoff_hz", 10.0);
  ex.run_options.metrics.chatter_from = out.number("chatter_from", 0.0);
  ex.run_options.metrics.settling_percent = out.number("settling_percent", 2.0);
  ex.run_options.metrics.steady_state_window = out.optional_number("steady_state_window");
  require_in(ex.run_options.metrics.chatter_from, Range::non_negative(), out.where(),
             "chatter_from");
  require_in(ex.run_options.metrics.settling_percent, Range{0.0, 100.0, true, false}, out.where(),
             "settling_percent");
  if (ex.run_options.metrics.steady_state_window) {
    require_in(*ex.run_options.metrics.steady_state_window, Range::positive(), out.where(),
               "steady_state_window");
  }
  require_in(ex.run_options.metrics.convergence_band, Range::positive(), out.where(),
             "convergence_band");
  require_in(ex.run_options.metrics.chatter_cutoff_hz, Range::open(0.0, 0.5 / Ts), out.where(),
             "chatter_cutoff_hz");
  out.finish();
}

}  // namespace

Experiment load_experiment(const json& document, const std::string& source,
                           const PlantRegistry& plants) {
  Experiment ex;
  ex.source = source;
  ex.document = document;
  ex.resolved = json::object();
  JsonObject root(document, source, "", &ex.resolved);
  const long version = root.integer("syntune_experiment", 1, 1, 1);
  if (version != 1) {
    throw InputError(root.where("syntune_experiment"),
                     std::to_string(version) + ": this syntune reads experiment format 1",
                     InputError::Form::equals);
  }
  ex.name = root.string("name", "experiment");
  ex.description = root.string("description", "");

  // ---- plant (the scenario's mismatch builds the true plant)
  JsonObject plant = root.section("plant");
  JsonObject sc = root.section("scenario");
  const std::string plant_type = plant.string("type", "robot2dof");
  const PlantFactory* factory =
      plant_type == "expression"
          ? nullptr
          : in_context(plant.where("type"), [&] { return &plants.find(plant_type); });
  const ParameterTable nominal = load_plant_parameters(plant, factory);
  build_plants(plant, sc, factory, nominal, true_parameters(sc, nominal), ex);
  const std::vector<double> x0 = load_initial_state(plant, ex, factory, nominal);
  std::optional<JsonObject> limits = plant.object("limits");
  plant.finish();
  ex.limits = load_limits(limits, *ex.plant);

  // ---- scenario
  load_scenario(sc, *ex.plant, x0, ex.scenario);

  // ---- controller
  JsonObject c = root.section("controller");
  ex.controller = load_controller(c, ex.plant->shape().channel_orders);
  for (int j = 0; j < ex.plant->channel_count(); ++j) {
    try {
      ex.controller->laws[j]->check_order(ex.plant->channel_order(j));
    } catch (const InputError& e) {
      throw e.within(c.where("type"));
    }
  }

  // ---- outputs
  JsonObject out = root.section("outputs");
  load_outputs(out, ex.scenario.Ts, ex);
  root.finish();

  ex.scenario.validate(*ex.plant, source + ": scenario");
  if (ex.outputs.trace || ex.outputs.plot) {  // a plot is drawn from the trace in memory
    try {
      require_trace_fits(*ex.plant, ex.scenario, ex.run_options.trace_every);
    } catch (const InputError& e) {
      throw e.within(root.where());
    }
  }
  return ex;
}

Experiment load_default_experiment() {
  return load_experiment(json::parse(default_experiment_json()),
                         "default experiment (experiments/robot2dof/fintsc.json)");
}

Experiment load_experiment_file(const std::filesystem::path& path, const PlantRegistry& plants) {
  json doc = read_json_file(path);
  record_input_file(path);
  return load_experiment(std::move(doc), path.filename().string(), plants);
}

}  // namespace syntune
