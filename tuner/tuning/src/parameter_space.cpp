#include "syntune/tuner/parameter_space.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "syntune/core/errors.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

using nlohmann::json;

const char* to_string(ParameterScale s) {
  return s == ParameterScale::linear ? "linear" : "log";
}

namespace {

std::string format(double v) {
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string nearest_hint(const std::string& path, const json& resolved) {
  const auto near = nearest_paths(path, numeric_paths(resolved, "controller"));
  std::string s;
  for (const auto& p : near) s += (s.empty() ? "" : ", ") + p;
  return s.empty() ? "" : " (nearest valid paths: " + s + ")";
}

bool numeric_array(const json& v) {
  if (!v.is_array() || v.empty()) return false;
  for (const json& e : v)
    if (!e.is_number()) return false;
  return true;
}

}  // namespace

ParameterSpace::ParameterSpace(std::vector<TunedParameter> parameters, json& resolved, int channels,
                               const std::string& where)
    : parameters_(std::move(parameters)) {
  const Location list(where, "parameters");
  if (parameters_.empty()) throw InputError(list, "no parameter to tune");
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    TunedParameter& p = parameters_[i];
    const Location at = list.index(i);
    const Location at_path = at.key("path");
    const std::string quoted = "'" + p.path + "'";
    DocumentPath path;
    try {
      path = DocumentPath::parse(p.path);
    } catch (const std::invalid_argument& e) {
      throw InputError(at_path, quoted + ": " + e.what(), InputError::Form::equals);
    }
    const auto& first = path.segments().front();
    if (!std::holds_alternative<std::string>(first) ||
        std::get<std::string>(first) != "controller" || path.segments().size() < 2) {
      throw InputError(at_path,
                       quoted +
                           ": only controller values can be tuned (paths start with "
                           "'controller.')" +
                           nearest_hint(p.path, resolved),
                       InputError::Form::equals);
    }
    for (std::size_t k = 0; k < i; ++k) {
      // the same value twice, or a whole per-channel gain and one of its entries
      // (controller.c1 and controller.c1[0]): the later would silently overwrite the other
      const DocumentPath other = DocumentPath::parse(parameters_[k].path);
      const bool same = other.segments() == path.segments();
      const bool overlaps = other.without_trailing_index().segments() == path.segments() ||
                            path.without_trailing_index().segments() == other.segments();
      if (same || overlaps) {
        throw InputError(at_path,
                         quoted + (same ? " is already parameters[" : " overlaps parameters[") +
                             std::to_string(k) + "] ('" + parameters_[k].path + "')",
                         InputError::Form::equals);
      }
    }
    // a per-channel gain held as one number: expand to one entry per channel
    if (path.ends_with_index()) {
      json* base = path.without_trailing_index().find(resolved);
      if (base && base->is_number()) {
        if (path.trailing_index() >= static_cast<std::size_t>(channels)) {
          throw InputError(at_path,
                           quoted + ": index " + std::to_string(path.trailing_index()) +
                               " is beyond the " + std::to_string(channels) + " channel(s)",
                           InputError::Form::equals);
        }
        *base = json(std::vector<double>(static_cast<std::size_t>(channels), base->get<double>()));
      }
    }
    const json* node = path.find(resolved);
    if (!node || !(node->is_number() || numeric_array(*node))) {
      throw InputError(at_path,
                       quoted +
                           ": no number at this path of the resolved experiment (see `syntune "
                           "resolve`)" +
                           nearest_hint(p.path, resolved),
                       InputError::Form::equals);
    }
    if (!std::isfinite(p.min) || !std::isfinite(p.max)) {
      throw InputError(at, "min and max must be finite numbers");
    }
    if (!(p.min < p.max)) {
      throw InputError(at.key("min"), format(p.min) + " must be below max = " + format(p.max),
                       InputError::Form::equals);
    }
    if (p.scale == ParameterScale::log && !(p.min > 0.0)) {
      throw InputError(at.key("scale"), "'log' needs min > 0 (min = " + format(p.min) + ")",
                       InputError::Form::equals);
    }
    if (!std::isfinite(p.start)) {
      p.start = node->is_number() ? node->get<double>() : (*node)[0].get<double>();
      if (p.start < p.min || p.start > p.max) {
        throw InputError(at, "the experiment's value " + format(p.start) + " of " + p.path +
                                 " lies outside [" + format(p.min) + ", " + format(p.max) +
                                 "]; give 'start' or widen the range");
      }
    } else if (p.start < p.min || p.start > p.max) {
      throw InputError(
          at.key("start"),
          format(p.start) + " lies outside [" + format(p.min) + ", " + format(p.max) + "]",
          InputError::Form::equals);
    }
    paths_.push_back(path);
    box_.lower.push_back(to_internal(i, p.min));
    box_.upper.push_back(to_internal(i, p.max));
  }
  exact_.resize(parameters_.size());
  add_exact_point(start_values());
}

