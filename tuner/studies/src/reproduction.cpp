#include "syntune/studies/reproduction.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <optional>
#include <set>
#include <sstream>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/experiment/run_report.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"

#include "report_format.hpp"
#include "reproduction_claims.hpp"

namespace syntune::studies {

using namespace syntune::optimisers;
using namespace syntune::tuner;

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using report_format::data_number;
using report_format::readable_number;
using reproduction_internal::CheckResult;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string metric_label(const std::string& m) {
  static const std::map<std::string, std::string> labels{
      {"rmse_e", "RMSE e"},
      {"rmse_de", "RMSE ė"},
      {"rmse_dde", "RMSE ë"},
      {"nmse_percent", "NMSE %"},
      {"iae", "IAE"},
      {"effort", "effort ∫u² dt"},
      {"total_variation", "TV(u)"},
      {"hf_power_share", "HF share of u (%)"},
      {"max_abs_u", "max |u|"},
      {"convergence_time", "convergence time [s]"}};
  const auto it = labels.find(m);
  return it == labels.end() ? m : it->second;
}

// ---------------------------------------------------------------------------------------
// One closed-loop run and what the report keeps of it.

struct Series {
  std::vector<double> t;
  // per channel
  std::vector<std::vector<double>> y, ref, u, mu;
  std::vector<bool> has_mu;
};

struct RunOutcome {
  bool ran = false;
  std::string error;  ///< the experiment could not be built (an InputError's message)
  RunStatus status = RunStatus::completed;
  double end_time = 0.0;
  std::string reason;
  std::vector<ChannelMetrics> channels;
  std::vector<double> rmse_dde;
  Series series;
  std::vector<std::string> outputs, inputs;
  std::vector<std::string> output_units, input_units;  ///< "" where the plant gives none
  /// The plant's events that were active, with their sample counts (Plant::event_names:
  /// the actuator's end stop, cavitation, pressure ceiling).
  std::vector<std::pair<std::string, long>> events;
  std::string family;  ///< controller_family(): picks the run's colour in every plot

