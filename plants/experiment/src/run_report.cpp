#include "syntune/experiment/run_report.hpp"

#include <cmath>
#include <cstdio>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "syntune/core/design_checks.hpp"
#include "syntune/core/errors.hpp"

namespace syntune {

namespace {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? number_or_null(*v) : nlohmann::json(nullptr);
}

nlohmann::json polynomial_json(const std::vector<double>& coefficients) {
  const PolynomialCheck check = check_polynomial(coefficients);
  nlohmann::json roots = nlohmann::json::array();
  for (const auto& r : check.roots) roots.push_back({r.real(), r.imag()});
  return {{"coefficients", coefficients},
          {"roots", roots},
          {"hurwitz", check.hurwitz},
          {"slowest_pole", check.slowest_real_part}};
}

}  // namespace

nlohmann::json result_to_json(const Experiment& ex, const SimulationResult& r) {
  nlohmann::json j;
  j["syntune_result"] = 1;
  j["experiment"] = ex.name;
  j["status"] = to_string(r.status);
  j["end_time"] = r.end_time;
  j["reason"] = r.reason;
  const PlantShape& shape = ex.plant->shape();
  nlohmann::json channels = nlohmann::json::array();
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    const ChannelMetrics& m = r.channels[c];
    nlohmann::json ch;
    ch["output"] = shape.output_names[c];
    ch["input"] = shape.input_names[c];
    ch["rmse_e"] = number_or_null(m.rmse_e);
    ch["rmse_de"] = number_or_null(m.rmse_de);
    ch["nmse_percent"] = number_or_null(m.nmse_percent);
    ch["iae"] = number_or_null(m.iae);
    ch["itae"] = number_or_null(m.itae);
    ch["effort"] = number_or_null(m.effort);
    ch["total_variation"] = number_or_null(m.total_variation);
    ch["hf_power_share"] = number_or_null(m.hf_power_share);
    ch["max_abs_u"] = number_or_null(m.max_abs_u);
    ch["time_saturated"] = m.time_saturated;
    ch["convergence_time"] = optional_json(m.convergence_time);
    ch["overshoot_percent"] = optional_json(m.overshoot_percent);
    ch["rise_time"] = optional_json(m.rise_time);
    ch["settling_time"] = optional_json(m.settling_time);
    ch["steady_state_error"] = optional_json(m.steady_state_error);
    ch["saturation_share"] = number_or_null(m.saturation_share);
    ch["ripple_rms"] = number_or_null(m.ripple_rms);
    ch["ripple_peak_to_peak"] = number_or_null(m.ripple_peak_to_peak);
    ch["samples"] = m.samples;
    ch["guard_hits"] = r.events[c].guard_hits;
    ch["fuzzy_fallbacks"] = r.events[c].fuzzy_fallbacks;
    if (auto poly = ex.controller->laws[c]->design_polynomials()) {
      ch["design"] = {{"manifold_polynomial", polynomial_json(poly->manifold)},
                      {"paper_polynomial", polynomial_json(poly->paper)}};
    }
    channels.push_back(ch);
  }
  j["channels"] = channels;
  if (!r.plant_events.empty()) {
    nlohmann::json events;
    const auto names = ex.plant->event_names();
    for (std::size_t k = 0; k < names.size(); ++k)
      events[std::string(names[k])] = r.plant_events[k];
    j["plant_events"] = events;
  }
  j["saturated_samples"] = r.saturated_samples;
  if (r.integrator_steps.accepted > 0) {
    j["integrator"] = {{"accepted_steps", r.integrator_steps.accepted},
                       {"rejected_steps", r.integrator_steps.rejected}};
  }
  j["metric_options"] = {
      {"convergence_band", ex.run_options.metrics.convergence_band},
      {"chatter_cutoff_hz", ex.run_options.metrics.chatter_cutoff_hz},
      {"chatter_from", ex.run_options.metrics.chatter_from},
      {"settling_percent", ex.run_options.metrics.settling_percent},
      {"steady_state_window", optional_json(ex.run_options.metrics.steady_state_window)}};
  j["input"] = ex.document;
  return j;
}

std::string metrics_table(const Experiment& ex, const SimulationResult& r) {
  std::ostringstream os;
  os << printable(ex.name) << ": " << to_string(r.status) << " at t = " << r.end_time << " s";
  if (!r.reason.empty()) os << " (" << printable(r.reason) << ")";
  os << "\n";
  const char* headers[] = {"RMSE e", "RMSE de", "NMSE%",  "IAE",    "effort",
                           "TV(u)",  "HF%",     "max|u|", "t_conv", "guard"};
  os << std::left << std::setw(10) << "channel" << std::right;
  for (const char* h : headers) os << " " << std::setw(10) << h;
  os << "\n";
  const PlantShape& shape = ex.plant->shape();
  auto cell = [&](double v) { os << " " << std::setw(10) << std::setprecision(4) << v; };
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    const ChannelMetrics& m = r.channels[c];
    os << std::left << std::setw(10) << printable(shape.output_names[c]) << std::right;
    for (double v : {m.rmse_e, m.rmse_de, m.nmse_percent, m.iae, m.effort, m.total_variation,
                     100.0 * m.hf_power_share, m.max_abs_u}) {
      cell(v);
    }
    if (m.convergence_time)
      cell(*m.convergence_time);
    else
      os << " " << std::setw(10) << "-";
    os << " " << std::setw(10) << r.events[c].guard_hits << "\n";
  }
  const char* time_headers[] = {"overshoot%", "rise",   "settling", "ss error",
                                "sat%",       "ripple", "ripple pp"};
  os << std::left << std::setw(10) << "channel" << std::right;
  for (const char* h : time_headers) os << " " << std::setw(10) << h;
  os << "\n";
  auto optional_cell = [&](const std::optional<double>& v) {
    if (v)
      cell(*v);
    else
      os << " " << std::setw(10) << "-";
  };
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    const ChannelMetrics& m = r.channels[c];
    os << std::left << std::setw(10) << printable(shape.output_names[c]) << std::right;
    for (const std::optional<double>& v :
         {m.overshoot_percent, m.rise_time, m.settling_time, m.steady_state_error}) {
      optional_cell(v);
    }
    for (double v : {100.0 * m.saturation_share, m.ripple_rms, m.ripple_peak_to_peak}) cell(v);
    os << "\n";
  }
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    if (auto poly = ex.controller->laws[c]->design_polynomials()) {
      const PolynomialCheck man = check_polynomial(poly->manifold);
      const PolynomialCheck pap = check_polynomial(poly->paper);
      os << "design " << printable(shape.output_names[c])
         << ": sliding manifold (linearised S' = 0) " << (man.hurwitz ? "Hurwitz" : "NOT Hurwitz")
         << ", slowest pole " << std::setprecision(4) << man.slowest_real_part
         << " 1/s; paper's polynomial " << (pap.hurwitz ? "Hurwitz" : "NOT Hurwitz") << "\n";
    }
  }
  const auto names = ex.plant->event_names();
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (r.plant_events[k] > 0)
      os << "plant event " << names[k] << ": " << r.plant_events[k] << " samples\n";
  }
  for (std::size_t j = 0; j < r.saturated_samples.size(); ++j) {
    if (r.saturated_samples[j] > 0) {
      os << "input " << printable(shape.input_names[j]) << " saturated in "
         << r.saturated_samples[j] << " samples\n";
    }
  }
  return os.str();
}

}  // namespace syntune