void ParameterSpace::add_exact_point(const std::vector<double>& values) {
  for (std::size_t i = 0; i < parameters_.size() && i < values.size(); ++i) {
    if (parameters_[i].scale == ParameterScale::log)
      exact_[i].emplace_back(to_internal(i, values[i]), values[i]);
  }
}

double ParameterSpace::to_internal(std::size_t i, double value) const {
  return parameters_[i].scale == ParameterScale::log ? std::log10(value) : value;
}

double ParameterSpace::to_physical(std::size_t i, double z) const {
  const TunedParameter& p = parameters_[i];
  if (p.scale == ParameterScale::linear) return std::clamp(z, p.min, p.max);
  for (const auto& [internal, value] : exact_[i]) {
    if (z == internal) return value;
  }
  return std::clamp(std::pow(10.0, z), p.min, p.max);
}

std::vector<double> ParameterSpace::to_internal(const std::vector<double>& values) const {
  std::vector<double> z(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) z[i] = to_internal(i, values[i]);
  return z;
}

std::vector<double> ParameterSpace::to_physical(std::span<const double> z) const {
  std::vector<double> v(z.size());
  for (std::size_t i = 0; i < z.size(); ++i) v[i] = to_physical(i, z[i]);
  return v;
}

std::vector<double> ParameterSpace::start_values() const {
  std::vector<double> v;
  for (const TunedParameter& p : parameters_) v.push_back(p.start);
  return v;
}

void ParameterSpace::apply_values(const std::vector<double>& values, json& document) const {
  for (std::size_t i = 0; i < paths_.size(); ++i) {
    json* node = paths_[i].find(document);
    if (!node) throw std::logic_error("tuned path vanished: " + paths_[i].text());
    if (node->is_array()) {
      for (json& e : *node) e = values[i];
    } else {
      *node = values[i];
    }
  }
}

void ParameterSpace::apply(std::span<const double> z, json& document) const {
  apply_values(to_physical(z), document);
}