  bool completed() const { return ran && error.empty() && status == RunStatus::completed; }
  /// Why the run cannot stand for its law: it did not run, was refused, diverged, its
  /// NMSE exceeds 100 % on a channel (an error larger than the reference's variation about
  /// its mean), or the plant hit its end stop. Empty for a usable run.
  std::string failure() const {
    if (!ran) return "not run";
    if (!error.empty()) return "refused";
    if (status != RunStatus::completed)
      return "diverged at t = " + readable_number(end_time) + " s";
    for (std::size_t j = 0; j < channels.size(); ++j)
      if (channels[j].nmse_percent > 100.0)
        return "NMSE " + readable_number(channels[j].nmse_percent) + " % on " +
               (j < outputs.size() ? outputs[j] : std::to_string(j + 1));
    for (const auto& [name, samples] : events)
      if (name == "end_stop") return "hit its end stop (" + std::to_string(samples) + " samples)";
    return {};
  }
};

// The saturation column of a runs table: per channel, the share of the samples at which
// the actuator clipped the input ("tau1 0, tau2 12.5"), in %.
std::string saturation_text(const RunOutcome& r) {
  std::string text;
  for (std::size_t j = 0; j < r.channels.size(); ++j)
    text += (j ? ", " : "") + (j < r.inputs.size() ? r.inputs[j] : std::to_string(j + 1)) + " " +
            readable_number(100.0 * r.channels[j].saturation_share);
  return text.empty() ? "—" : text;
}

// The events column of a runs table: "end_stop 412, cavitation 3", or "none".
std::string events_text(const RunOutcome& r) {
  std::string text;
  for (const auto& [name, samples] : r.events)
    text += (text.empty() ? "" : ", ") + name + " " + std::to_string(samples);
  return text.empty() ? "none" : text;
}

double metric_of(const RunOutcome& r, const std::string& m, std::size_t j) {
  if (!r.ran || !r.error.empty() || j >= r.channels.size()) return kNaN;
  const ChannelMetrics& c = r.channels[j];
  if (m == "rmse_e") return c.rmse_e;
  if (m == "rmse_de") return c.rmse_de;
  if (m == "rmse_dde") return j < r.rmse_dde.size() ? r.rmse_dde[j] : kNaN;
  if (m == "nmse_percent") return c.nmse_percent;
  if (m == "iae") return c.iae;
  if (m == "effort") return c.effort;
  if (m == "total_variation") return c.total_variation;
  if (m == "hf_power_share") return 100.0 * c.hf_power_share;
  if (m == "max_abs_u") return c.max_abs_u;
  if (m == "convergence_time") return c.convergence_time ? *c.convergence_time : kInf;
  return kNaN;
}

// The value a check compares: +inf for a run that did not complete (worse than any).
double checked_value(const RunOutcome& r, const std::string& m, std::size_t j) {
  if (!r.completed()) return kInf;
  return metric_of(r, m, j);
}

std::size_t column_or(const Trace& trace, const std::string& name, std::size_t fallback) {
  const auto& cols = trace.columns();
  for (std::size_t k = 0; k < cols.size(); ++k) {
    if (cols[k] == name) return k;
  }
  return fallback;
}

// The trace rows a plot keeps: every row inside a plot window, and elsewhere, per bucket
// of rows/max_points rows, its first row and the rows of the least and the largest value
// of every plotted column (a min/max envelope: at most 1 + 2·columns rows a bucket): a chattering
// input keeps its full swing instead of aliasing into a staircase, and a spike is never dropped.
constexpr std::size_t kHeadRows = 500;

std::vector<std::size_t> envelope_rows(const Trace& tr, std::size_t rows,
                                       const std::vector<std::pair<double, double>>& windows,
                                       std::size_t max_points,
                                       const std::vector<std::size_t>& columns) {
  // buckets enough that their kept rows (1 + 2 per column) come to about max_points
  const std::size_t buckets = std::max<std::size_t>(1, max_points / (1 + 2 * columns.size()));
  const std::size_t every = std::max<std::size_t>(1, (rows + buckets - 1) / buckets);
  std::set<std::size_t> keep;
  for (std::size_t b = 0; b < rows; b += every) {
    const std::size_t end = std::min(rows, b + every);
    keep.insert(b);
    for (const std::size_t c : columns) {
      std::size_t lo = b, hi = b;
      for (std::size_t i = b; i < end; ++i) {
        if (tr.at(i, c) < tr.at(lo, c)) lo = i;
        if (tr.at(i, c) > tr.at(hi, c)) hi = i;
      }
      keep.insert(lo);
      keep.insert(hi);
    }
    for (std::size_t i = b; i < end; ++i) {
      const double t = tr.at(i, 0);
      for (const auto& [t0, t1] : windows)
        if (t >= t0 && t <= t1) keep.insert(i);
    }
  }
  // the first kHeadRows rows in full: a run that diverges within them (Fig. 5's µ = 10 at
  // 12 ms) can be shown up to its divergence beside the others (early_divergence_zoom)
  for (std::size_t i = 0; i < std::min(rows, kHeadRows); ++i) keep.insert(i);
  if (rows > 0) keep.insert(rows - 1);
  return {keep.begin(), keep.end()};
}

// The colour family of a row's controller: its law, and for FINTSC its µ schedule, so each
// controller keeps one colour across the whole report.
std::string controller_family(const json& document) {
  const json c = document.value("controller", json::object());
  const std::string type = c.is_object() ? c.value("type", std::string()) : std::string();
  if (type != "fintsc") return type;
  const json mu = c.value("mu", json::object());
  const json first = mu.is_array() && !mu.empty() ? mu[0] : mu;
  const std::string schedule =
      first.is_object() ? first.value("type", std::string("manual")) : std::string("manual");
  return "fintsc-" + schedule;
}

RunOutcome run_one(const json& document, const std::string& source,
                   const std::vector<std::pair<double, double>>& windows, std::size_t max_points) {
  RunOutcome out;
  out.ran = true;
  out.family = controller_family(document);
  Experiment ex;
  try {
    ex = load_experiment(document, source);
  } catch (const InputError& e) {
    out.error = e.what();
    return out;
  }
  RunOptions options = ex.run_options;
  options.record_trace = true;
  options.trace_every = 1;
  options.stop_when = nullptr;
  const SimulationResult r = simulate(ex.closed_loop(), ex.scenario, options);
  out.status = r.status;
  out.end_time = r.end_time;
  out.reason = r.reason;
  out.channels = r.channels;
  const auto names = ex.plant->event_names();
  for (std::size_t k = 0; k < names.size() && k < r.plant_events.size(); ++k)
    if (r.plant_events[k] > 0) out.events.emplace_back(std::string(names[k]), r.plant_events[k]);
  const PlantShape& shape = ex.plant->shape();
  out.outputs = shape.output_names;
  out.inputs = shape.input_names;
  for (std::size_t j = 0; j < shape.output_names.size(); ++j) {
    out.output_units.push_back(shape.output_unit(j));
    out.input_units.push_back(shape.input_unit(j));
  }
  const Trace& tr = r.trace;
  const std::size_t rows = tr.row_count();
  const std::size_t none = std::numeric_limits<std::size_t>::max();
  const double Ts = ex.scenario.Ts;
  std::vector<std::size_t> plotted;  // each channel's error, input and µ columns
  for (std::size_t j = 0; j < shape.output_names.size(); ++j) {
    for (const std::string& name : {shape.output_names[j] + "_e", shape.output_names[j] + "_mu",
                                    j < shape.input_names.size() ? shape.input_names[j] : ""}) {
      const std::size_t c = column_or(tr, name, none);
      if (c != none) plotted.push_back(c);
    }
  }
  const std::vector<std::size_t> keep = envelope_rows(tr, rows, windows, max_points, plotted);
  out.series.t.reserve(keep.size());
  for (std::size_t i : keep) out.series.t.push_back(tr.at(i, 0));
  const std::size_t n = shape.output_names.size();
  out.series.y.resize(n);
  out.series.ref.resize(n);
  out.series.u.resize(n);
  out.series.mu.resize(n);
  out.series.has_mu.assign(n, false);
  out.rmse_dde.assign(n, kNaN);
  for (std::size_t j = 0; j < n; ++j) {
    const std::string& y = shape.output_names[j];
    const std::size_t ref = column_or(tr, y + "_ref", none), e = column_or(tr, y + "_e", none),
                      de = column_or(tr, y + "_de", none),
                      u = column_or(tr, j < shape.input_names.size() ? shape.input_names[j] : "",
                                    none),
                      mu = column_or(tr, y + "_mu", none);
    const auto value = [&](std::size_t row, std::size_t col) {
      return col == none ? kNaN : tr.at(row, col);
    };
    for (std::size_t i : keep) {
      out.series.ref[j].push_back(value(i, ref));
      out.series.y[j].push_back(value(i, ref) + value(i, e));
      out.series.u[j].push_back(value(i, u));
      out.series.mu[j].push_back(value(i, mu));
    }
    out.series.has_mu[j] = mu != none;
    // RMSE of ë: central differences of ė over the interior samples
    if (de != none && rows >= 3) {
      double s = 0.0;
      for (std::size_t i = 1; i + 1 < rows; ++i) {
        const double d = (tr.at(i + 1, de) - tr.at(i - 1, de)) / (2.0 * Ts);
        s += d * d;
      }
      out.rmse_dde[j] = std::sqrt(s / static_cast<double>(rows - 2));
    }
  }
  return out;
}

// ---------------------------------------------------------------------------------------
// Gnuplot

// A number in a gnuplot script: 10 significant digits.
std::string plot_number(double v) {
  return report_format::printf_number("%.10g", v);
}

// A robust y range of a panel: the 0.5 % and 99.5 % quantiles of its finite values,
// widened by 10 %, so that one diverged run does not flatten the others.
std::pair<double, double> robust_range(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }), v.end());
  if (v.empty()) return {-1.0, 1.0};
  std::sort(v.begin(), v.end());
  const auto q = [&](double p) {
    return v[static_cast<std::size_t>(p * static_cast<double>(v.size() - 1))];
  };
  double lo = q(0.005), hi = q(0.995);
  const double pad = std::max(0.1 * (hi - lo), 1e-6 * std::max(1.0, std::abs(hi)));
  return {lo - pad, hi + pad};
}

// data file columns: t, then per channel y, ref, u, mu (1-based in gnuplot: 1, 2 + 4j ...)
std::string series_csv(const Series& s) {
  std::ostringstream o;
  o << "t";
  for (std::size_t j = 0; j < s.y.size(); ++j)
    o << ",y" << j << ",ref" << j << ",u" << j << ",mu" << j;
  o << "\n";
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    o << data_number(s.t[i]);
    for (std::size_t j = 0; j < s.y.size(); ++j) {
      o << "," << data_number(s.y[j][i]) << "," << data_number(s.ref[j][i]) << ","
        << data_number(s.u[j][i]) << "," << data_number(s.mu[j][i]);
    }
    o << "\n";
  }
  return o.str();
}

struct PlotSeries {
  std::string label;
  std::string file;  ///< data file relative to the output folder (our own names only)
  const Series* series = nullptr;
  std::string family;  ///< controller_family() of the run
};

