#include "syntune/studies/reproduction.hpp"

#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/experiment/run_report.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::tuner {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names{
      "rmse_e", "rmse_de",         "rmse_dde",       "nmse_percent", "iae",
      "effort", "total_variation", "hf_power_share", "max_abs_u",    "convergence_time"};
  return names;
}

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

void only_keys(const json& obj, const std::vector<std::string>& allowed, const std::string& where) {
  if (!obj.is_object()) throw InputError(where + ": must be an object");
  for (const auto& [key, value] : obj.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(where + "." + key + ": unknown key (allowed: " + list + ")");
    }
  }
}

std::string string_at(const json& obj, const std::string& key, const std::string& where,
                      const std::string& fallback, bool required = false) {
  if (!obj.contains(key)) {
    if (required) throw InputError(where + "." + key + ": required");
    return fallback;
  }
  if (!obj[key].is_string()) throw InputError(where + "." + key + ": must be a string");
  return obj[key].get<std::string>();
}

std::vector<std::string> strings_at(const json& obj, const std::string& key,
                                    const std::string& where) {
  std::vector<std::string> out;
  if (!obj.contains(key)) return out;
  const json& a = obj[key];
  if (!a.is_array()) throw InputError(where + "." + key + ": must be an array of strings");
  for (const json& s : a) {
    if (!s.is_string()) throw InputError(where + "." + key + ": must be an array of strings");
    out.push_back(s.get<std::string>());
  }
  return out;
}

bool safe_name(const std::string& s) {
  return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

std::string fmt(double v) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "not reached" : "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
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

  bool completed() const { return ran && error.empty() && status == RunStatus::completed; }
};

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

RunOutcome run_one(const json& document, const std::string& source,
                   const std::vector<std::pair<double, double>>& windows, std::size_t max_points) {
  RunOutcome out;
  out.ran = true;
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
  const PlantShape& shape = ex.plant->shape();
  out.outputs = shape.output_names;
  out.inputs = shape.input_names;
  const Trace& tr = r.trace;
  const std::size_t rows = tr.row_count();
  const std::size_t none = std::numeric_limits<std::size_t>::max();
  const double Ts = ex.scenario.Ts;
  const std::size_t every = std::max<std::size_t>(1, rows / std::max<std::size_t>(1, max_points));
  std::vector<std::size_t> keep;
  for (std::size_t i = 0; i < rows; ++i) {
    bool k = i % every == 0 || i + 1 == rows;
    const double t = tr.at(i, 0);
    for (const auto& [t0, t1] : windows) k = k || (t >= t0 && t <= t1);
    if (k) keep.push_back(i);
  }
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

std::string number(double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", v);
  return buf;
}

std::string csv_value(double v) {
  if (!std::isfinite(v)) return "NaN";
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g", v);
  return buf;
}

// data file columns: t, then per channel y, ref, u, mu (1-based in gnuplot: 1, 2 + 4j ...)
std::string series_csv(const Series& s) {
  std::ostringstream o;
  o << "t";
  for (std::size_t j = 0; j < s.y.size(); ++j)
    o << ",y" << j << ",ref" << j << ",u" << j << ",mu" << j;
  o << "\n";
  for (std::size_t i = 0; i < s.t.size(); ++i) {
    o << csv_value(s.t[i]);
    for (std::size_t j = 0; j < s.y.size(); ++j) {
      o << "," << csv_value(s.y[j][i]) << "," << csv_value(s.ref[j][i]) << ","
        << csv_value(s.u[j][i]) << "," << csv_value(s.mu[j][i]);
    }
    o << "\n";
  }
  return o.str();
}

struct PlotSeries {
  std::string label;
  std::string file;  ///< data file relative to the output folder (our own names only)
  const Series* series = nullptr;
};

// One PNG: a panel per channel; `kind` picks the column. Returns false if nothing to draw.
bool plot_script(std::ostringstream& gp, const std::string& png, const std::string& title,
                 const std::string& kind, const std::vector<PlotSeries>& series,
                 const std::vector<std::string>& channel_names,
                 const std::optional<std::pair<double, double>>& window) {
  const std::size_t n = channel_names.size();
  gp << "set output " << gnuplot_string(png) << "\n"
     << "set multiplot layout " << n << ",1 title " << gnuplot_string(title) << " noenhanced\n";
  if (window) {
    gp << "set xrange [" << number(window->first) << ":" << number(window->second) << "]\n";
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
        for (double r : s.series->ref[j]) values.push_back(r);
      }
      drawn.push_back(&s);
    }
    const std::string what = kind == "tracking" ? "" : kind == "control" ? "" : "mu: ";
    gp << "set ylabel " << gnuplot_string(what + channel_names[j]) << " noenhanced\n";
    if (drawn.empty()) {
      gp << "set label 1 'no data' at graph 0.5, graph 0.5 center\nset yrange [-1:1]\n"
         << "plot 2 notitle\nunset label 1\n";
      continue;
    }
    drew = true;
    const auto [lo, hi] = robust_range(values);
    gp << "set yrange [" << number(lo) << ":" << number(hi) << "]\nplot ";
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
    for (const PlotSeries* s : drawn) {
      gp << (first ? "" : ", ") << gnuplot_string(s->file) << " skip 1 using 1:" << col
         << " with lines lw 1.2 title " << gnuplot_string(s->label) << " noenhanced";
      first = false;
    }
    gp << "\n";
  }
  gp << "unset multiplot\nset autoscale y\n";
  return drew;
}