namespace {

void add_log_around(std::vector<TunedParameter>& out, const json& section,
                    const std::string& prefix, const std::string& key, double factor) {
  const json* v = section.contains(key) ? &section[key] : nullptr;
  if (!v) return;
  const double start = v->is_number()      ? v->get<double>()
                       : numeric_array(*v) ? (*v)[0].get<double>()
                                           : NAN;
  if (!std::isfinite(start)) return;
  if (start > 0.0) {
    out.push_back({prefix + "." + key, start / factor, start * factor, ParameterScale::log, NAN});
  } else {
    out.push_back({prefix + "." + key, 0.0, factor, ParameterScale::linear, NAN});
  }
}

void add_linear(std::vector<TunedParameter>& out, const json& section, const std::string& prefix,
                const std::string& key, double lo, double hi) {
  if (!section.contains(key)) return;
  const json& v = section[key];
  const double start = v.is_number()      ? v.get<double>()
                       : numeric_array(v) ? v[0].get<double>()
                                          : NAN;
  if (!std::isfinite(start)) return;
  out.push_back(
      {prefix + "." + key, std::min(lo, start), std::max(hi, start), ParameterScale::linear, NAN});
}

void add_mu(std::vector<TunedParameter>& out, const json& mu, const std::string& prefix) {
  const std::string type = mu.value("type", "manual");
  if (type == "manual") {
    add_log_around(out, mu, prefix, "value", 100.0);
    return;
  }
  add_log_around(out, mu, prefix, "gamma", 10.0);
  for (const char* input : {"e", "de"}) {
    if (!mu.contains("inputs") || !mu["inputs"].contains(input)) continue;
    const json& in = mu["inputs"][input];
    const std::string in_prefix = prefix + ".inputs." + input;
    add_log_around(out, in, in_prefix, "scale", 10.0);
    if (!in.contains("sets")) continue;
    for (std::size_t s = 0; s < in["sets"].size(); ++s) {
      const json& set = in["sets"][s];
      if (set.value("shape", "") != "gaussian_uncertain_sigma" || !numeric_array(set["sigma"]))
        continue;
      const double lo = set["sigma"][0].get<double>(), hi = set["sigma"][1].get<double>();
      // the upper σ moves from the lower σ up: σ_lo ≤ σ_hi by construction
      out.push_back({in_prefix + ".sets[" + std::to_string(s) + "].sigma[1]", lo,
                     std::max(3.0 * hi, 2.0 * lo), ParameterScale::linear, NAN});
    }
  }
}

}  // namespace

std::vector<TunedParameter> default_parameters(const json& resolved, const Location& where) {
  if (!resolved.contains("controller")) throw InputError(where, "no controller section");
  const json& c = resolved["controller"];
  const std::string type = c.value("type", "fintsc");
  const std::string prefix = "controller";
  std::vector<TunedParameter> out;
  if (type == "fintsc") {
    if (c.contains("c") && numeric_array(c["c"])) {
      for (std::size_t i = 0; i < c["c"].size(); ++i) {
        const double v = c["c"][i].get<double>();
        const std::string path = prefix + ".c[" + std::to_string(i) + "]";
        if (v > 0.0)
          out.push_back({path, v / 10.0, v * 10.0, ParameterScale::log, NAN});
        else
          out.push_back({path, 0.0, 10.0, ParameterScale::linear, NAN});
      }
    }
    for (int i = 1; i <= 6; ++i) add_log_around(out, c, prefix, "c" + std::to_string(i), 10.0);
    add_linear(out, c, prefix, "alpha1", 1.01, 1.99);
    add_linear(out, c, prefix, "nu_over_rho", 1.01, 1.99);
    if (c.contains("mu") && c["mu"].is_object()) {
      add_mu(out, c["mu"], prefix + ".mu");
    } else if (c.contains("mu") && c["mu"].is_array()) {
      for (std::size_t j = 0; j < c["mu"].size(); ++j)
        add_mu(out, c["mu"][j], prefix + ".mu[" + std::to_string(j) + "]");
    }
  } else if (type == "ntsmc") {
    add_log_around(out, c, prefix, "beta", 10.0);
    add_linear(out, c, prefix, "p_over_q", 1.01, 1.99);
    add_log_around(out, c, prefix, "beta2", 10.0);
    add_linear(out, c, prefix, "p2_over_q2", 1.01, 1.99);
    add_log_around(out, c, prefix, "beta3", 10.0);
    add_linear(out, c, prefix, "p3_over_q3", 1.01, 1.99);
    add_log_around(out, c, prefix, "eta", 10.0);
  } else if (type == "synergetic") {
    add_log_around(out, c, prefix, "lambda", 10.0);
    add_log_around(out, c, prefix, "T", 10.0);
  }
  if (out.empty()) {
    throw InputError(where, "'default': controller type '" + type +
                                "' has no default space; list the parameters");
  }
  return out;
}

}  // namespace syntune::tuner