// One colour per controller family across the report (AFINTSC blue, NTSMC red, ...).
std::string family_colour(const std::string& family) {
  static const std::map<std::string, std::string> colours{{"fintsc-it2", "#1f77b4"},
                                                          {"fintsc-type1", "#ff7f0e"},
                                                          {"fintsc-manual", "#2ca02c"},
                                                          {"ntsmc", "#d62728"},
                                                          {"synergetic", "#8c564b"}};
  const auto it = colours.find(family);
  return it == colours.end() ? "#7f7f7f" : it->second;
}

// Shade k of a "#rrggbb" colour: 0 the colour itself, then alternately darker and lighter
// (gnuplot's png terminal draws no dashes, so rows of one law differ by shade).
std::string shade(const std::string& rgb, int k) {
  static const double kMix[] = {0.0, -0.4, 0.45, -0.65, 0.7};
  const double m = kMix[k % 5];
  std::string out = "#";
  for (int c = 0; c < 3; ++c) {
    const double v = std::stoi(rgb.substr(1 + 2 * c, 2), nullptr, 16);
    const double mixed = m < 0 ? v * (1.0 + m) : v + (255.0 - v) * m;
    char buf[3];
    std::snprintf(buf, sizeof buf, "%02x", static_cast<int>(std::lround(mixed)));
    out += buf;
  }
  return out;
}

// The line style of each drawn series: its family's colour, and within a family a shade
// per series (rows of one law at several ζ, γ or µ).
std::vector<std::string> line_styles(const std::vector<const PlotSeries*>& drawn) {
  std::map<std::string, int> seen;
  std::vector<std::string> styles;
  for (const PlotSeries* s : drawn) {
    const int k = seen[s->family]++;
    styles.push_back("lw " + std::string(k == 0 ? "1.5" : "1.2") + " lc rgb '" +
                     shade(family_colour(s->family), k) + "'");
  }
  return styles;
}

// One PNG: a panel per channel; `kind` picks the column. Returns false if nothing to draw.
bool plot_script(std::ostringstream& gp, const std::string& png, const std::string& title,
                 const std::string& kind, const std::vector<PlotSeries>& series,
                 const std::vector<std::string>& channel_names,
                 const std::optional<std::pair<double, double>>& window) {
  const std::size_t n = channel_names.size();
  const bool tracking = kind == "tracking";  // tracking beside its error, channel by channel
  gp << "set output " << gnuplot_string(png) << "\n"
     << "set multiplot layout " << n << "," << (tracking ? 2 : 1) << " title "
     << gnuplot_string(title) << " noenhanced\n";
  if (window) {
    gp << "set xrange [" << plot_number(window->first) << ":" << plot_number(window->second)
       << "]\n";
  } else {
    gp << "set autoscale x\n";
  }
  bool drew = false;
  for (std::size_t j = 0; j < n; ++j) {
    const int offset = kind == "tracking" ? 0 : kind == "control" ? 2 : 3;
    const std::string col = std::to_string(2 + 4 * j + offset);
    std::vector<double> values;
    std::vector<const PlotSeries*> drawn;
    for (const PlotSeries& s : series) {
      if (s.series->t.size() < 2 || j >= s.series->y.size()) continue;
      if (kind == "mu" && !s.series->has_mu[j]) continue;
      const std::vector<double>& v = kind == "tracking"  ? s.series->y[j]
                                     : kind == "control" ? s.series->u[j]
                                                         : s.series->mu[j];
      for (std::size_t i = 0; i < v.size(); ++i) {
        const double t = s.series->t[i];
        if (!window || (t >= window->first && t <= window->second)) values.push_back(v[i]);
      }
      if (kind == "tracking") {
        for (std::size_t i = 0; i < s.series->ref[j].size(); ++i) {
          const double t = s.series->t[i];
          if (!window || (t >= window->first && t <= window->second))
            values.push_back(s.series->ref[j][i]);
        }
      }
      drawn.push_back(&s);
    }
    const std::string what = kind == "tracking" ? "" : kind == "control" ? "" : "mu: ";
    gp << "set ylabel " << gnuplot_string(what + channel_names[j]) << " noenhanced\n";
    if (drawn.empty()) {  // a panel (and in tracking mode its error panel) saying so
      for (int k = 0; k < (tracking ? 2 : 1); ++k)
        gp << "set label 1 'no data' at graph 0.5, graph 0.5 center\nset yrange [-1:1]\n"
           << "plot 2 notitle\nunset label 1\n";
      continue;
    }
    drew = true;
    const auto [lo, hi] = robust_range(values);
    std::vector<double> finite;
    std::copy_if(values.begin(), values.end(), std::back_inserter(finite),
                 [](double v) { return std::isfinite(v); });
    const auto [lowest, highest] = std::minmax_element(finite.begin(), finite.end());
    if (!finite.empty() && (*lowest < lo || *highest > hi)) {  // a spike cut: say how far
      gp << "set label 2 "
         << gnuplot_string("full range " + readable_number(*lowest) + " to " +
                           readable_number(*highest))
         << " at graph 0.01, graph 0.95 left front\n";
    }
    gp << "set yrange [" << plot_number(lo) << ":" << plot_number(hi) << "]\nplot ";
    bool first = true;
    if (kind == "tracking") {
      // the reference from the run that lasted longest (a diverged run's trace stops early)
      const PlotSeries* longest = *std::max_element(
          drawn.begin(), drawn.end(), [](const PlotSeries* a, const PlotSeries* b) {
            return a->series->t.back() < b->series->t.back();
          });
      gp << gnuplot_string(longest->file) << " skip 1 using 1:" << (3 + 4 * j)
         << " with lines lw 2 dt 2 lc rgb 'black' title 'reference'";
      first = false;
    }
    // the first row (the law the section is about) drawn last, on top of the others; its
    // style is that of its place among the rows
    std::vector<std::string> styles = line_styles(drawn);
    std::reverse(drawn.begin(), drawn.end());
    std::reverse(styles.begin(), styles.end());
    for (std::size_t k = 0; k < drawn.size(); ++k) {
      gp << (first ? "" : ", ") << gnuplot_string(drawn[k]->file) << " skip 1 using 1:" << col
         << " with lines " << styles[k] << " title " << gnuplot_string(drawn[k]->label)
         << " noenhanced";
      first = false;
    }
    gp << "\nunset label 2\n";
    if (tracking) {  // the error e = y - ref, on its own robust range
      std::vector<double> errors;
      for (const PlotSeries* s : drawn)
        for (std::size_t i = 0; i < s->series->t.size(); ++i) {
          const double t = s->series->t[i];
          if (!window || (t >= window->first && t <= window->second))
            errors.push_back(s->series->y[j][i] - s->series->ref[j][i]);
        }
      const auto [elo, ehi] = robust_range(errors);
      gp << "set ylabel " << gnuplot_string("e = y - ref: " + channel_names[j]) << " noenhanced\n"
         << "set yrange [" << plot_number(elo) << ":" << plot_number(ehi) << "]\nplot ";
      for (std::size_t k = 0; k < drawn.size(); ++k) {
        gp << (k ? ", " : "") << gnuplot_string(drawn[k]->file) << " skip 1 using 1:($"
           << (2 + 4 * j) << "-$" << (3 + 4 * j) << ") with lines " << styles[k] << " title "
           << gnuplot_string(drawn[k]->label) << " noenhanced";
      }
      gp << "\n";
    }
  }
  gp << "unset multiplot\nset autoscale y\n";
  return drew;
}

