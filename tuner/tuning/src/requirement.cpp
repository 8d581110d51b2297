#include "syntune/tuner/requirement.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace syntune::tuner {

const std::vector<std::string>& requirement_metric_names() {
  static const std::vector<std::string> names = {"rmse_e",
                                                 "rmse_de",
                                                 "iae",
                                                 "itae",
                                                 "effort",
                                                 "total_variation",
                                                 "hf_power_share",
                                                 "max_abs_u",
                                                 "saturation_share",
                                                 "ripple_rms",
                                                 "ripple_peak_to_peak",
                                                 "overshoot_percent",
                                                 "rise_time",
                                                 "settling_time",
                                                 "convergence_time",
                                                 "steady_state_error"};
  return names;
}

const char* to_string(RequirementMetric m) {
  return requirement_metric_names()[static_cast<std::size_t>(m)].c_str();
}

bool needs_step_reference(RequirementMetric m) {
  return m == RequirementMetric::overshoot_percent || m == RequirementMetric::rise_time;
}

double Requirement::value(const SimulationResult& r, double horizon) const {
  if (channel >= r.channels.size()) return std::numeric_limits<double>::quiet_NaN();
  const ChannelMetrics& c = r.channels[channel];
  const auto or_horizon = [&](const std::optional<double>& v) { return v.value_or(horizon); };
  switch (metric) {
    case RequirementMetric::rmse_e:
      return c.rmse_e;
    case RequirementMetric::rmse_de:
      return c.rmse_de;
    case RequirementMetric::iae:
      return c.iae;
    case RequirementMetric::itae:
      return c.itae;
    case RequirementMetric::effort:
      return c.effort;
    case RequirementMetric::total_variation:
      return c.total_variation;
    case RequirementMetric::hf_power_share:
      return c.hf_power_share;
    case RequirementMetric::max_abs_u:
      return c.max_abs_u;
    case RequirementMetric::saturation_share:
      return c.saturation_share;
    case RequirementMetric::ripple_rms:
      return c.ripple_rms;
    case RequirementMetric::ripple_peak_to_peak:
      return c.ripple_peak_to_peak;
    case RequirementMetric::overshoot_percent:
      return c.overshoot_percent.value_or(0.0);  // unset: the output starts on the target
    case RequirementMetric::rise_time:
      // unset with an overshoot: 90 % never reached; unset without: no step to rise
      if (c.rise_time) return *c.rise_time;
      return c.overshoot_percent ? horizon : 0.0;
    case RequirementMetric::settling_time:
      return or_horizon(c.settling_time);
    case RequirementMetric::convergence_time:
      return or_horizon(c.convergence_time);
    case RequirementMetric::steady_state_error:
      return c.steady_state_error.value_or(std::numeric_limits<double>::quiet_NaN());
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double Requirement::violation(double v) const {
  if (std::isnan(v)) return 1.0;
  // bounded, so that sums over requirements and scenarios (and weight·δ) stay finite and
  // keep their order
  return std::min(std::max(0.0, -margin(v)) / scale, 1e100);
}

bool Requirement::defined(const SimulationResult& r) const {
  if (channel >= r.channels.size()) return true;  // NaN: counted as one scale
  const ChannelMetrics& c = r.channels[channel];
  switch (metric) {
    case RequirementMetric::settling_time:
      return c.settling_time.has_value();
    case RequirementMetric::convergence_time:
      return c.convergence_time.has_value();
    case RequirementMetric::rise_time:
      return c.rise_time.has_value() || !c.overshoot_percent.has_value();
    default:
      return true;
  }
}

double Requirement::violation_on(const SimulationResult& r, double horizon) const {
  const double d = violation(value(r, horizon));
  return defined(r) ? d : std::min(d + 1.0, 1e100);
}

double Requirement::margin_on(const SimulationResult& r, double horizon) const {
  return defined(r) ? margin(value(r, horizon)) : -violation_on(r, horizon) * scale;
}

std::string Requirement::label() const {
  std::ostringstream os;
  os << to_string(metric) << "[" << channel + 1 << "] " << (upper ? "<= " : ">= ") << limit;
  return os.str();
}

double soft_requirement_cost(const std::vector<Requirement>& rs, const SimulationResult& r,
                             double horizon) {
  double J = 0.0;
  for (const Requirement& q : rs) {
    if (!q.hard) J += q.weight * q.violation_on(r, horizon);
  }
  return J;
}

double hard_violation(const std::vector<Requirement>& rs, const SimulationResult& r,
                      double horizon) {
  double V = 0.0;
  for (const Requirement& q : rs) {
    if (q.hard) V += q.violation_on(r, horizon);
  }
  return V;
}

bool has_hard_requirement(const std::vector<Requirement>& rs) {
  return std::any_of(rs.begin(), rs.end(), [](const Requirement& q) { return q.hard; });
}

}  // namespace syntune::tuner