// ---------------------------------------------------------------------------------------
// Checks and claims

struct CheckResult {
  std::string claim, evidence, figure;
  int verdict = -1;  ///< 1 holds, 0 does not hold, -1 undecided
  bool tuned = false;
};

// "lower" means lower by more than 1 %: a difference in the fourth digit is no difference.
constexpr double kMargin = 0.01;

// A value in a check's evidence: +inf is a run that did not complete.
std::string fmt_check(double v) {
  if (std::isinf(v) && v > 0) return "inf (did not complete)";
  return fmt(v);
}
std::string fmt_growth(double v) {
  return (v >= 0 ? "+" : "") + fmt_check(v);
}

std::string gains_phrase(bool tuned) {
  return tuned ? "syntune's tuned gains" : "the paper's gains";
}

}  // namespace

const std::vector<ClaimText>& claim_texts() {
  static const std::vector<ClaimText> claims{
      {"smoother", "AFINTSC gives a smoother (chattering-free) control signal than NTSMC"},
      {"robust", "AFINTSC is more robust than NTSMC as the disturbance size ζ grows"},
      {"it2_better",
       "An interval type-2 fuzzy µ tracks better than a type-1 µ under noise on the "
       "fuzzy inputs"},
      {"mu_matters", "The value of µ matters: a mistuned µ degrades the response"},
      {"finite_time", "The tracking error converges in finite time"}};
  return claims;
}

fs::path tuning_file_for(const fs::path& gains_file) {
  std::string stem = gains_file.filename().string();
  const std::string suffix = ".gains.json";
  if (stem.size() > suffix.size() &&
      stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0) {
    stem = stem.substr(0, stem.size() - suffix.size());
  } else {
    stem = gains_file.stem().string();
  }
  return gains_file.parent_path() / ("tune_" + stem + ".json");
}