// ---------------------------------------------------------------------------------------
// Checks

// "lower" means lower by more than 1 %: a difference in the fourth digit is no difference.
constexpr double kMargin = 0.01;

// A value in a check's evidence: +inf is a run that did not complete.
std::string fmt_check(double v) {
  if (std::isinf(v) && v > 0) return "inf (did not complete)";
  return readable_number(v);
}
std::string fmt_growth(double v) {
  return (v >= 0 ? "+" : "") + fmt_check(v);
}

std::string gains_phrase(bool tuned) {
  return tuned ? "syntune's tuned gains" : "the paper's gains";
}

// ---------------------------------------------------------------------------------------
// Stages of run_reproduction

// A fresh report: the run's settings and the description of what each section holds.
ReproductionReport new_report(const ReproductionOptions& options) {
  ReproductionReport report;
  report.smoke = options.smoke;
  report.retuned = options.retune;
  report.description =
      "Each section is one result of Mohammadi Asl et al. (AFINTSC): the paper's number, "
      "syntune's number with the paper's printed gains, and syntune's number with gains tuned by "
      "syntune (experiments/paper/gains/). The equations are those of the paper as corrected by "
      "the errata notes (shared/notes/paper-errata.md).";
  report.definitions = {
      "RMSE e, ė, ë: sqrt(mean of the square) of the tracking error e = y − y_ref, of its rate "
      "(from the trace) and of ë (central differences of ė), over the whole run",
      "NMSE %: 100 Σe² / Σ(y_ref − mean y_ref)² (MATLAB's goodnessOfFit); above 100 % the "
      "error exceeds the reference's own variation, and the run counts as failed",
      "IAE: ∫|e| dt; effort: ∫u² dt; max |u|: the largest |u|",
      "TV(u): Σ|u_k − u_(k−1)|; HF share of u: the share of u's power above the high-frequency "
      "cut-off, in %; both from chatter_from on (the file's choice)",
      "convergence time: when |e| enters its band for good (never: it does not)",
      "plant events: samples at which the plant hit a physical limit (the actuator's end "
      "stop, cavitation, pressure ceiling); input saturated: the share of samples at which "
      "the actuator clipped u",
      "syntune / paper: syntune's number with the paper's gains over the paper's printed "
      "number; within a factor 2 it counts as reproduced"};
  if (options.smoke) {
    report.smoke_note =
        "every run cut to the file's smoke horizon (default 1 s): the numbers are not the "
        "paper's experiment";
  }
  return report;
}

// The gains files the specs' rows name: canonical path -> the file to read (shipped).
std::map<fs::path, fs::path> gains_files_in_use(const std::vector<ReproductionSpec>& specs) {
  std::map<fs::path, fs::path> gains_in_use;
  for (const ReproductionSpec& s : specs) {
    for (const ReproductionRowSpec& r : s.rows) {
      if (r.gains) gains_in_use.emplace(fs::weakly_canonical(*r.gains), *r.gains);
    }
  }
  return gains_in_use;
}

// Re-tunes each gains file's tuning file into <out>/retune/NAME/ and points the map at the
// new gains file, with a note each; `retuned` receives the new gains documents (as the jobs
// returned them: nothing is read back). Returns false when a tuning was interrupted.
bool retune_gains(std::map<fs::path, fs::path>& gains_in_use, const ReproductionOptions& options,
                  const fs::path& out, std::vector<std::string>& notes,
                  std::map<fs::path, json>& retuned) {
  for (auto& [key, path] : gains_in_use) {
    const fs::path tuning = tuning_file_for(key);
    TuningSpec t = load_tuning_file(tuning);
    if (options.smoke)
      t.optimiser.portfolio.budget = std::min<std::int64_t>(t.optimiser.portfolio.budget, 8);
    if (options.threads > 0) t.optimiser.threads = options.threads;
    TuningJobOptions jo;
    std::string stem = tuning.stem().string();
    jo.out_dir = out / "retune" / stem;
    jo.stop = options.stop;
    jo.plots = false;
    jo.evaluator_for = options.evaluator_for;
    jo.min_threads = options.min_threads;
    if (options.progress) options.progress("retune " + tuning.filename().string());
    const TuningJobResult tr = run_tuning_job(t, jo);
    if (tr.outcome != TuningOutcome::completed) return false;
    path = jo.out_dir / "gains.json";
    retuned[key] = tr.gains;
    notes.push_back("re-tuned " + tuning.filename().string() + " (budget " +
                    std::to_string(t.optimiser.portfolio.budget) +
                    "): " + (fs::path("retune") / stem / "gains.json").string() +
                    "; copy it over " + key.filename().string() + " to ship it");
  }
  return true;
}

// The gains documents in use, by canonical path: the re-tuned ones as given, the shipped
// ones read; each validated.
std::map<fs::path, json> read_gains_documents(const std::map<fs::path, fs::path>& gains_in_use,
                                              const std::map<fs::path, json>& retuned) {
  std::map<fs::path, json> gains_docs;
  for (const auto& [key, path] : gains_in_use) {
    const auto fresh = retuned.find(key);
    json g = fresh != retuned.end() ? fresh->second : read_json_file(path);
    if (fresh == retuned.end()) record_input_file(path);
    validate_gains(g, path.filename().string());
    gains_docs[key] = std::move(g);
  }
  return gains_docs;
}

// One closed-loop run to make: a row of a spec with the paper's or the tuned gains.
struct RunJob {
  std::size_t spec, row;
  bool tuned;
  json document;
  std::string source;
  std::vector<std::pair<double, double>> windows;
};

