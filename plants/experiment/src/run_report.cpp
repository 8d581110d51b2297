#include "syntune/experiment/run_report.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "syntune/core/design_checks.hpp"
#include "syntune/core/line_envelope.hpp"
#include "syntune/io/gnuplot.hpp"

namespace syntune {

namespace {

nlohmann::json number_or_null(double v) {
  return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr);
}

nlohmann::json optional_json(const std::optional<double>& v) {
  return v ? number_or_null(*v) : nlohmann::json(nullptr);
}

// Text for the terminal: control characters (line breaks, escape sequences) become '?'.
std::string printable(const std::string& s) {
  std::string out = s;
  for (char& c : out) {
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  }
  return out;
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

std::string trace_to_csv(const Trace& trace) {
  std::string out = trace.csv_header();
  out.reserve(out.size() + trace.row_count() * trace.column_count() * 12 + 256);
  char buf[32];
  for (std::size_t r = 0; r < trace.row_count(); ++r) {
    for (std::size_t c = 0; c < trace.column_count(); ++c) {
      if (c) out += ',';
      // the shortest text that reads back to the same double
      const char* end = std::to_chars(buf, buf + sizeof buf, trace.at(r, c)).ptr;
      out.append(buf, static_cast<std::size_t>(end - buf));
    }
    out += '\n';
  }
  return out;
}

Trace read_trace_csv(const std::filesystem::path& path) {
  const std::vector<std::vector<std::string>> records = read_csv_records(path);
  if (records.empty()) throw std::runtime_error(path.string() + ": empty file");
  Trace trace(records.front());
  std::vector<double> row(records.front().size());
  for (std::size_t r = 1; r < records.size(); ++r) {
    const auto bad = [&](const std::string& why) {
      return std::runtime_error(path.string() + ": record " + std::to_string(r + 1) + ": " + why);
    };
    if (records[r].size() != row.size())
      throw bad(std::to_string(records[r].size()) + " fields, the header has " +
                std::to_string(row.size()));
    for (std::size_t c = 0; c < row.size(); ++c) {
      const std::string& field = records[r][c];
      const char* end = field.data() + field.size();
      const auto [ptr, ec] = std::from_chars(field.data(), end, row[c]);
      if (ec != std::errc() || ptr != end || field.empty())
        throw bad("field " + std::to_string(c + 1) + " '" + printable(field) + "' is not a number");
    }
    trace.append_row(row);
  }
  if (trace.row_count() == 0) throw std::runtime_error(path.string() + ": no data row to plot");
  return trace;
}

void write_curve_block(std::ostream& script, const std::string& name, const Trace& trace,
                       std::span<const double> values) {
  if (values.size() != trace.row_count())
    throw std::invalid_argument("write_curve_block: " + std::to_string(values.size()) +
                                " values for a trace of " + std::to_string(trace.row_count()) +
                                " rows");
  script << name << " << EOD\n";
  char buf[64];
  for (const std::size_t r : line_envelope(values, kTracePlotBuckets)) {
    char* p = std::to_chars(buf, buf + 31, trace.at(r, 0)).ptr;
    *p++ = ',';
    p = std::to_chars(p, buf + 63, values[r]).ptr;
    *p++ = '\n';
    script.write(buf, p - buf);
  }
  script << "EOD\n";
}

namespace {

// plot_run of `trace`; `source` names it in errors.
std::vector<std::filesystem::path> plot_trace(const Experiment& ex, const Trace& trace,
                                              const std::filesystem::path& out_dir,
                                              const std::filesystem::path& source) {
  namespace fs = std::filesystem;
  const fs::path folder = out_dir.empty() ? fs::path(".") : out_dir;
  if (trace.row_count() == 0) throw std::runtime_error(source.string() + ": no data row to plot");
  const PlantShape& shape = ex.plant->shape();
  const CsvHeader header = csv_header_of(trace.columns());
  const std::string title = ex.name + " (" + ex.controller->name + ")";

  std::ostringstream gp;
  gp << trace_plot_preamble();
  // each curve an inline data block on its line envelope (write_curve_block)
  int blocks = 0;
  const auto curve = [&](const std::vector<double>& values) {
    const std::string name = "$curve" + std::to_string(++blocks);
    write_curve_block(gp, name, trace, values);
    return name + " using 1:2 ";
  };
  const auto column = [&](std::size_t c) {
    std::vector<double> v(trace.row_count());
    for (std::size_t r = 0; r < v.size(); ++r) v[r] = trace.at(r, c);
    return v;
  };
  const std::vector<std::string> png_names =
      plot_file_names("tracking_", shape.output_names, ".png");
  const std::vector<ChannelColumns> columns = trace_channel_columns(shape, header, source);
  for (std::size_t j = 0; j < shape.output_names.size(); ++j) {
    const std::string& y = shape.output_names[j];
    const std::size_t ref = columns[j].ref, e = columns[j].e;
    // y itself: its state column, or the measured output ref + e when no state bears its name
    std::vector<double> y_values(trace.row_count());
    for (std::size_t r = 0; r < y_values.size(); ++r)
      y_values[r] = trace.at(r, ref) + trace.at(r, e);
    for (std::size_t k = 0; k < shape.state_names.size(); ++k) {
      if (shape.state_names[k] == y && header.fields[k + 1] == y) y_values = column(k + 1);
    }
    const std::string reference = curve(column(ref)), output = curve(y_values);
    gp << "set output " << gnuplot_string(png_names[j]) << "\n"
       << "set multiplot layout 2,1 title " << gnuplot_string(title) << " noenhanced\n"
       << "set ylabel " << gnuplot_string(y) << " noenhanced\n"
       << "plot " << reference << "with lines lw 2 dt 2 title 'reference', " << output
       << "with lines lw 1.5 title " << gnuplot_string(y) << " noenhanced\n";
    const std::string error = curve(column(e));
    gp << "set ylabel " << gnuplot_string("error " + y) << " noenhanced\n"
       << "plot " << error << "with lines title " << gnuplot_string("e = " + y + " - ref")
       << " noenhanced\n"
       << "unset multiplot\n";
  }
  gp << "set output 'control.png'\n"
     << "set multiplot layout " << shape.input_names.size() << ",1 title "
     << gnuplot_string(title + ": control signals") << " noenhanced\n";
  for (std::size_t j = 0; j < shape.input_names.size(); ++j) {
    const std::string& u = shape.input_names[j];
    const std::string input = curve(column(columns[j].input));
    gp << "set ylabel " << gnuplot_string(u) << " noenhanced\n"
       << "plot " << input << "with lines title " << gnuplot_string(u) << " noenhanced\n";
  }
  gp << "unset multiplot\nset output\n";

  run_gnuplot(folder / "plot.gnuplot", gp.str());
  std::vector<fs::path> pngs;
  for (const std::string& name : png_names) pngs.push_back(out_dir / name);
  pngs.push_back(out_dir / "control.png");
  return pngs;
}

}  // namespace

std::vector<std::filesystem::path> plot_run(const Experiment& ex, const Trace& trace,
                                            const std::filesystem::path& out_dir) {
  return plot_trace(ex, trace, out_dir,
                    (out_dir.empty() ? std::filesystem::path(".") : out_dir) / "trace.csv");
}

std::vector<std::filesystem::path> plot_run(const Experiment& ex,
                                            const std::filesystem::path& trace_csv,
                                            const std::filesystem::path& out_dir) {
  return plot_trace(ex, read_trace_csv(trace_csv), out_dir, trace_csv);
}

std::vector<ChannelColumns> trace_channel_columns(const PlantShape& shape, const CsvHeader& header,
                                                  const std::filesystem::path& file) {
  const auto column = [&](const std::string& name, std::size_t from) {
    for (std::size_t k = from; k < header.fields.size(); ++k) {
      if (header.fields[k] == name) return k;
    }
    throw std::runtime_error(file.string() + ": no column '" + printable(name) + "'");
  };
  std::vector<ChannelColumns> out;
  std::size_t next = 1 + shape.state_names.size();  // the channel blocks follow the states
  for (std::size_t j = 0; j < shape.output_names.size(); ++j) {
    ChannelColumns c;
    c.ref = column(shape.output_names[j] + "_ref", next);
    c.e = column(shape.output_names[j] + "_e", c.ref + 1);
    c.input = column(shape.input_names[j], c.e + 1);
    next = c.input + 1;
    out.push_back(c);
  }
  return out;
}

std::string trace_plot_preamble() {
  return "set datafile separator ','\n"
         "set terminal pngcairo size 1000,700 noenhanced font 'Sans,10'\n"
         "set grid\nset key outside top center horizontal noenhanced\nset xlabel 't [s]'\n";
}

}  // namespace syntune