std::vector<fs::path> reproduction_files(const fs::path& folder) {
  std::vector<fs::path> files;
  if (!fs::is_directory(folder)) return files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
    try {
      const json doc = read_json_file(entry.path());
      if (doc.is_object() && doc.contains("syntune_reproduce")) files.push_back(entry.path());
    } catch (const InputError&) {
      files.push_back(entry.path());  // load_reproduction_file reports it
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

ReproductionSpec load_reproduction(const json& doc, const std::string& source,
                                   const fs::path& dir) {
  only_keys(doc,
            {"syntune_reproduce", "name", "title", "paper", "description", "choices", "patch",
             "rows", "metrics", "plots", "checks", "smoke"},
            source);
  if (!doc.contains("syntune_reproduce") || doc["syntune_reproduce"] != kReproduceFormat) {
    throw InputError(source + ": syntune_reproduce: must be 1 (the format version)");
  }
  ReproductionSpec spec;
  spec.source = source;
  spec.name = string_at(doc, "name", source, fs::path(source).stem().string());
  if (!safe_name(spec.name)) {
    throw InputError(source + ": name '" + excerpt(spec.name) +
                     "': 1 to 64 characters from [A-Za-z0-9_-] (it names files)");
  }
  spec.title = string_at(doc, "title", source, spec.name);
  spec.paper_ref = string_at(doc, "paper", source, "", true);
  spec.description = string_at(doc, "description", source, "");
  spec.choices = strings_at(doc, "choices", source);
  json file_patch = doc.value("patch", json::object());
  if (!file_patch.is_object()) throw InputError(source + ".patch: must be an object");

  if (!doc.contains("rows") || !doc["rows"].is_array() || doc["rows"].empty()) {
    throw InputError(source + ".rows: required, a non-empty array");
  }
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < doc["rows"].size(); ++i) {
    const json& r = doc["rows"][i];
    const std::string at = source + ".rows[" + std::to_string(i) + "]";
    only_keys(r, {"label", "experiment", "patch", "gains", "paper"}, at);
    ReproductionRowSpec row;
    row.label = string_at(r, "label", at, "", true);
    if (row.label.empty() || !index.emplace(row.label, i).second) {
      throw InputError(at + ".label: '" + excerpt(row.label) + "' is empty or used twice");
    }
    row.experiment = dir / string_at(r, "experiment", at, "", true);
    try {
      row.experiment_document = read_json_file(row.experiment);
    } catch (const InputError& e) {
      throw InputError(at + ".experiment: " + e.what());
    }
    if (!file_patch.empty()) row.patches.push_back(file_patch);
    if (r.contains("patch")) {
      const json& p = r["patch"];
      if (p.is_object()) {
        row.patches.push_back(p);
      } else if (p.is_array()) {
        for (const json& q : p) {
          if (!q.is_object()) throw InputError(at + ".patch: an array of objects (merge patches)");
          row.patches.push_back(q);
        }
      } else {
        throw InputError(at + ".patch: a merge patch (object) or an array of them");
      }
    }
    if (r.contains("gains")) {
      row.gains = dir / string_at(r, "gains", at, "");
      if (!fs::is_regular_file(*row.gains)) {
        throw InputError(at + ".gains: " + row.gains->string() +
                         ": no such file (made by syntune tune " +
                         tuning_file_for(*row.gains).string() + ")");
      }
    }
    if (r.contains("paper")) {
      const json& p = r["paper"];
      if (!p.is_object()) throw InputError(at + ".paper: an object {metric: {channel: value}}");
      for (const auto& [metric, by_channel] : p.items()) {
        if (std::find(metric_names().begin(), metric_names().end(), metric) ==
            metric_names().end()) {
          throw InputError(at + ".paper." + metric + ": unknown metric");
        }
        if (!by_channel.is_object())
          throw InputError(at + ".paper." + metric + ": {channel: value}");
        for (const auto& [ch, v] : by_channel.items()) {
          if (!v.is_number()) throw InputError(at + ".paper." + metric + "." + ch + ": a number");
        }
      }
      row.paper = p;
    }
    spec.rows.push_back(std::move(row));
  }
  const auto row_index = [&](const json& label, const std::string& at) {
    if (!label.is_string() || !index.count(label.get<std::string>())) {
      throw InputError(at + ": '" + (label.is_string() ? excerpt(label.get<std::string>()) : "?") +
                       "' is not a row label");
    }
    return index.at(label.get<std::string>());
  };
  const auto row_list = [&](const json& obj, const std::string& key, const std::string& at) {
    std::vector<std::size_t> out;
    if (!obj.contains(key)) return out;
    if (!obj[key].is_array()) throw InputError(at + "." + key + ": an array of row labels");
    for (const json& l : obj[key]) out.push_back(row_index(l, at + "." + key));
    return out;
  };

  spec.metrics = strings_at(doc, "metrics", source);
  if (spec.metrics.empty()) spec.metrics = {"rmse_e"};
  for (const std::string& m : spec.metrics) {
    if (std::find(metric_names().begin(), metric_names().end(), m) == metric_names().end()) {
      throw InputError(source + ".metrics: unknown metric '" + excerpt(m) + "'");
    }
  }
  if (doc.contains("plots")) {
    if (!doc["plots"].is_array()) throw InputError(source + ".plots: an array");
    for (std::size_t i = 0; i < doc["plots"].size(); ++i) {
      const json& p = doc["plots"][i];
      const std::string at = source + ".plots[" + std::to_string(i) + "]";
      only_keys(p, {"kind", "rows", "window", "title"}, at);
      ReproductionPlotSpec plot;
      plot.kind = string_at(p, "kind", at, "", true);
      if (plot.kind != "tracking" && plot.kind != "control" && plot.kind != "mu") {
        throw InputError(at + ".kind: tracking, control or mu");
      }
      plot.rows = row_list(p, "rows", at);
      if (plot.rows.empty()) {
        for (std::size_t k = 0; k < spec.rows.size(); ++k) plot.rows.push_back(k);
      }
      if (p.contains("window")) {
        const json& w = p["window"];
        if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number() ||
            !(w[0].get<double>() >= 0) || !(w[0].get<double>() < w[1].get<double>())) {
          throw InputError(at + ".window: [t0, t1] with 0 <= t0 < t1");
        }
        plot.window = std::make_pair(w[0].get<double>(), w[1].get<double>());
      }
      plot.title = string_at(p, "title", at, plot.kind);
      spec.plots.push_back(std::move(plot));
    }
  }
  if (doc.contains("checks")) {
    if (!doc["checks"].is_array()) throw InputError(source + ".checks: an array");
    for (std::size_t i = 0; i < doc["checks"].size(); ++i) {
      const json& c = doc["checks"][i];
      const std::string at = source + ".checks[" + std::to_string(i) + "]";
      only_keys(c, {"claim", "kind", "metric", "row", "than", "rows", "among", "ratio", "gains"},
                at);
      ReproductionCheckSpec check;
      check.claim = string_at(c, "claim", at, "", true);
      const auto& claims = claim_texts();
      if (std::none_of(claims.begin(), claims.end(),
                       [&](const ClaimText& t) { return t.id == check.claim; })) {
        throw InputError(at +
                         ".claim: one of smoother, robust, it2_better, mu_matters, finite_time");
      }
      check.kind = string_at(c, "kind", at, "", true);
      check.metric = string_at(c, "metric", at, "rmse_e");
      if (std::find(metric_names().begin(), metric_names().end(), check.metric) ==
          metric_names().end()) {
        throw InputError(at + ".metric: unknown metric '" + excerpt(check.metric) + "'");
      }
      check.gains = string_at(c, "gains", at, "both");
      if (check.gains != "paper" && check.gains != "tuned" && check.gains != "both") {
        throw InputError(at + ".gains: paper, tuned or both");
      }
      if (c.contains("ratio")) {
        if (!c["ratio"].is_number() || !(c["ratio"].get<double>() > 1.0)) {
          throw InputError(at + ".ratio: a number > 1");
        }
        check.ratio = c["ratio"].get<double>();
      }
      if (check.kind == "lower") {
        check.rows = {row_index(c.value("row", json()), at + ".row")};
        check.than = {row_index(c.value("than", json()), at + ".than")};
      } else if (check.kind == "lowest") {
        check.rows = {row_index(c.value("row", json()), at + ".row")};
        check.than = row_list(c, "among", at);
        if (check.than.empty()) throw InputError(at + ".among: required, row labels");
      } else if (check.kind == "growth_lower") {
        check.rows = row_list(c, "rows", at);
        check.than = row_list(c, "than", at);
        if (check.rows.size() != 2 || check.than.size() != 2) {
          throw InputError(at + ": rows and than: [first, last] each");
        }
      } else if (check.kind == "spread") {
        check.rows = row_list(c, "among", at);
        if (check.rows.size() < 2) throw InputError(at + ".among: two or more row labels");
      } else if (check.kind == "converges") {
        check.rows = row_list(c, "rows", at);
        if (check.rows.empty()) throw InputError(at + ".rows: required, row labels");
      } else {
        throw InputError(at + ".kind: lower, lowest, growth_lower, spread or converges");
      }
      spec.checks.push_back(std::move(check));
    }
  }
  if (doc.contains("smoke")) {
    only_keys(doc["smoke"], {"horizon"}, source + ".smoke");
    const json h = doc["smoke"].value("horizon", json(1.0));
    if (!h.is_number() || !(h.get<double>() > 0)) throw InputError(source + ".smoke.horizon: > 0");
    spec.smoke_horizon = h.get<double>();
  }
  return spec;
}