// Every row with the paper's gains and, where given, the tuned gains: the experiment with
// the gains applied, then the row's patches, then (smoke) the short horizon.
std::vector<RunJob> make_jobs(const std::vector<ReproductionSpec>& specs,
                              const std::map<fs::path, json>& gains_docs, bool smoke) {
  std::vector<RunJob> jobs;
  for (std::size_t si = 0; si < specs.size(); ++si) {
    const ReproductionSpec& s = specs[si];
    std::vector<std::pair<double, double>> windows;
    for (const ReproductionPlotSpec& p : s.plots) {
      if (p.window) windows.push_back(*p.window);
    }
    for (std::size_t ri = 0; ri < s.rows.size(); ++ri) {
      const ReproductionRowSpec& r = s.rows[ri];
      for (int tuned = 0; tuned < 2; ++tuned) {
        if (tuned && !r.gains) continue;
        json doc = r.experiment_document;
        std::string src = s.source + " [" + r.label + "]";
        if (tuned) {
          const fs::path key = fs::weakly_canonical(*r.gains);
          doc = apply_gains(doc, r.experiment.filename().string(), gains_docs.at(key),
                            r.gains->filename().string());
          src += " with " + r.gains->filename().string();
        }
        for (const json& p : r.patches) doc.merge_patch(p);
        if (smoke) {
          doc.merge_patch(json{{"scenario", {{"horizon", s.smoke_horizon}}}});
          if (doc.contains("outputs") && doc["outputs"].contains("chatter_from")) {
            doc["outputs"]["chatter_from"] = 0.0;
          }
        }
        jobs.push_back({si, ri, tuned != 0, std::move(doc), src, windows});
      }
    }
  }
  return jobs;
}

// The outcomes of the runs, by (spec, row, tuned); a run not made is "not run".
class RunOutcomes {
 public:
  /// Runs the jobs side by side (options.threads), each skipped once a stop is requested.
  RunOutcomes(const std::vector<RunJob>& jobs, const ReproductionOptions& options)
      : outcomes_(jobs.size()) {
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t k) {
        if (options.stop && options.stop->load()) return;
        outcomes_[k] = run_one(jobs[k].document, jobs[k].source, jobs[k].windows, 3000);
      });
    });
    for (std::size_t k = 0; k < jobs.size(); ++k) {
      by_key_[{jobs[k].spec, jobs[k].row, jobs[k].tuned}] = &outcomes_[k];
    }
  }
  RunOutcomes(const RunOutcomes&) = delete;
  RunOutcomes& operator=(const RunOutcomes&) = delete;

  /// The outcome of row `ri` of spec `si`.
  const RunOutcome& at(std::size_t si, std::size_t ri, bool tuned) const {
    static const RunOutcome kNotRun;
    const auto it = by_key_.find({si, ri, tuned});
    return it == by_key_.end() ? kNotRun : *it->second;
  }

 private:
  std::vector<RunOutcome> outcomes_;
  std::map<std::tuple<std::size_t, std::size_t, bool>, const RunOutcome*> by_key_;
};

// The runs of one spec (one section), by row.
struct SectionRuns {
  const RunOutcomes& all;
  std::size_t spec;

  /// The outcome of row `ri` with the tuned or the paper's gains.
  const RunOutcome& of(std::size_t ri, bool tuned) const { return all.at(spec, ri, tuned); }
};

// The names (outputs or inputs) of the first run with the paper's gains that has any.
std::vector<std::string> first_names(const ReproductionSpec& s, const SectionRuns& runs,
                                     std::vector<std::string> RunOutcome::*names) {
  std::vector<std::string> found;
  for (std::size_t ri = 0; ri < s.rows.size() && found.empty(); ++ri) {
    found = runs.of(ri, false).*names;
  }
  return found;
}

// A metrics table cell: the metric's value, or what became of the run.
std::string metric_cell(const RunOutcome& r, const std::string& m, std::size_t j) {
  if (!r.ran) return "—";
  if (!r.error.empty()) return "input error";
  if (r.status == RunStatus::diverged)
    return "diverged at t = " + readable_number(r.end_time) + " s";
  if (r.status == RunStatus::stopped) return "interrupted";
  return readable_number(metric_of(r, m, j));
}

// A paper's number v_p is reproduced by syntune's v_s within ReproductionReport's factor:
// max(v_s/v_p, v_p/v_s) <= kReproducedFactor, both finite and of one sign.
constexpr double kReproducedFactor = 2.0;

// syntune's number over the paper's, when both are finite and nonzero.
std::optional<double> ratio_to_paper(double syntune, double paper) {
  if (!std::isfinite(syntune) || !std::isfinite(paper) || paper == 0.0) return std::nullopt;
  return syntune / paper;
}

bool reproduced(const std::optional<double>& ratio) {
  return ratio && *ratio > 0.0 && std::max(*ratio, 1.0 / *ratio) <= kReproducedFactor;
}

// The metrics table: per row, metric and channel the paper's number and syntune's, with
// the ratio of syntune's (paper's gains) to the paper's; the section's count of the
// paper's numbers and of those reproduced goes to `sec`.
ReproductionTable metrics_table(const ReproductionSpec& s, const SectionRuns& runs,
                                const std::vector<std::string>& channels,
                                ReproductionSection& sec) {
  ReproductionTable metrics{s.name + "_metrics",
                            s.paper_ref + ": the paper's number and syntune's",
                            {"row", "channel", "metric", "paper", "syntune, paper's gains",
                             "syntune / paper", "syntune, tuned gains"},
                            {}};
  for (std::size_t ri = 0; ri < s.rows.size(); ++ri) {
    const ReproductionRowSpec& row = s.rows[ri];
    for (const std::string& m : s.metrics) {
      for (std::size_t j = 0; j < channels.size(); ++j) {
        std::string paper = "—", ratio_cell = "—";
        if (row.paper.contains(m) && row.paper[m].contains(channels[j])) {
          const double p = row.paper[m][channels[j]].get<double>();
          paper = readable_number(p);
          const RunOutcome& r = runs.of(ri, false);
          const std::optional<double> ratio =
              r.completed() ? ratio_to_paper(metric_of(r, m, j), p) : std::nullopt;
          ratio_cell = ratio ? readable_number(*ratio) : "—";
          ++sec.paper_numbers;
          sec.reproduced_numbers += reproduced(ratio);
        }
        metrics.rows.push_back({row.label, channels[j], metric_label(m), paper,
                                metric_cell(runs.of(ri, false), m, j), ratio_cell,
                                row.gains ? metric_cell(runs.of(ri, true), m, j) : "—"});
      }
    }
  }
  return metrics;
}

// When each channel of a completed run enters its convergence band for good.
std::string convergence_summary(const RunOutcome& r) {
  std::string conv;
  for (std::size_t j = 0; j < r.channels.size(); ++j) {
    conv += (j ? ", " : "") + r.outputs[j] + " " +
            (r.channels[j].convergence_time
                 ? "at " + readable_number(*r.channels[j].convergence_time) + " s"
                 : std::string("never"));
  }
  return conv;
}

// The runs table (how every run ended), with a finding per run and a count of the
// diverged runs.
ReproductionTable runs_table(const ReproductionSpec& s, const SectionRuns& runs,
                             std::vector<std::string>& findings, int& diverged_runs) {
  ReproductionTable table{s.name + "_runs",
                          s.paper_ref + ": how every run ended",
                          {"row", "gains", "status", "end time [s]", "plant events [samples]",
                           "input saturated [% of samples]", "reason"},
                          {}};
  for (std::size_t ri = 0; ri < s.rows.size(); ++ri) {
    for (int tuned = 0; tuned < 2; ++tuned) {
      if (tuned && !s.rows[ri].gains) continue;
      const RunOutcome& r = runs.of(ri, tuned != 0);
      const std::string& label = s.rows[ri].label;
      const std::string gains = tuned ? "tuned" : "paper";
      if (!r.ran) {
        table.rows.push_back({label, gains, "not run", "—", "—", "—", "interrupted"});
        continue;
      }
      if (!r.error.empty()) {
        table.rows.push_back({label, gains, "input error", "—", "—", "—", r.error});
        findings.push_back(label + " (" + gains_phrase(tuned) +
                           "): the experiment is refused: " + r.error);
        continue;
      }
      table.rows.push_back({label, gains, to_string(r.status), readable_number(r.end_time),
                            events_text(r), saturation_text(r), r.reason});
      if (r.status == RunStatus::diverged) {
        ++diverged_runs;
        findings.push_back(label + " (" + gains_phrase(tuned) +
                           ") diverges at t = " + readable_number(r.end_time) + " s: " + r.reason);
      } else if (r.status == RunStatus::completed) {
        findings.push_back(
            label + " (" + gains_phrase(tuned) +
            ") completes; enters its convergence band for good: " + convergence_summary(r));
      }
    }
  }
  return table;
}

// What a check compares, in words: "RMSE e of A < B" and the like.
std::string check_label(const ReproductionCheckSpec& c, const ReproductionSpec& s) {
  const auto L = [&](std::size_t i) { return s.rows[i].label; };
  const std::string m = metric_label(c.metric);
  if (c.kind == "lower") return m + " of " + L(c.rows[0]) + " < " + L(c.than[0]);
  if (c.kind == "lowest") {
    std::string l = m + " of " + L(c.rows[0]) + " lowest among ";
    for (std::size_t i : c.than) l += (i == c.than.front() ? "" : ", ") + L(i);
    return l;
  }
  if (c.kind == "growth_lower") {
    return m + " grows less from " + L(c.rows[0]) + " to " + L(c.rows[1]) + " than from " +
           L(c.than[0]) + " to " + L(c.than[1]);
  }
  if (c.kind == "spread") {
    std::string l = m + " varies by more than x" + readable_number(c.ratio) + " over ";
    for (std::size_t i : c.rows) l += (i == c.rows.front() ? "" : ", ") + L(i);
    return l;
  }
  std::string l =
      c.kind == "completes" ? "completes without breaking down: " : "converges into its band: ";
  for (std::size_t i : c.rows) l += (i == c.rows.front() ? "" : ", ") + L(i);
  return l;
}

// A check that compares runs with each other (lower, lowest, growth_lower, spread), as
// against one that asks something of each run alone (converges, completes).
bool comparative(const ReproductionCheckSpec& c) {
  return c.kind != "converges" && c.kind != "completes";
}

// How a check came out. A check that compares with a run that did not complete is not
// decided: "lower than a run that diverged" or "a spread that counts a divergence" would
// hold vacuously.
enum class CheckOutcome { holds, fails, undecided };