ReproductionSpec load_reproduction_file(const fs::path& path) {
  const json doc = read_json_file(path);
  return load_reproduction(doc, path.filename().string(), path.parent_path());
}

ReproductionResult run_reproduction(const std::vector<ReproductionSpec>& specs,
                                    const ReproductionOptions& options) {
  const auto t0 = Clock::now();
  const fs::path out = options.out_dir;
  prepare_output_folder(out);
  const FolderLock lock(out);
  ReproductionResult result;
  ReproductionReport& report = result.report;
  report.smoke = options.smoke;
  report.retuned = options.retune;
  report.description =
      "Each section is one result of Mohammadi Asl et al. (AFINTSC): the paper's number, "
      "syntune's number with the paper's printed gains, and syntune's number with gains tuned by "
      "syntune (experiments/paper/gains/). The equations are those of the paper as corrected by "
      "the errata notes (shared/notes/paper-errata.md).";
  if (options.smoke) {
    report.smoke_note =
        "every run cut to the file's smoke horizon (default 1 s): the numbers are not the "
        "paper's experiment";
  }

  // --- gains: shipped, or re-tuned into <out>/retune/NAME/
  std::map<fs::path, fs::path> gains_in_use;
  for (const ReproductionSpec& s : specs) {
    for (const ReproductionRowSpec& r : s.rows) {
      if (r.gains) gains_in_use.emplace(fs::weakly_canonical(*r.gains), *r.gains);
    }
  }
  if (options.retune) {
    for (auto& [key, path] : gains_in_use) {
      const fs::path tuning = tuning_file_for(key);
      TuningSpec t = load_tuning_file(tuning);
      if (options.smoke) t.optimiser.budget = std::min<long>(t.optimiser.budget, 8);
      if (options.threads > 0) t.optimiser.threads = options.threads;
      TuningJobOptions jo;
      std::string stem = tuning.stem().string();
      jo.out_dir = out / "retune" / stem;
      jo.stop = options.stop;
      jo.plots = false;
      if (options.progress) options.progress("retune " + tuning.filename().string());
      const TuningJobResult tr = run_tuning_job(t, jo);
      if (tr.outcome == TuningOutcome::interrupted) {
        result.interrupted = true;
        return result;
      }
      path = jo.out_dir / "gains.json";
      report.notes.push_back("re-tuned " + tuning.filename().string() + " (budget " +
                             std::to_string(t.optimiser.budget) +
                             "): " + (fs::path("retune") / stem / "gains.json").string() +
                             "; copy it over " + key.filename().string() + " to ship it");
    }
  }
  std::map<fs::path, json> gains_docs;
  for (const auto& [key, path] : gains_in_use) {
    json g = read_json_file(path);
    validate_gains(g, path.filename().string());
    gains_docs[key] = std::move(g);
  }

  // --- the runs: every row with the paper's gains and, where given, the tuned gains
  struct Job {
    std::size_t spec, row;
    bool tuned;
    json document;
    std::string source;
    std::vector<std::pair<double, double>> windows;
  };
  std::vector<Job> jobs;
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
        if (options.smoke) {
          doc.merge_patch(json{{"scenario", {{"horizon", s.smoke_horizon}}}});
          if (doc.contains("outputs") && doc["outputs"].contains("chatter_from")) {
            doc["outputs"]["chatter_from"] = 0.0;
          }
        }
        jobs.push_back({si, ri, tuned != 0, std::move(doc), src, windows});
      }
    }
  }
  std::vector<RunOutcome> outcomes(jobs.size());
  {
    tbb::task_arena arena(options.threads > 0 ? options.threads : tbb::task_arena::automatic);
    arena.execute([&] {
      tbb::parallel_for(std::size_t{0}, jobs.size(), [&](std::size_t k) {
        if (options.stop && options.stop->load()) return;
        outcomes[k] = run_one(jobs[k].document, jobs[k].source, jobs[k].windows, 3000);
      });
    });
  }
  if (options.stop && options.stop->load()) result.interrupted = true;
  // (spec, row, tuned) -> outcome
  std::map<std::tuple<std::size_t, std::size_t, bool>, const RunOutcome*> by_key;
  for (std::size_t k = 0; k < jobs.size(); ++k) {
    by_key[{jobs[k].spec, jobs[k].row, jobs[k].tuned}] = &outcomes[k];
  }
  static const RunOutcome kNotRun;
  const auto outcome = [&](std::size_t si, std::size_t ri, bool tuned) -> const RunOutcome& {
    const auto it = by_key.find({si, ri, tuned});
    return it == by_key.end() ? kNotRun : *it->second;
  };

  // --- sections
  std::vector<CheckResult> checks;
  fs::create_directories(out / "data");
  fs::create_directories(out / "plots");
  for (std::size_t si = 0; si < specs.size(); ++si) {
    const ReproductionSpec& s = specs[si];
    ReproductionSection sec;
    sec.id = s.name;
    sec.title = s.title;
    sec.paper_ref = s.paper_ref;
    sec.description = s.description;
    sec.choices = s.choices;
    const bool any_tuned =
        std::any_of(s.rows.begin(), s.rows.end(),
                    [](const ReproductionRowSpec& r) { return r.gains.has_value(); });
    std::vector<std::string> channels;
    for (std::size_t ri = 0; ri < s.rows.size() && channels.empty(); ++ri) {
      channels = outcome(si, ri, false).outputs;
    }
    // the metrics table
    ReproductionTable metrics{
        s.name + "_metrics",
        s.paper_ref + ": the paper's number and syntune's",
        {"row", "channel", "metric", "paper", "syntune, paper's gains", "syntune, tuned gains"},
        {}};
    const auto cell = [&](const RunOutcome& r, const std::string& m, std::size_t j) -> std::string {
      if (!r.ran) return "—";
      if (!r.error.empty()) return "input error";
      if (r.status == RunStatus::diverged) return "diverged at t = " + fmt(r.end_time) + " s";
      if (r.status == RunStatus::stopped) return "interrupted";
      return fmt(metric_of(r, m, j));
    };
    for (std::size_t ri = 0; ri < s.rows.size(); ++ri) {
      const ReproductionRowSpec& row = s.rows[ri];
      for (const std::string& m : s.metrics) {
        for (std::size_t j = 0; j < channels.size(); ++j) {
          std::string paper = "—";
          if (row.paper.contains(m) && row.paper[m].contains(channels[j])) {
            paper = fmt(row.paper[m][channels[j]].get<double>());
          }
          metrics.rows.push_back({row.label, channels[j], metric_label(m), paper,
                                  cell(outcome(si, ri, false), m, j),
                                  row.gains ? cell(outcome(si, ri, true), m, j) : "—"});
        }
      }
    }
    // the runs table and the findings
    ReproductionTable runs{s.name + "_runs",
                           s.paper_ref + ": how every run ended",
                           {"row", "gains", "status", "end time [s]", "reason"},
                           {}};
    for (std::size_t ri = 0; ri < s.rows.size(); ++ri) {
      for (int tuned = 0; tuned < 2; ++tuned) {
        if (tuned && !s.rows[ri].gains) continue;
        const RunOutcome& r = outcome(si, ri, tuned != 0);
        const std::string gains = tuned ? "tuned" : "paper";
        if (!r.ran) {
          runs.rows.push_back({s.rows[ri].label, gains, "not run", "—", "interrupted"});
          continue;
        }
        if (!r.error.empty()) {
          runs.rows.push_back({s.rows[ri].label, gains, "input error", "—", r.error});
          sec.findings.push_back(s.rows[ri].label + " (" + gains_phrase(tuned) +
                                 "): the experiment is refused: " + r.error);
          continue;
        }
        runs.rows.push_back(
            {s.rows[ri].label, gains, to_string(r.status), fmt(r.end_time), r.reason});
        if (r.status == RunStatus::diverged) {
          ++result.diverged_runs;
          sec.findings.push_back(s.rows[ri].label + " (" + gains_phrase(tuned) +
                                 ") diverges at t = " + fmt(r.end_time) + " s: " + r.reason);
        } else if (r.status == RunStatus::completed) {
          std::string conv;
          for (std::size_t j = 0; j < r.channels.size(); ++j) {
            conv += (j ? ", " : "") + r.outputs[j] + " " +
                    (r.channels[j].convergence_time
                         ? "at " + fmt(*r.channels[j].convergence_time) + " s"
                         : std::string("never"));
          }
          sec.findings.push_back(s.rows[ri].label + " (" + gains_phrase(tuned) +
                                 ") completes; enters its convergence band for good: " + conv);
        }
      }
    }
    sec.tables.push_back(std::move(metrics));
    sec.tables.push_back(std::move(runs));

    // checks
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
        const std::string label = [&] {
          const auto L = [&](std::size_t i) { return s.rows[i].label; };
          const std::string m = metric_label(c.metric);
          if (c.kind == "lower") return m + " of " + L(c.rows[0]) + " < " + L(c.than[0]);
          if (c.kind == "lowest") {
            std::string l = m + " of " + L(c.rows[0]) + " lowest among";
            for (std::size_t i : c.than) l += " " + L(i) + ";";
            return l;
          }
          if (c.kind == "growth_lower") {
            return m + " grows less from " + L(c.rows[0]) + " to " + L(c.rows[1]) + " than from " +
                   L(c.than[0]) + " to " + L(c.than[1]);
          }
          if (c.kind == "spread") {
            std::string l = m + " varies by more than x" + fmt(c.ratio) + " over";
            for (std::size_t i : c.rows) l += " " + L(i) + ";";
            return l;
          }
          std::string l = "converges into its band:";
          for (std::size_t i : c.rows) l += " " + L(i) + ";";
          return l;
        }();
        std::string prefix = "[" + s.paper_ref + "] " + label + " (" + gains_phrase(tuned) + "): ";
        bool available = true;
        for (std::size_t i : involved)
          available = available && outcome(si, i, tuned != 0).ran &&
                      outcome(si, i, tuned != 0).error.empty();
        if (!available) {
          if (tuned) continue;  // no tuned gains for some row: nothing to say
          cr.evidence = prefix + "not available";
          checks.push_back(cr);
          sec.findings.push_back("check " + cr.evidence);
          continue;
        }
        const auto V = [&](std::size_t i, std::size_t j) {
          return checked_value(outcome(si, i, tuned != 0), c.metric, j);
        };
        std::ostringstream detail;
        bool holds = c.kind != "spread";
        for (std::size_t j = 0; j < channels.size(); ++j) {
          detail << (j ? "; " : "") << channels[j] << " ";
          if (c.kind == "lower" || c.kind == "lowest") {
            const double a = V(c.rows[0], j);
            double best_other = kInf;
            for (std::size_t i : c.than) best_other = std::min(best_other, V(i, j));
            detail << fmt_check(a) << " vs " << fmt_check(best_other);
            holds = holds && a < (1.0 - kMargin) * best_other;
          } else if (c.kind == "growth_lower") {
            const double ga = V(c.rows[1], j) - V(c.rows[0], j);
            const double gb = V(c.than[1], j) - V(c.than[0], j);
            detail << fmt_growth(ga) << " vs " << fmt_growth(gb);
            holds = holds && (ga < gb || (std::isnan(gb) && std::isfinite(ga)));
          } else if (c.kind == "spread") {
            double lo = kInf, hi = 0.0;
            for (std::size_t i : c.rows) {
              lo = std::min(lo, V(i, j));
              hi = std::max(hi, V(i, j));
            }
            detail << "from " << fmt_check(lo) << " to " << fmt_check(hi);
            holds = holds || (lo > 0 && hi >= c.ratio * lo);
          } else {  // converges
            bool all = true;
            for (std::size_t i : c.rows) {
              const RunOutcome& r = outcome(si, i, tuned != 0);
              const double tc = checked_value(r, "convergence_time", j);
              detail << (i == c.rows.front() ? "" : ", ")
                     << (r.completed() && !std::isfinite(tc) ? std::string("never")
                                                             : fmt_check(tc));
              all = all && std::isfinite(tc);
            }
            holds = holds && all;
          }
        }
        cr.verdict = holds ? 1 : 0;
        cr.evidence = prefix + detail.str() + ": " + (holds ? "holds" : "does not hold");
        checks.push_back(cr);
        sec.findings.push_back("check " + cr.evidence);
      }
    }

    // plots
    if (options.plots) {
      std::map<std::pair<std::size_t, bool>, std::string> files;
      for (std::size_t ri = 0; ri < s.rows.size(); ++ri) {
        for (int tuned = 0; tuned < 2; ++tuned) {
          const RunOutcome& r = outcome(si, ri, tuned != 0);
          if (!r.ran || !r.error.empty()) continue;
          const std::string f =
              "data/" + s.name + "_r" + std::to_string(ri) + (tuned ? "_tuned" : "_paper") + ".csv";
          write_file_atomically(out / f, series_csv(r.series));
          files[{ri, tuned != 0}] = f;
        }
      }
      std::ostringstream gp;
      gp << "set datafile separator ','\n"
         << "set terminal pngcairo size 1000," << (channels.size() > 1 ? 800 : 500)
         << " noenhanced font 'Sans,10'\n"
         << "set grid\nset key outside top center horizontal noenhanced\nset xlabel 't [s]'\n";
      bool any = false;
      std::vector<std::string> channel_names = channels, input_names;
      for (std::size_t ri = 0; ri < s.rows.size() && input_names.empty(); ++ri) {
        input_names = outcome(si, ri, false).inputs;
      }
      for (std::size_t pi = 0; pi < s.plots.size(); ++pi) {
        const ReproductionPlotSpec& p = s.plots[pi];
        for (int tuned = 0; tuned < 2; ++tuned) {
          if (tuned && !any_tuned) continue;
          std::vector<PlotSeries> series;
          for (std::size_t ri : p.rows) {
            const auto it = files.find({ri, tuned != 0});
            if (it == files.end()) continue;
            series.push_back({s.rows[ri].label, it->second, &outcome(si, ri, tuned != 0).series});
          }
          if (series.empty() || channel_names.empty()) continue;
          const std::string png = "plots/" + s.name + "_" + std::to_string(pi + 1) + "_" + p.kind +
                                  (tuned ? "_tuned" : "_paper") + ".png";
          const std::string title =
              p.title + (tuned ? " (syntune's tuned gains)" : " (the paper's gains)");
          plot_script(gp, png, title, p.kind, series,
                      p.kind == "control" && !input_names.empty() ? input_names : channel_names,
                      p.window);
          sec.plots.push_back({title, png});
          any = true;
        }
      }
      gp << "set output\n";
      if (any) {
        try {
          run_gnuplot(out / ("plot_" + s.name + ".gnuplot"), gp.str());
        } catch (const std::exception& e) {
          report.notes.push_back(s.name + ": plots not rendered: " + e.what());
        }
      }
    }
    report.sections.push_back(std::move(sec));
    if (options.progress) options.progress(s.name);
  }

  // --- claims
  for (const ClaimText& ct : claim_texts()) {
    ReproductionClaim claim;
    claim.id = ct.id;
    claim.claim = ct.text;
    int held[2] = {0, 0}, failed[2] = {0, 0};
    for (const CheckResult& c : checks) {
      if (c.claim != ct.id) continue;
      claim.evidence.push_back(c.evidence);
      if (std::find(claim.figures.begin(), claim.figures.end(), c.figure) == claim.figures.end()) {
        claim.figures.push_back(c.figure);
      }
      held[c.tuned] += c.verdict == 1;
      failed[c.tuned] += c.verdict == 0;
    }
    // The verdict is the paper's claim under the paper's settings: its printed gains. The
    // tuned gains' checks are reported beside it.
    const auto count = [&](int k, const std::string& what) {
      const int n = held[k] + failed[k];
      if (n == 0) return "no check with " + what;
      return std::to_string(held[k]) + " of " + std::to_string(n) + " checks hold with " + what;
    };
    const std::string counts =
        count(0, "the paper's gains") + "; " + count(1, "syntune's tuned gains");
    if (ct.id == "finite_time") {
      claim.verdict = ClaimVerdict::cannot_be_checked;
      claim.summary =
          "A simulation can only show that |e| enters its band and stays there (" + counts +
          "); it cannot prove finite-time arithmetic, and near e = 0 the linear term of the "
          "manifold dominates (all αi > 1), so the last approach is asymptotic, not finite-time "
          "(errata notes).";
    } else if (held[0] + failed[0] == 0) {
      claim.verdict = ClaimVerdict::cannot_be_checked;
      claim.summary = "no check with the paper's gains could be decided (" + counts + ").";
    } else if (failed[0] == 0) {
      claim.verdict = ClaimVerdict::holds;
      claim.summary = counts + ".";
    } else {
      claim.verdict = ClaimVerdict::does_not_hold;
      claim.summary = counts + ".";
    }
    report.claims.push_back(std::move(claim));
  }
  report.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  write_reproduction_report(report, out);
  return result;
}

}  // namespace syntune::tuner