// One channel of a comparative check: the claimed row's side fails it when its own run
// did not complete; the other side's failure leaves it undecided.
CheckOutcome compare_channel(const ReproductionCheckSpec& c,
                             const std::function<double(std::size_t)>& V, std::ostream& detail) {
  if (c.kind == "lower" || c.kind == "lowest") {
    const double a = V(c.rows[0]);
    double best_other = kInf;
    for (std::size_t i : c.than) best_other = std::min(best_other, V(i));
    detail << fmt_check(a) << " vs " << fmt_check(best_other);
    if (!std::isfinite(a)) return CheckOutcome::fails;
    if (!std::isfinite(best_other)) return CheckOutcome::undecided;
    return a < (1.0 - kMargin) * best_other ? CheckOutcome::holds : CheckOutcome::fails;
  }
  if (c.kind == "growth_lower") {
    const double ga = V(c.rows[1]) - V(c.rows[0]);
    const double gb = V(c.than[1]) - V(c.than[0]);
    detail << fmt_growth(ga) << " vs " << fmt_growth(gb);
    if (!std::isfinite(ga)) return CheckOutcome::fails;
    if (!std::isfinite(gb)) return CheckOutcome::undecided;
    // less by more than kMargin of the larger growth: 155 against 154.9 is no difference
    const double margin = kMargin * std::max(std::abs(ga), std::abs(gb));
    return ga < gb - margin ? CheckOutcome::holds : CheckOutcome::fails;
  }
  // spread: over the runs that completed; fewer than two of them decide nothing
  double lo = kInf, hi = 0.0;
  int completed = 0;
  for (std::size_t i : c.rows) {
    const double v = V(i);
    if (!std::isfinite(v)) continue;
    ++completed;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  const int incomplete = static_cast<int>(c.rows.size()) - completed;
  if (completed < 2) {
    detail << completed << " of " << c.rows.size() << " runs completed";
    return CheckOutcome::undecided;
  }
  detail << "from " << fmt_check(lo) << " to " << fmt_check(hi);
  if (incomplete > 0) detail << " (" << incomplete << " run(s) that did not complete left out)";
  return lo > 0 && hi >= c.ratio * lo ? CheckOutcome::holds : CheckOutcome::fails;
}

// Decides check c on every channel with the tuned or the paper's gains; the values it
// compared go to `detail`. Every channel must hold (for a spread: one channel must); a
// channel that fails decides before one that is undecided.
CheckOutcome check_outcome(const ReproductionCheckSpec& c, const ReproductionSpec& s,
                           const SectionRuns& runs, bool tuned,
                           const std::vector<std::string>& channels, std::ostringstream& detail) {
  if (c.kind == "completes") {  // of each run: it ended without diverging
    bool all = true, stopped = false;
    for (std::size_t i : c.rows) {
      const RunOutcome& r = runs.of(i, tuned);
      detail << (i == c.rows.front() ? "" : "; ") << s.rows[i].label << " "
             << (r.status == RunStatus::diverged
                     ? "diverged at t = " + readable_number(r.end_time) + " s (" + r.reason + ")"
                     : to_string(r.status));
      all = all && r.status == RunStatus::completed;
      stopped |= r.status == RunStatus::stopped;
    }
    if (all) return CheckOutcome::holds;
    return stopped ? CheckOutcome::undecided : CheckOutcome::fails;
  }
  const bool any_channel = c.kind == "spread";
  bool holds = !any_channel, undecided = false, fails = false;
  for (std::size_t j = 0; j < channels.size(); ++j) {
    detail << (j ? "; " : "") << channels[j] << " ";
    if (c.kind != "converges") {
      const CheckOutcome o = compare_channel(
          c, [&](std::size_t i) { return checked_value(runs.of(i, tuned), c.metric, j); }, detail);
      undecided |= o == CheckOutcome::undecided;
      fails |= o == CheckOutcome::fails;
      holds = any_channel ? holds || o == CheckOutcome::holds : holds && o == CheckOutcome::holds;
    } else {  // converges
      bool all = true;
      for (std::size_t i : c.rows) {
        const RunOutcome& r = runs.of(i, tuned);
        const double tc = checked_value(r, "convergence_time", j);
        detail << (i == c.rows.front() ? "" : ", ")
               << (r.completed() && !std::isfinite(tc) ? std::string("never") : fmt_check(tc));
        all = all && std::isfinite(tc);
      }
      holds = holds && all;
      fails |= !all;
    }
  }
  if (holds) return CheckOutcome::holds;
  if (any_channel ? undecided : (undecided && !fails)) return CheckOutcome::undecided;
  return CheckOutcome::fails;
}

// Every check of a spec with the gains it asks for: appended to `checks`, each also a
// finding of the section. A check whose runs are missing is "not available" (paper's gains)
// or left out (tuned gains).
void evaluate_checks(const ReproductionSpec& s, const SectionRuns& runs,
                     const std::vector<std::string>& channels, std::vector<CheckResult>& checks,
                     std::vector<std::string>& findings) {
  for (const ReproductionCheckSpec& c : s.checks) {
    for (int tuned = 0; tuned < 2; ++tuned) {
      if (tuned && c.gains == "paper") continue;
      if (!tuned && c.gains == "tuned") continue;
      std::vector<std::size_t> involved = c.rows;
      involved.insert(involved.end(), c.than.begin(), c.than.end());
      CheckResult cr;
      cr.claim = c.claim;
      cr.figure = s.paper_ref;
      cr.tuned = tuned != 0;
      cr.sweep = c.sweep;
      const std::string prefix = "[" + s.paper_ref + "] " +
                                 (c.sweep.empty() ? "" : "sweep over " + c.sweep + ": ") +
                                 check_label(c, s) + " (" + gains_phrase(tuned) + "): ";
      bool available = true;
      for (std::size_t i : involved)
        available = available && runs.of(i, tuned != 0).ran && runs.of(i, tuned != 0).error.empty();
      if (!available) {
        if (tuned) continue;  // no tuned gains for some row: nothing to say
        cr.evidence = prefix + "not available";
        checks.push_back(cr);
        findings.push_back("check " + cr.evidence);
        continue;
      }
      // every run it compares failed: whatever the numbers say, they say nothing of the laws
      // (a check of each run alone, such as "completes", is about exactly such failures)
      std::string failures;
      for (std::size_t i : involved) {
        if (!comparative(c)) break;
        const std::string why = runs.of(i, tuned != 0).failure();
        if (why.empty()) {
          failures.clear();
          break;
        }
        failures += (failures.empty() ? "" : "; ") + s.rows[i].label + " " + why;
      }
      if (!failures.empty()) {
        cr.verdict = -1;
        cr.evidence = prefix + "inconclusive: every run it compares failed (" + failures + ")";
        checks.push_back(cr);
        findings.push_back("check " + cr.evidence);
        continue;
      }
      std::ostringstream detail;
      const CheckOutcome outcome = check_outcome(c, s, runs, tuned != 0, channels, detail);
      cr.verdict = outcome == CheckOutcome::holds ? 1 : outcome == CheckOutcome::fails ? 0 : -1;
      cr.evidence = prefix + detail.str() + ": " +
                    (outcome == CheckOutcome::holds   ? "holds"
                     : outcome == CheckOutcome::fails ? "does not hold"
                                                      : "not decided (a run it compares with did "
                                                        "not complete)");
      checks.push_back(cr);
      findings.push_back("check " + cr.evidence);
    }
  }
}

// The data file of every run that was made, data/<name>_r<row>_{paper,tuned}.csv:
// (row, tuned) -> its path relative to `out`.
std::map<std::pair<std::size_t, bool>, std::string> write_series_files(const ReproductionSpec& s,
                                                                       const SectionRuns& runs,
                                                                       const fs::path& out) {
  std::map<std::pair<std::size_t, bool>, std::string> files;
  for (std::size_t ri = 0; ri < s.rows.size(); ++ri) {
    for (int tuned = 0; tuned < 2; ++tuned) {
      const RunOutcome& r = runs.of(ri, tuned != 0);
      if (!r.ran || !r.error.empty()) continue;
      const std::string f =
          "data/" + s.name + "_r" + std::to_string(ri) + (tuned ? "_tuned" : "_paper") + ".csv";
      write_file_atomically(out / f, series_csv(r.series));
      files[{ri, tuned != 0}] = f;
    }
  }
  return files;
}

// A run that diverges within the first 10 % of the longest run's time is invisible on
// the full time axis (Fig. 5: µ = 10 at 12 ms of 20 s): a tracking plot of every row over
// [0, 3 t_d] (t_d the latest such divergence, within the rows kept in full), or none.
std::optional<ReproductionPlotSpec> early_divergence_zoom(const ReproductionSpec& s,
                                                          const SectionRuns& runs) {
  double longest = 0.0, head = kInf;
  for (std::size_t ri = 0; ri < s.rows.size(); ++ri)
    for (const bool tuned : {false, true}) {
      const RunOutcome& r = runs.of(ri, tuned);
      if (!r.ran || !r.error.empty()) continue;
      longest = std::max(longest, r.end_time);
      if (r.series.t.size() > kHeadRows) head = std::min(head, r.series.t[kHeadRows - 1]);
    }
  double latest = 0.0;
  std::vector<std::string> diverged;
  for (std::size_t ri = 0; ri < s.rows.size(); ++ri)
    for (const bool tuned : {false, true}) {
      const RunOutcome& r = runs.of(ri, tuned);
      if (r.ran && r.status == RunStatus::diverged && r.end_time < 0.1 * longest) {
        latest = std::max(latest, r.end_time);
        if (std::find(diverged.begin(), diverged.end(), s.rows[ri].label) == diverged.end())
          diverged.push_back(s.rows[ri].label);
      }
    }
  if (diverged.empty() || !(latest > 0)) return std::nullopt;
  ReproductionPlotSpec zoom;
  zoom.kind = "tracking";
  for (std::size_t ri = 0; ri < s.rows.size(); ++ri) zoom.rows.push_back(ri);
  const double end = std::min(3.0 * latest, head);
  zoom.window = std::pair{0.0, end};
  zoom.title = "zoom on t = 0 to " + readable_number(end) +
               " s: " + report_format::join(diverged, ", ") + " diverge" +
               (diverged.size() == 1 ? "s" : "") + " early";
  return zoom;
}

// The spec's plots, with the paper's and (if any row has them) the tuned gains: the data
// files, one gnuplot script plot_<name>.gnuplot, and the PNGs listed in `plots`. A gnuplot
// failure becomes a note.
void plot_section(const ReproductionSpec& s, const SectionRuns& runs,
                  const std::vector<std::string>& channels, const fs::path& out,
                  std::vector<ReproductionPlot>& plots, std::vector<std::string>& notes) {
  const bool any_tuned =
      std::any_of(s.rows.begin(), s.rows.end(),
                  [](const ReproductionRowSpec& r) { return r.gains.has_value(); });
  const std::map<std::pair<std::size_t, bool>, std::string> files =
      write_series_files(s, runs, out);
  std::ostringstream gp;
  gp << "set datafile separator ','\n"
     << embedded_png_terminal(1200, channels.size() > 1 ? 800 : 500)
     << "set grid\nset key outside top center horizontal noenhanced\nset xlabel 't [s]'\n";
  bool any = false;
  const std::vector<std::string> input_names = first_names(s, runs, &RunOutcome::inputs);
  // axis labels: "theta1 [rad]", "tau1 [N·m]" where the plant gives units
  const auto labelled = [](std::vector<std::string> names, const std::vector<std::string>& units) {
    for (std::size_t j = 0; j < names.size() && j < units.size(); ++j)
      names[j] = report_format::with_unit(names[j], units[j]);
    return names;
  };
  const std::vector<std::string> output_labels =
      labelled(channels, first_names(s, runs, &RunOutcome::output_units));
  const std::vector<std::string> input_labels =
      labelled(input_names, first_names(s, runs, &RunOutcome::input_units));
  std::vector<ReproductionPlotSpec> specs = s.plots;
  if (const std::optional<ReproductionPlotSpec> zoom = early_divergence_zoom(s, runs))
    specs.push_back(*zoom);
  for (std::size_t pi = 0; pi < specs.size(); ++pi) {
    const ReproductionPlotSpec& p = specs[pi];
    for (int tuned = 0; tuned < 2; ++tuned) {
      if (tuned && !any_tuned) continue;
      std::vector<PlotSeries> series;
      for (std::size_t ri : p.rows) {
        const auto it = files.find({ri, tuned != 0});
        if (it == files.end()) continue;
        const RunOutcome& r = runs.of(ri, tuned != 0);
        const std::string label =
            r.status == RunStatus::diverged
                ? s.rows[ri].label + " (diverged at t = " + readable_number(r.end_time) + " s)"
                : s.rows[ri].label;
        series.push_back({label, it->second, &r.series, r.family});
      }
      if (series.empty() || channels.empty()) continue;
      const std::string png = "plots/" + s.name + "_" + std::to_string(pi + 1) + "_" + p.kind +
                              (tuned ? "_tuned" : "_paper") + ".png";
      const std::string title =
          p.title + (tuned ? " (syntune's tuned gains)" : " (the paper's gains)");
      plot_script(gp, png, title, p.kind, series,
                  p.kind == "control" && !input_names.empty() ? input_labels
                  : p.kind == "tracking"                      ? output_labels
                                                              : channels,
                  p.window);
      plots.push_back({title, png});
      any = true;
    }
  }
  gp << "set output\n";
  if (any) {
    try {
      run_gnuplot(out / ("plot_" + s.name + ".gnuplot"), gp.str());
    } catch (const std::exception& e) {
      notes.push_back(s.name + ": plots not rendered: " + e.what());
    }
  }
}

// One section of the report: the spec's text, its metrics and runs tables, its findings and
// checks (appended to `checks`) and, with options.plots, its plots.
ReproductionSection make_section(const ReproductionSpec& s, const SectionRuns& runs,
                                 const ReproductionOptions& options, const fs::path& out,
                                 std::vector<CheckResult>& checks, ReproductionResult& result) {
  ReproductionSection sec;
  sec.id = s.name;
  sec.title = s.title;
  sec.paper_ref = s.paper_ref;
  sec.description = s.description;
  sec.choices = s.choices;
  const std::vector<std::string> channels = first_names(s, runs, &RunOutcome::outputs);
  sec.tables.push_back(metrics_table(s, runs, channels, sec));
  sec.tables.push_back(runs_table(s, runs, sec.findings, result.diverged_runs));
  evaluate_checks(s, runs, channels, checks, sec.findings);
  if (options.plots) plot_section(s, runs, channels, out, sec.plots, result.report.notes);
  return sec;
}

}  // namespace

ReproductionResult run_reproduction(const std::vector<ReproductionSpec>& specs,
                                    const ReproductionOptions& options) {
  const auto t0 = Clock::now();
  const fs::path out = options.out_dir;
  refuse_file_as_folder(out);
  prepare_output_folder(out);
  const FolderLock lock(out);
  refuse_taken_output_names(out, {"report.html", "report.md", "claims.csv", "manifest.json",
                                  "retune/", "data/", "plots/", "*.csv", "*.png", "*.gnuplot"});
  ResultSet set(out, "manifest.json");  // the earlier set's files go; none of it stays
  ReproductionResult result;
  ReproductionReport& report = result.report;
  report = new_report(options);
  report.reproduced_factor = kReproducedFactor;

  // --- gains: shipped, or re-tuned into <out>/retune/NAME/
  std::map<fs::path, fs::path> gains_in_use = gains_files_in_use(specs);
  std::map<fs::path, json> retuned;
  if (options.retune && !retune_gains(gains_in_use, options, out, report.notes, retuned)) {
    result.interrupted = true;
    return result;
  }
  const std::map<fs::path, json> gains_docs = read_gains_documents(gains_in_use, retuned);

  // --- the runs: every row with the paper's gains and, where given, the tuned gains
  const RunOutcomes outcomes(make_jobs(specs, gains_docs, options.smoke), options);
  if (options.stop && options.stop->load()) result.interrupted = true;

  // --- sections
  std::vector<CheckResult> checks;
  fs::create_directories(out / "data");
  fs::create_directories(out / "plots");
  for (std::size_t si = 0; si < specs.size(); ++si) {
    report.sections.push_back(
        make_section(specs[si], SectionRuns{outcomes, si}, options, out, checks, result));
    if (options.progress) options.progress(specs[si].name);
  }

  // --- claims
  report.claims = reproduction_internal::decide_claims(checks, report.sections);
  report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  write_reproduction_report(report, out);
  set.adopt_new_files();  // reports, tables, plots and the re-tuning jobs under retune/
  set.finish(
      {{"syntune_results", 1}, {"command", "reproduce"}, {"interrupted", result.interrupted}});
  return result;
}

}  // namespace syntune::studies
