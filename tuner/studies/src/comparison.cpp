#include "syntune/studies/comparison.hpp"

#include "syntune/io/folder_lock.hpp"
#include "syntune/tuner/pareto_job.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <random>
#include <set>
#include <sstream>
#include <tuple>

#include <tbb/global_control.h>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/experiment/fuzzy_loader.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/tuning_job.hpp"

#include "report_format.hpp"

namespace syntune::studies {

using namespace syntune::optimisers;
using namespace syntune::tuner;

namespace fs = std::filesystem;
using nlohmann::json;
using report_format::data_number;
using report_format::join;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// ---- loading ---------------------------------------------------------------------------

ScenarioSpec scenario_entry(const json& e, const Location& where, std::size_t index) {
  if (!e.is_object()) throw InputError(where, "expected a scenario object");
  ScenarioSpec s;
  s.name = "holdout" + std::to_string(index + 1);
  s.patch = e;
  if (e.contains("name")) {
    if (!e["name"].is_string()) throw InputError(where.key("name"), "expected a string");
    s.name = e["name"].get<std::string>();
    s.patch.erase("name");
  }
  if (e.contains("weight")) {
    if (!e["weight"].is_number() || !(e["weight"].get<double>() > 0)) {
      throw InputError(where.key("weight"), "expected a number > 0");
    }
    s.weight = e["weight"].get<double>();
    s.patch.erase("weight");
  }
  return s;
}

// What a variant's optimiser does, apart from what the comparison sets.
json pipeline_of(const OptimiserSpec& o) {
  return {{"pipeline", o.pipeline},
          {"algorithm", o.pipeline == "single" ? o.algorithm : ""},
          {"global", o.portfolio.global_algorithms},
          {"seeds_per_algorithm", o.portfolio.seeds_per_algorithm},
          {"global_share", o.portfolio.global_share},
          {"population_share", o.portfolio.population_share},
          {"direct_stalls_at", o.portfolio.direct_stalls_at},
          {"direct_max_parameters", o.portfolio.direct_max_parameters},
          {"polish_step_jitter", o.portfolio.polish_step_jitter},
          {"race_share", o.portfolio.race_share},
          {"polish", o.portfolio.polish_algorithm},
          {"polish_candidates", o.portfolio.polish_count},
          {"pruning", o.portfolio.pruning}};
}

json scenarios_of(const std::vector<ScenarioSpec>& s) {
  json out = json::array();
  for (const ScenarioSpec& e : s) out.push_back({e.name, e.weight, e.patch});
  return out;
}

// ---- figures ---------------------------------------------------------------------------

// The unit of a channel figure from the channel's output and input units: "y" the output's,
// "u" the input's, "u2s" the effort's (u²·s); a fixed unit otherwise.
struct ChannelFigure {
  const char* key;
  const char* label;
  const char* unit;
};
constexpr ChannelFigure kChannelFigures[] = {
    {"rmse_e", "RMSE e", "y"},
    {"nmse_percent", "NMSE", "%"},
    {"total_variation", "TV(u)", "u"},
    {"hf_share", "HF share", "%"},
    {"max_abs_u", "max|u|", "u"},
    {"effort", "effort", "u2s"},
    {"convergence_time", "convergence time", "s"},
    {"ripple_rms", "ripple RMS of u", "u"},  // metrics.hpp: u − lowpass(u)
    {"ripple_p2p", "ripple peak-to-peak of u", "u"},
};
constexpr std::size_t kPerChannel = std::size(kChannelFigures);

std::string figure_unit(const char* unit, const std::string& output_unit,
                        const std::string& input_unit) {
  const std::string u = unit;
  if (u == "y") return output_unit;
  if (u == "u") return input_unit;
  if (u == "u2s") return input_unit.empty() ? "" : input_unit + "²·s";
  return u;
}

std::vector<ComparisonFigure> make_figures(const std::vector<std::string>& channels,
                                           const PlantShape& shape) {
  std::vector<ComparisonFigure> f{{"cost", "held-out cost", "", ""},
                                  {"divergences", "held-out divergences", "", ""}};
  for (std::size_t c = 0; c < channels.size(); ++c) {
    for (const ChannelFigure& cf : kChannelFigures)
      f.push_back({cf.key, cf.label, channels[c],
                   figure_unit(cf.unit, shape.output_unit(c), shape.input_unit(c))});
  }
  return f;
}

// One held-out scenario's figures, in the order of make_figures: its cost J_s, 1 if it
// diverged (else 0), then per channel the metrics (NaN for a diverged scenario: its
// metrics cover only the samples it survived; a non-finite NMSE is not available; a
// convergence time +inf when |e| never stays within its band).
std::vector<double> scenario_figures(const ScenarioRun& s, std::size_t channels) {
  std::vector<double> v{s.cost, s.result.status == RunStatus::diverged ? 1.0 : 0.0};
  const std::vector<ChannelMetrics>& metrics = s.result.channels;
  for (std::size_t c = 0; c < channels; ++c) {
    if (s.result.status == RunStatus::diverged || c >= metrics.size()) {
      v.insert(v.end(), kPerChannel, kNaN);
      continue;
    }
    const ChannelMetrics& m = metrics[c];
    const double values[kPerChannel] = {m.rmse_e,
                                        std::isfinite(m.nmse_percent) ? m.nmse_percent : kNaN,
                                        m.total_variation,
                                        100.0 * m.hf_power_share,
                                        m.max_abs_u,
                                        m.effort,
                                        m.convergence_time ? *m.convergence_time : kInf,
                                        m.ripple_rms,
                                        m.ripple_peak_to_peak};
    v.insert(v.end(), std::begin(values), std::end(values));
  }
  return v;
}

// Figure f (≥ 1) of a run over the scenarios `picked` (indices into `figures`, repeats
// allowed): the number of diverged scenarios for f = 1, else the weighted mean of the
// available values (+inf if one is +inf, NaN if none is available).
double aggregate_figure(const std::vector<std::vector<double>>& figures,
                        const std::vector<double>& weights, const std::vector<std::size_t>& picked,
                        std::size_t f) {
  double sum = 0.0, weight = 0.0;
  for (const std::size_t k : picked) {
    const double v = figures[k][f];
    if (f == 1) {
      sum += v;
      continue;
    }
    if (std::isnan(v)) continue;
    sum += weights[k] * v;
    weight += weights[k];
  }
  if (f == 1) return sum;
  return weight > 0 ? (std::isinf(sum) ? kInf : sum / weight) : kNaN;
}

// The figures of one run from its held-out scenarios' figures: the cost, the number of
// diverged scenarios, and per channel the weighted mean over the scenarios that completed.
std::vector<double> figure_values(double cost, const std::vector<std::vector<double>>& figures,
                                  const std::vector<double>& weights, std::size_t count) {
  std::vector<std::size_t> all(figures.size());
  for (std::size_t k = 0; k < all.size(); ++k) all[k] = k;
  std::vector<double> v{cost};
  for (std::size_t f = 1; f < count; ++f) v.push_back(aggregate_figure(figures, weights, all, f));
  return v;
}

// ---- convergence of a tuning job -------------------------------------------------------

struct Curve {
  std::vector<std::pair<double, double>> points;  // (simulations, best cost so far)
};

// From a job's convergence log (per search, the simulations it had spent at each
// improvement) and each search's total: the job's best cost against its simulations, with
// the searches laid end to end in the order of their index. They run side by side, so the
// x axis is the work done, not wall time; it ends at the job's total, whatever the pipeline.
Curve job_curve(const TuningSummary& job) {
  std::map<std::size_t, double> offset;
  double sum = 0;
  for (const auto& [search, n] : job.search_simulations) {
    offset[search] = sum;
    sum += static_cast<double>(n);
  }
  std::vector<std::pair<double, double>> events;
  for (const ConvergencePoint& p : job.convergence) {
    events.emplace_back(offset[p.search] + static_cast<double>(p.simulations), p.best_cost);
  }
  std::stable_sort(events.begin(), events.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  Curve c;
  double best = kInf;
  for (const auto& [x, y] : events) {
    if (y < best && std::isfinite(y) && y > 0) {
      best = y;
      c.points.emplace_back(x, y);
    }
  }
  if (!c.points.empty() && sum > c.points.back().first) c.points.emplace_back(sum, best);
  return c;
}

// ---- plots -----------------------------------------------------------------------------

constexpr const char* kColours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a",
                                    "#66a61e", "#e6ab02", "#a6761d", "#666666"};

std::string colour(std::size_t i) {
  return kColours[i % std::size(kColours)];
}

// A number in a gnuplot script: 9 significant digits.
std::string num(double v) {
  return report_format::printf_number("%.9g", v);
}

struct TracedRun {
  std::string variant;
  std::size_t colour;
  bool fuzzy;
  Trace trace;
};

// Inline data: "$name << EOD" rows of numbers, at most ~2000 rows (every k-th).
std::string datablock(const std::string& name, const Trace& t,
                      const std::vector<std::size_t>& columns) {
  std::ostringstream s;
  s << "$" << name << " << EOD\n";
  const std::size_t rows = t.row_count();
  const std::size_t step = std::max<std::size_t>(1, rows / 2000);
  for (std::size_t r = 0; r < rows; r += step) {
    for (std::size_t k = 0; k < columns.size(); ++k) {
      const double v = t.at(r, columns[k]);
      s << (k ? " " : "") << data_number(v);
    }
    s << "\n";
  }
  s << "EOD\n";
  return s.str();
}

std::optional<std::size_t> column_of(const Trace& t, const std::string& name) {
  const auto& c = t.columns();
  const auto it = std::find(c.begin(), c.end(), name);
  if (it == c.end()) return std::nullopt;
  return static_cast<std::size_t>(it - c.begin());
}

// tracking, control and µ plots of the best run of each variant on one scenario.
using report_format::with_unit;

std::vector<ComparisonPlot> plot_scenario(const std::vector<TracedRun>& runs,
                                          const PlantShape& shape, const std::string& scenario,
                                          const std::string& tag, const fs::path& out) {
  const std::vector<std::string>& outputs = shape.output_names;
  const std::vector<std::string>& inputs = shape.input_names;
  std::vector<ComparisonPlot> plots;
  std::ostringstream gp;
  gp << embedded_png_terminal(1000, 700)
     << "set grid\nset key outside top center horizontal noenhanced\nset xlabel 't [s]'\n";
  // one data block per run and channel: t, ref, e, u, mu (NaN where the law has no µ)
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const Trace& t = runs[r].trace;
    const std::size_t tc = column_of(t, "t").value_or(0);
    for (std::size_t j = 0; j < outputs.size(); ++j) {
      const auto ref = column_of(t, outputs[j] + "_ref");
      const auto e = column_of(t, outputs[j] + "_e");
      const auto u = column_of(t, inputs[j]);
      if (!ref || !e || !u) throw std::runtime_error("a trace lacks a channel's columns");
      const auto mu = column_of(t, outputs[j] + "_mu");
      gp << datablock("r" + std::to_string(r) + "c" + std::to_string(j), t,
                      {tc, *ref, *e, *u, mu.value_or(*u)});
    }
  }
  const auto block = [](std::size_t r, std::size_t j) {
    return "$r" + std::to_string(r) + "c" + std::to_string(j);
  };
  const auto style = [&](std::size_t r) {
    return "with lines lw 1.5 lc rgb '" + colour(runs[r].colour) + "' title " +
           gnuplot_string(runs[r].variant);
  };
  for (std::size_t j = 0; j < outputs.size(); ++j) {
    const std::string file = "tracking_" + tag + "_" + std::to_string(j + 1) + ".png";
    const std::string title = "tracking of " + outputs[j] + ", scenario " + scenario;
    gp << "set output " << gnuplot_string(file) << "\n"
       << "set multiplot layout 2,1 title " << gnuplot_string(title) << " noenhanced\n"
       << "set ylabel " << gnuplot_string(with_unit(outputs[j], shape.output_unit(j)))
       << " noenhanced\n"
       << "plot " << block(0, j)
       << " using 1:2 with lines lw 2 dt 2 lc rgb '#606060' title 'reference'";
    for (std::size_t r = 0; r < runs.size(); ++r)
      gp << ", " << block(r, j) << " using 1:($2+$3) " << style(r);
    gp << "\nset ylabel "
       << gnuplot_string(with_unit("error e = " + outputs[j] + " - ref", shape.output_unit(j)))
       << " noenhanced\nplot ";
    for (std::size_t r = 0; r < runs.size(); ++r)
      gp << (r ? ", " : "") << block(r, j) << " using 1:3 " << style(r);
    gp << "\nunset multiplot\n";
    plots.push_back({title + " (best run of each variant)", file});
  }
  const auto panels = [&](const std::string& file, const std::string& title, int column,
                          bool fuzzy_only) {
    gp << "set output " << gnuplot_string(file) << "\n"
       << "set multiplot layout " << outputs.size() << ",1 title " << gnuplot_string(title)
       << " noenhanced\n";
    for (std::size_t j = 0; j < outputs.size(); ++j) {
      gp << "set ylabel "
         << gnuplot_string(column == 4 ? with_unit(inputs[j], shape.input_unit(j))
                                       : "mu (" + outputs[j] + ")")
         << " noenhanced\n"
         << "plot ";
      // the most chattering input drawn first, underneath: it never hides the smooth ones
      std::vector<std::pair<double, std::size_t>> order;
      for (std::size_t r = 0; r < runs.size(); ++r) {
        const auto u = column_of(runs[r].trace, inputs[j]);
        double tv = 0.0;
        for (std::size_t i = 1; u && i < runs[r].trace.row_count(); ++i)
          tv += std::abs(runs[r].trace.at(i, *u) - runs[r].trace.at(i - 1, *u));
        order.emplace_back(-(std::isfinite(tv) ? tv : kInf), r);
      }
      std::stable_sort(order.begin(), order.end());
      bool first = true;
      for (const auto& [tv, r] : order) {
        if (fuzzy_only && !runs[r].fuzzy) continue;
        gp << (first ? "" : ", ") << block(r, j) << " using 1:" << column << " " << style(r);
        first = false;
      }
      gp << "\n";
    }
    gp << "unset multiplot\n";
    plots.push_back({title, file});
  };
  panels("control_" + tag + ".png", "control signals, scenario " + scenario, 4, false);
  if (std::any_of(runs.begin(), runs.end(), [](const TracedRun& r) { return r.fuzzy; })) {
    panels("mu_" + tag + ".png", "mu(t) of the fuzzy variants, scenario " + scenario, 5, true);
  }
  gp << "set output\n";
  run_gnuplot(out / ("compare_" + tag + ".gnuplot"), gp.str());
  return plots;
}

ComparisonPlot plot_convergence_runs(const std::vector<std::pair<std::size_t, Curve>>& curves,
                                     const std::vector<std::string>& variants,
                                     const fs::path& out) {
  std::ostringstream gp;
  gp << embedded_png_terminal(1000, 600)
     << "set grid\nset key outside top center horizontal noenhanced\nset logscale y\n"
     << "set xlabel 'simulations'\nset ylabel 'best training cost so far'\n"
     << "set title " << gnuplot_string("convergence of every tuning run") << " noenhanced\n";
  std::vector<std::string> terms;
  std::set<std::size_t> titled;
  for (std::size_t k = 0; k < curves.size(); ++k) {
    const auto& [variant, curve] = curves[k];
    if (curve.points.empty()) continue;
    gp << "$k" << k << " << EOD\n";
    for (const auto& [x, y] : curve.points) gp << num(x) << " " << num(y) << "\n";
    gp << "EOD\n";
    const bool first = titled.insert(variant).second;
    terms.push_back("$k" + std::to_string(k) + " using 1:2 with steps lw 1.2 lc rgb '" +
                    colour(variant) + "' " +
                    (first ? "title " + gnuplot_string(variants[variant]) : "notitle"));
  }
  if (terms.empty()) throw std::runtime_error("no convergence data to plot");
  gp << "set output 'convergence.png'\nplot ";
  for (std::size_t i = 0; i < terms.size(); ++i) gp << (i ? ", " : "") << terms[i];
  gp << "\nset output\n";
  run_gnuplot(out / "convergence.gnuplot", gp.str());
  return {"convergence of every tuning run (one line per seed)", "convergence.png"};
}

// The index of figure `key` of channel `channel` in rep.figures, or npos.
std::size_t figure_index(const ComparisonReport& rep, const std::string& key,
                         const std::string& channel) {
  for (std::size_t f = 0; f < rep.figures.size(); ++f)
    if (rep.figures[f].key == key && rep.figures[f].channel == channel) return f;
  return std::string::npos;
}

// tracking_ripple.png: the tracking-vs-smoothness plane, a panel per channel: every run's
// held-out RMSE e against the ripple RMS of its input (u − lowpass(u), in u's unit), one
// colour per variant, tuned seeds filled, untuned rows open squares. Accuracy is
// compared at comparable smoothness by reading across: the lower-left corner wins.
void plot_tracking_ripple(ComparisonReport& rep, const fs::path& out) {
  const std::size_t n = rep.channels.size();
  std::ostringstream gp;
  gp << embedded_png_terminal(static_cast<int>(std::min<std::size_t>(n, 3) * 460), 520)
     << "set output 'tracking_ripple.png'\n"
     << "set grid\nset key outside top center horizontal noenhanced\nset logscale xy\n"
     << "set multiplot layout 1," << n << " title "
     << gnuplot_string("held-out tracking against ripple: every run (lower left is better)")
     << " noenhanced\n";
  bool any = false;
  for (std::size_t c = 0; c < n; ++c) {
    const std::size_t fe = figure_index(rep, "rmse_e", rep.channels[c]);
    const std::size_t fr = figure_index(rep, "ripple_rms", rep.channels[c]);
    const std::string u_unit = c < rep.input_units.size() ? rep.input_units[c] : "";
    const std::string y_unit = c < rep.output_units.size() ? rep.output_units[c] : "";
    gp << "set xlabel "
       << gnuplot_string(with_unit("ripple RMS of u (" + rep.channels[c] + ")", u_unit))
       << " noenhanced\nset ylabel "
       << gnuplot_string(with_unit("RMSE e (" + rep.channels[c] + ")", y_unit)) << " noenhanced\n";
    std::vector<std::string> terms;
    for (std::size_t row = 0; row < rep.rows.size(); ++row) {
      std::ostringstream data;
      int points = 0;
      for (const ComparisonRun& run : rep.runs) {
        if (run.row != row || fe >= run.values.size() || fr >= run.values.size()) continue;
        const double x = run.values[fr], y = run.values[fe];
        if (!(std::isfinite(x) && std::isfinite(y) && x > 0 && y > 0)) continue;
        data << num(x) << " " << num(y) << "\n";
        ++points;
      }
      if (points == 0) continue;
      const std::string block = "$p" + std::to_string(c) + "_" + std::to_string(row);
      gp << block << " << EOD\n" << data.str() << "EOD\n";
      const bool tuned = rep.rows[row].tuned;
      std::size_t variant = row;  // an untuned row takes its variant's colour
      for (std::size_t j = 0; j < rep.rows.size(); ++j)
        if (rep.rows[j].tuned && rep.rows[j].name == rep.rows[row].name) {
          variant = j;
          break;
        }
      terms.push_back(block + " using 1:2 with points pt " + (tuned ? "7" : "4") + " ps 1.6 " +
                      "lc rgb '" + colour(variant) + "' title " +
                      gnuplot_string(rep.rows[row].name + (tuned ? "" : " (untuned)")));
    }
    if (terms.empty()) {
      gp << "set label 1 'no data' at graph 0.5, graph 0.5 center\nplot 2 notitle\n"
         << "unset label 1\n";
      continue;
    }
    any = true;
    gp << "plot ";
    for (std::size_t i = 0; i < terms.size(); ++i) gp << (i ? ", " : "") << terms[i];
    gp << "\n";
  }
  gp << "unset multiplot\n";
  if (!any) return;
  try {
    run_gnuplot(out / "tracking_ripple.gnuplot", gp.str() + "set output\n");
    rep.plots.push_back(
        {"tracking against smoothness: held-out RMSE e against the ripple RMS "
         "of u, every run",
         "tracking_ripple.png"});
  } catch (const std::exception& e) {
    rep.notes.push_back(std::string("tracking-vs-ripple plane not plotted: ") + e.what());
  }
}

// anytime.png: per variant, the median training (thick, filled marks) and held-out (thin,
// open marks) cost over
// the seeds against the budget, one colour per variant, both axes logarithmic.
void plot_ladder(ComparisonReport& rep, const fs::path& out) {
  std::ostringstream gp;
  gp << embedded_png_terminal(1000, 600)
     << "set grid\nset key outside top center horizontal noenhanced\nset logscale xy\n"
     << "set xlabel 'budget [simulations per tuning run]'\nset ylabel 'cost, median over the "
        "seeds'\n"
     << "set title "
     << gnuplot_string("anytime curves: training (thick, filled) and held-out (thin, open)")
     << " noenhanced\n";
  std::vector<std::string> terms;
  for (std::size_t k = 0; k < rep.ladder.size(); ++k) {
    const LadderCurve& c = rep.ladder[k];
    gp << "$l" << k << " << EOD\n";
    for (std::size_t j = 0; j < c.budgets.size(); ++j)
      gp << c.budgets[j] << " " << num(c.training[j].median) << " "
         << (c.holdout[j].available() && std::isfinite(c.holdout[j].median)
                 ? num(c.holdout[j].median)
                 : std::string("NaN"))
         << "\n";
    gp << "EOD\n";
    const std::string lc = "lc rgb '" + colour(c.row) + "'";
    terms.push_back("$l" + std::to_string(k) + " using 1:2 with linespoints lw 2 pt 7 " + lc +
                    " title " + gnuplot_string(rep.rows[c.row].name + ", training"));
    terms.push_back("$l" + std::to_string(k) + " using 1:3 with linespoints lw 1 pt 6 ps 1.5 " +
                    lc + " title " + gnuplot_string(rep.rows[c.row].name + ", held-out"));
  }
  gp << "set output 'anytime.png'\nplot ";
  for (std::size_t i = 0; i < terms.size(); ++i) gp << (i ? ", " : "") << terms[i];
  gp << "\nset output\n";
  try {
    run_gnuplot(out / "anytime.gnuplot", gp.str());
    rep.plots.push_back(
        {"anytime curves: median training and held-out cost against the budget", "anytime.png"});
  } catch (const std::exception& e) {
    rep.notes.push_back(std::string("anytime curves not plotted: ") + e.what());
  }
}

bool is_fuzzy(const json& controller) {
  if (!controller.is_object() || !controller.contains("mu")) return false;
  const auto fuzzy = [](const json& mu) {
    return mu.is_object() && mu.value("type", "manual") != "manual";
  };
  const json& mu = controller["mu"];
  if (mu.is_array()) return std::any_of(mu.begin(), mu.end(), fuzzy);
  return fuzzy(mu);
}

// ---- µ surfaces of the fuzzy variants ------------------------------------------------------

// Whether channel 1's µ is a fuzzy schedule (type1 or it2).
bool channel1_fuzzy(const json& controller) {
  if (!controller.is_object() || !controller.contains("mu")) return false;
  const json& section = controller["mu"];
  if (section.is_array() && section.empty()) return false;
  const json& mu = section.is_array() ? section[0] : section;
  return mu.is_object() && mu.value("type", "manual") != "manual";
}

// µ(|e|, |ė|) of channel 1's schedule on an n × n grid over |e| ∈ [0, scale·universe_max]
// of the e input and |ė| likewise (the range `syntune fuzzy surface` plots).
struct MuGrid {
  double e_max = 0.0, de_max = 0.0;
  std::vector<double> mu;  // row-major: mu[i * n + j] at |e| = e_max·i/(n−1), |ė| = de_max·j/(n−1)
};

// The µ of channel 1 on an n × n grid over [0, e_max] × [0, de_max]: the schedule's own
// input range (scale·universe_max) where `range` is {0, 0}, else `range`.
MuGrid mu_grid(const json& controller, const std::string& source, int n,
               std::pair<double, double> range = {0.0, 0.0}) {
  const json& section = controller["mu"];
  const json& mu = section.is_array() ? section.at(0) : section;
  const std::string path = section.is_array() ? "controller.mu[0]" : "controller.mu";
  JsonObject axes(mu, source, path);
  const FuzzyRuleBase rb = load_rule_base(axes);  // for the axes only
  JsonObject obj(mu, source, path);
  const std::shared_ptr<const MuSchedule> schedule = load_mu_schedule(obj);
  MuGrid g;
  g.e_max = rb.inputs[0].scale * rb.inputs[0].universe_max;
  g.de_max = rb.inputs[1].scale * rb.inputs[1].universe_max;
  if (!std::isfinite(g.e_max) || !std::isfinite(g.de_max) || !(g.e_max > 0) || !(g.de_max > 0))
    throw std::runtime_error(source + ": " + path + ": scale * universe_max is not a number > 0");
  if (range.first > 0 && range.second > 0) std::tie(g.e_max, g.de_max) = range;
  LawEvents events;
  for (int i = 0; i < n; ++i) {
    for (int j = 0; j < n; ++j) {
      g.mu.push_back(schedule->mu(g.e_max * i / (n - 1), g.de_max * j / (n - 1), events));
    }
  }
  return g;
}

// mu_surface_<k>.png: the untuned (start values) and the tuned (best run) µ of channel 1
// of variant k (1-based) side by side, heat maps with one colour range over one input range.
ComparisonPlot plot_mu_surface(const std::string& variant, std::size_t k,
                               const std::string& channel, const MuGrid& untuned,
                               const MuGrid& tuned, int n, const fs::path& out) {
  double lo = kInf, hi = -kInf;
  for (const MuGrid* g : {&untuned, &tuned}) {
    for (double v : g->mu) {
      if (!std::isfinite(v)) continue;
      lo = std::min(lo, v);
      hi = std::max(hi, v);
    }
  }
  if (!(lo <= hi)) throw std::runtime_error("no finite mu to plot for " + variant);
  if (lo == hi) {
    const double pad = lo == 0 ? 1e-9 : 1e-6 * std::abs(lo);
    lo -= pad;
    hi += pad;
  }
  const std::string file = "mu_surface_" + std::to_string(k) + ".png";
  const std::string title = "mu(|e|, |de|) of " + variant + ", channel " + channel;
  std::ostringstream gp;
  gp << embedded_png_terminal(1200, 520);
  const std::pair<const char*, const MuGrid*> panels[] = {{"u", &untuned}, {"t", &tuned}};
  for (const auto& [name, g] : panels) {
    gp << "$" << name << " << EOD\n";
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        const double v = g->mu[static_cast<std::size_t>(i * n + j)];
        gp << num(g->e_max * i / (n - 1)) << " " << num(g->de_max * j / (n - 1)) << " "
           << data_number(v) << "\n";
      }
      gp << "\n";
    }
    gp << "EOD\n";
  }
  gp << "set output " << gnuplot_string(file) << "\n"
     << "set multiplot layout 1,2 title " << gnuplot_string(title) << " noenhanced\n"
     << "set pm3d map\nset xlabel '|e|'\nset ylabel '|de|'\nset cblabel 'mu'\n"
     << "set cbrange [" << num(lo) << ":" << num(hi) << "]\n";
  const std::pair<const char*, const char*> titles[] = {{"u", "untuned (start values)"},
                                                        {"t", "tuned (best run)"}};
  for (std::size_t p = 0; p < 2; ++p) {
    const MuGrid& g = *panels[p].second;
    gp << "set xrange [0:" << num(g.e_max) << "]\nset yrange [0:" << num(g.de_max) << "]\n"
       << "set title " << gnuplot_string(titles[p].second) << " noenhanced\n"
       << "splot $" << titles[p].first << " using 1:2:3 with pm3d notitle\n";
  }
  gp << "unset multiplot\nset output\n";
  run_gnuplot(out / ("mu_surface_" + std::to_string(k) + ".gnuplot"), gp.str());
  return {title + ": untuned (start values) | tuned (best run), one colour scale", file};
}

}  // namespace

// ---- statistics --------------------------------------------------------------------------

ComparisonStat statistic(std::span<const double> values) {
  std::vector<double> v;
  for (double x : values) {
    if (!std::isnan(x)) v.push_back(x);
  }
  ComparisonStat s;
  s.count = static_cast<int>(v.size());
  if (v.empty()) return s;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  s.median = n % 2 == 1 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
  s.min = v.front();
  s.max = v.back();
  return s;
}

namespace {

// The q-quantile of sorted values (the lower of the two neighbours).
double sorted_quantile(const std::vector<double>& sorted, double q) {
  return sorted[static_cast<std::size_t>(q * static_cast<double>(sorted.size() - 1))];
}

// A row's statistic of figure f on one bootstrap replicate: the median over the drawn
// seed slots of its aggregate over the drawn scenarios (the cost: the row's aggregate of
// J_s; another figure: aggregate_figure). `runs` are the row's runs in seed order.
double replicate_median(const ComparisonRow& row, const std::vector<const ComparisonRun*>& runs,
                        const std::vector<std::size_t>& slots,
                        const std::vector<std::size_t>& scenarios, std::size_t f = 0) {
  std::vector<double> per_seed;
  std::vector<double> costs(scenarios.size()), weights(scenarios.size());
  for (std::size_t slot : slots) {
    const ComparisonRun& run = *runs[slot % runs.size()];
    if (f > 0) {
      per_seed.push_back(
          aggregate_figure(run.scenario_figures, run.scenario_weights, scenarios, f));
      continue;
    }
    for (std::size_t k = 0; k < scenarios.size(); ++k) {
      costs[k] = run.scenario_costs[scenarios[k]];
      weights[k] = run.scenario_weights[scenarios[k]];
    }
    if (row.aggregate) {
      per_seed.push_back(row.aggregate(costs, weights));
    } else {
      double sum = 0.0, w = 0.0;
      for (std::size_t k = 0; k < costs.size(); ++k) {
        sum += weights[k] * costs[k];
        w += weights[k];
      }
      per_seed.push_back(sum / w);
    }
  }
  return statistic(per_seed).median;
}

// Whether figure f of row i can be resampled: every run has its scenarios' data, and its
// value is what the resampling aggregates over all of them (for the cost: not so under
// hard requirements or a failed scenario).
bool resamplable(const ComparisonRow& row, const std::vector<const ComparisonRun*>& runs,
                 std::size_t f, std::size_t n) {
  if (n == 0 || runs.empty()) return false;
  std::vector<std::size_t> every(n);
  for (std::size_t j = 0; j < n; ++j) every[j] = j;
  for (const ComparisonRun* x : runs) {
    if (x->scenario_weights.size() != n || f >= x->values.size()) return false;
    if (f == 0 ? x->scenario_costs.size() != n
               : x->scenario_figures.size() != n ||
                     std::any_of(x->scenario_figures.begin(), x->scenario_figures.end(),
                                 [&](const std::vector<double>& v) { return f >= v.size(); }))
      return false;
    if (f == 0 && std::any_of(x->scenario_costs.begin(), x->scenario_costs.end(),
                              [](double c) { return std::isnan(c); }))
      return false;
    const double a = replicate_median(row, {x}, {0}, every, f);
    const double v = x->values[f];
    const bool same = (std::isnan(a) && std::isnan(v)) || a == v ||
                      std::abs(a - v) <= 1e-9 * std::max(1.0, std::abs(v));
    if (!same) return false;
  }
  return true;
}

// The bootstrap (comparison_report.hpp, kBootstrapReplicates): each row's interval of each
// figure's median, and each pair's interval of the difference, with its verdict. One
// draw of seed slots and scenarios per replicate serves every row and figure.
void bootstrap_figures(ComparisonReport& r) {
  const std::size_t nf = r.figures.size();
  std::vector<std::vector<const ComparisonRun*>> runs(r.rows.size());
  for (const ComparisonRun& run : r.runs)
    if (run.row < runs.size()) runs[run.row].push_back(&run);
  std::size_t scenarios = 0, seeds = 0;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    if (runs[i].empty()) continue;
    if (scenarios == 0) scenarios = runs[i].front()->scenario_weights.size();
    if (r.rows[i].tuned) seeds = std::max(seeds, runs[i].size());
  }
  for (ComparisonRow& row : r.rows) row.intervals.assign(nf, {kNaN, kNaN});
  if (scenarios == 0) return;
  if (seeds == 0) seeds = 1;  // untuned rows only
  // usable[i][f]; a tuned row that lacks seeds is not paired
  std::vector<std::vector<bool>> usable(r.rows.size(), std::vector<bool>(nf, false));
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    if (r.rows[i].tuned && runs[i].size() != seeds) continue;
    for (std::size_t f = 0; f < nf; ++f)
      usable[i][f] = resamplable(r.rows[i], runs[i], f, scenarios);
  }
  std::mt19937_64 rng(kBootstrapSeed);
  const auto draw = [&](std::size_t n) {  // an index in [0, n) from the top 53 bits
    const double u = static_cast<double>(rng() >> 11) * 0x1.0p-53;
    return std::min(n - 1, static_cast<std::size_t>(u * static_cast<double>(n)));
  };
  // medians[i][f][b]
  std::vector<std::vector<std::vector<double>>> medians(r.rows.size(),
                                                        std::vector<std::vector<double>>(nf));
  std::vector<std::size_t> slots(seeds), picked(scenarios);
  for (int b = 0; b < kBootstrapReplicates; ++b) {
    for (std::size_t& k : slots) k = draw(seeds);
    for (std::size_t& k : picked) k = draw(scenarios);
    for (std::size_t i = 0; i < r.rows.size(); ++i)
      for (std::size_t f = 0; f < nf; ++f)
        if (usable[i][f])
          medians[i][f].push_back(replicate_median(r.rows[i], runs[i], slots, picked, f));
  }
  // the 2.5 % and 97.5 % quantiles; none where a replicate is not finite
  const auto interval = [](std::vector<double> v) {
    if (v.empty() || std::any_of(v.begin(), v.end(), [](double x) { return !std::isfinite(x); }))
      return std::pair{kNaN, kNaN};
    std::sort(v.begin(), v.end());
    // + 0.0: a quantile of -0 (a difference of equal medians) reads 0
    return std::pair{sorted_quantile(v, 0.025) + 0.0, sorted_quantile(v, 0.975) + 0.0};
  };
  for (std::size_t i = 0; i < r.rows.size(); ++i)
    for (std::size_t f = 0; f < nf; ++f)
      if (usable[i][f]) r.rows[i].intervals[f] = interval(medians[i][f]);
  for (ComparisonRow& row : r.rows)
    std::tie(row.cost_ci_low, row.cost_ci_high) = nf > 0 ? row.intervals[0] : std::pair{kNaN, kNaN};
  for (ComparisonPair& p : r.pairs) {
    const std::size_t f = p.figure;
    if (!usable[p.a][f] || !usable[p.b][f]) continue;
    const ComparisonRow &ra = r.rows[p.a], &rb = r.rows[p.b];
    if (std::isnan(ra.intervals[f].first) || std::isnan(rb.intervals[f].first)) continue;
    std::vector<double> d(medians[p.a][f].size());
    for (std::size_t k = 0; k < d.size(); ++k) d[k] = medians[p.a][f][k] - medians[p.b][f][k];
    std::tie(p.ci_low, p.ci_high) = interval(std::move(d));
    if (!p.has_interval()) continue;
    const bool measured = ra.intervals[f].first != ra.intervals[f].second ||
                          rb.intervals[f].first != rb.intervals[f].second;
    p.verdict =
        judge_interval(p.ci_low, p.ci_high, ra.stats[f].median, rb.stats[f].median, measured);
  }
}

}  // namespace

namespace {

// Each tuned row's curve along the ladder (comparison_report.hpp: LadderCurve).
void compute_ladder(ComparisonReport& r) {
  r.ladder.clear();
  if (r.ladder_runs.empty()) return;
  std::set<long> budgets;
  for (const LadderRun& x : r.ladder_runs) budgets.insert(x.budget);
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    if (!r.rows[i].tuned) continue;
    LadderCurve c;
    c.row = i;
    for (const long b : budgets) {
      std::vector<double> train, held;
      for (const LadderRun& x : r.ladder_runs) {
        if (x.row != i || x.budget != b) continue;
        train.push_back(x.training_cost);
        held.push_back(x.holdout_cost);
      }
      if (train.empty()) continue;
      c.budgets.push_back(b);
      c.training.push_back(statistic(train));
      c.holdout.push_back(statistic(held));
    }
    const std::size_t n = c.budgets.size();
    if (n >= 2) {
      const double top = c.training[n - 1].median, below = c.training[n - 2].median;
      c.converged = std::abs(top - below) <= kConvergedShare * std::abs(below);
      std::size_t best = n;  // the lower rung with the lowest held-out median
      for (std::size_t k = 0; k + 1 < n; ++k)
        if (c.holdout[k].available() && std::isfinite(c.holdout[k].median) &&
            (best == n || c.holdout[k].median < c.holdout[best].median))
          best = k;
      c.overfits = best < n && c.holdout[n - 1].available() &&
                   c.holdout[n - 1].median > (1.0 + kConvergedShare) * c.holdout[best].median &&
                   top < c.training[best].median;
    }
    r.ladder.push_back(std::move(c));
  }
}

}  // namespace

void compute_statistics(ComparisonReport& r) {
  compute_ladder(r);
  const std::size_t nf = r.figures.size();
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    ComparisonRow& row = r.rows[i];
    row.stats.assign(nf, {});
    double best = kInf;
    bool found = false;
    for (std::size_t f = 0; f < nf; ++f) {
      std::vector<double> values;
      for (const ComparisonRun& run : r.runs) {
        if (run.row == i && f < run.values.size()) values.push_back(run.values[f]);
      }
      row.stats[f] = statistic(values);
    }
    for (std::size_t k = 0; k < r.runs.size(); ++k) {
      const ComparisonRun& run = r.runs[k];
      if (run.row != i) continue;
      const double c = std::isnan(run.training_cost) ? kInf : run.training_cost;
      if (!found || c < best) {
        best = c;
        row.best_run = k;
        found = true;
      }
    }
  }
  // the spread of a row: max − min; inf − inf and such count as unknown (no verdict)
  const auto spread = [](const ComparisonStat& s) {
    if (s.min == s.max) return 0.0;  // also when every run is +inf
    return s.max - s.min;
  };
  r.pairs.clear();
  for (std::size_t a = 0; a < r.rows.size(); ++a) {
    for (std::size_t b = a + 1; b < r.rows.size(); ++b) {
      for (std::size_t f = 0; f < nf; ++f) {
        const ComparisonStat& sa = r.rows[a].stats[f];
        const ComparisonStat& sb = r.rows[b].stats[f];
        ComparisonPair p{a, b, f, kNaN, kNaN, NoiseVerdict::unmeasured};
        if (sa.available() && sb.available()) {
          p.difference = sa.median == sb.median ? 0.0 : sa.median - sb.median;
          p.spread = std::max(spread(sa), spread(sb));
          p.verdict = judge_difference(p.difference, p.spread, sa.median, sb.median);
        }
        r.pairs.push_back(p);
      }
    }
  }
  bootstrap_figures(r);
  r.winners.clear();
  const bool any_tuned =
      std::any_of(r.rows.begin(), r.rows.end(), [](const ComparisonRow& x) { return x.tuned; });
  for (std::size_t f = 0; f < nf; ++f) {
    std::vector<std::size_t> candidates;
    for (std::size_t i = 0; i < r.rows.size(); ++i) {
      if ((r.rows[i].tuned || !any_tuned) && r.rows[i].stats[f].available())
        candidates.push_back(i);
    }
    if (candidates.empty()) continue;
    std::stable_sort(candidates.begin(), candidates.end(), [&](std::size_t x, std::size_t y) {
      return r.rows[x].stats[f].median < r.rows[y].stats[f].median;
    });
    ComparisonWinner w;
    w.figure = f;
    w.row = candidates[0];
    if (candidates.size() > 1) {
      w.has_runner_up = true;
      w.runner_up = candidates[1];
      const ComparisonStat& s0 = r.rows[w.row].stats[f];
      const ComparisonStat& s1 = r.rows[w.runner_up].stats[f];
      w.margin = s0.median == s1.median ? 0.0 : s1.median - s0.median;
      w.relative = std::isfinite(s1.median) && s1.median != 0 && std::isfinite(w.margin)
                       ? w.margin / std::abs(s1.median)
                       : kNaN;
      w.spread = std::max(spread(s0), spread(s1));
      w.verdict = judge_difference(w.margin, w.spread, s0.median, s1.median);
      for (const ComparisonPair& p : r.pairs) {  // the cost: the bootstrap decides
        if (p.figure != f || !p.has_interval()) continue;
        const bool winner_is_a = p.a == w.row && p.b == w.runner_up;
        if (!winner_is_a && !(p.b == w.row && p.a == w.runner_up)) continue;
        // runner-up − winner; + 0.0 so that the negation of a 0 reads 0, not -0
        w.ci_low = (winner_is_a ? -p.ci_high : p.ci_low) + 0.0;
        w.ci_high = (winner_is_a ? -p.ci_low : p.ci_high) + 0.0;
        w.verdict = p.verdict;
      }
    }
    r.winners.push_back(w);
  }
}

// ---- loading -----------------------------------------------------------------------------

namespace {

// "ladder": increasing budgets below "budget" (the file's). Smoke mode runs no ladder; a
// --budget keeps the rungs below it.
void load_ladder(JsonObject& root, ComparisonSpec& spec) {
  const json* ladder = root.get("ladder");
  if (!ladder) return;
  const long file_budget = root.raw().value("budget", 400L);
  if (!ladder->is_array() || ladder->size() > 20)
    throw InputError(root.where("ladder"), "expected 0 to 20 budgets, increasing");
  for (std::size_t i = 0; i < ladder->size(); ++i) {
    const json& b = (*ladder)[i];
    const long previous = spec.ladder.empty() ? 0 : spec.ladder.back();
    if (!b.is_number_integer() || b.get<long>() <= previous || b.get<long>() >= file_budget)
      throw InputError(root.where("ladder").index(i),
                       excerpt(b.dump()) + ": expected an integer above " +
                           std::to_string(previous) + " and below budget (" +
                           std::to_string(file_budget) + ")",
                       InputError::Form::equals);
    spec.ladder.push_back(b.get<long>());
  }
}

// The comparison's own settings (name, budget, seeds, threads, smoke), then the
// command line's overrides on top of them.
void load_settings(JsonObject& root, const ComparisonOverrides& overrides, ComparisonSpec& spec) {
  root.integer("syntune_compare", 1, 1, 1);
  spec.name = root.string("name", "compare");
  spec.description = root.string("description", "");
  spec.budget = root.integer("budget", 400, 1, 100000000);
  spec.seeds = static_cast<int>(root.integer("seeds", 5, 1, 1000));
  spec.threads = static_cast<int>(root.integer("threads", 0, 0, 1024));
  if (auto smoke = root.object("smoke")) {
    spec.smoke_settings.horizon = smoke->number("horizon", 1.0);
    if (!(spec.smoke_settings.horizon > 0) || !std::isfinite(spec.smoke_settings.horizon)) {
      throw InputError(smoke->where("horizon"), "expected a number > 0 (s)");
    }
    spec.smoke_settings.budget = smoke->integer("budget", 20, 1, 100000000);
    spec.smoke_settings.seeds = static_cast<int>(smoke->integer("seeds", 2, 1, 1000));
    smoke->finish();
  }
  spec.smoke = overrides.smoke;
  if (spec.smoke) {
    spec.budget_key = "smoke.budget";
    spec.budget = spec.smoke_settings.budget;
    spec.seeds = spec.smoke_settings.seeds;
  }
  if (overrides.budget) {
    if (*overrides.budget < 1) throw InputError("--budget: must be >= 1");
    spec.budget = *overrides.budget;
    spec.budget_key = "budget (from --budget)";
  }
  if (overrides.seeds) {
    if (*overrides.seeds < 1 || *overrides.seeds > 1000)
      throw InputError("--seeds: must be in [1, 1000]");
    spec.seeds = *overrides.seeds;
  }
  load_ladder(root, spec);
  if (overrides.threads) {
    if (*overrides.threads < 0 || *overrides.threads > 1024)
      throw InputError("--threads: must be in [0, 1024]");
    spec.threads = *overrides.threads;
  }
}

// The held-out scenarios, the same for every variant, into spec.holdout; returns their
// document (it replaces each variant's own).
const json& load_holdout(JsonObject& root, ComparisonSpec& spec) {
  const json& holdout = root.require("holdout");
  if (!holdout.is_array() || holdout.empty()) {
    throw InputError(root.where("holdout"),
                     "expected a non-empty array of scenarios (those no variant is tuned on)");
  }
  std::set<std::string> holdout_names;
  for (std::size_t i = 0; i < holdout.size(); ++i) {
    spec.holdout.push_back(scenario_entry(holdout[i], root.where("holdout").index(i), i));
    if (!holdout_names.insert(spec.holdout.back().name).second) {
      throw InputError(root.where("holdout").index(i).key("name"),
                       "'" + excerpt(spec.holdout.back().name) + "' is used twice",
                       InputError::Form::equals);
    }
  }
  return holdout;
}

// A variant's tuning document: the file named by `tuning` (its source and folder are
// returned through the out parameters) or the inline document itself.
json tuning_document(const json& tuning, const JsonObject& variant, const std::string& at,
                     const fs::path& directory, std::string& tuning_source, fs::path& tuning_dir) {
  json doc;
  tuning_dir = directory;
  if (tuning.is_string()) {
    const fs::path p = directory / tuning.get<std::string>();
    try {
      doc = read_json_file(p);
      record_input_file(p);
    } catch (const InputError& e) {
      throw e.within(variant.where("tuning"));
    }
    tuning_source = p.filename().string();
    tuning_dir = p.parent_path();
  } else if (tuning.is_object()) {
    doc = tuning;
    tuning_source = variant.source() + ": " + at + ".tuning";
  } else {
    throw InputError(variant.where("tuning"),
                     "expected a tuning file path (string) or an inline tuning document");
  }
  if (!doc.is_object()) throw InputError(variant.where("tuning"), "expected a tuning document");
  return doc;
}

// Variant i's entry ({name, tuning}), its name checked against those before it: every
// entry is read before any tuning is loaded, so that a bad name is found whatever the
// tunings hold.
JsonObject variant_entry(const json& entry, std::size_t i, const std::string& source,
                         std::set<std::string>& names) {
  JsonObject v(entry, source, "variants[" + std::to_string(i) + "]");
  const std::string name = v.string("name", "");
  if (name.empty()) throw InputError(v.where("name"), "expected a non-empty string");
  if (!names.insert(name).second) {
    throw InputError(v.where("name"), "'" + excerpt(name) + "' is used twice",
                     InputError::Form::equals);
  }
  (void)v.require("tuning");
  v.finish();
  return v;
}

// Variant i: its tuning spec with the comparison's held-out scenarios, smoke horizon,
// budget and threads.
ComparisonVariant load_variant(const JsonObject& v, const fs::path& directory, const json& holdout,
                               const json* objectives, const ComparisonSpec& spec,
                               std::vector<std::string>& notes) {
  const std::string& at = v.path();
  ComparisonVariant out;
  out.name = v.raw()["name"].get<std::string>();
  const json& t = v.raw()["tuning"];
  std::string tsource;
  fs::path tdir;
  json doc = tuning_document(t, v, at, directory, tsource, tdir);
  doc["holdout"] = holdout;  // the comparison's held-out scenarios replace the variant's
  if (objectives) {          // a comparison of fronts: every variant is a Pareto job
    if (doc.contains("objectives") && doc["objectives"] != *objectives)
      notes.push_back("the objectives of " + out.name +
                      "'s tuning file are replaced by the comparison's (pareto.objectives)");
    doc["objectives"] = *objectives;
    if (!doc.contains("optimiser") || !doc["optimiser"].is_object())
      doc["optimiser"] = json::object();
    doc["optimiser"]["pipeline"] = "nsga2";
  }
  if (spec.smoke) {
    if (!doc.contains("experiment_patch") || !doc["experiment_patch"].is_object())
      doc["experiment_patch"] = json::object();
    json& patch = doc["experiment_patch"];
    if (!patch.contains("scenario") || !patch["scenario"].is_object())
      patch["scenario"] = json::object();
    patch["scenario"]["horizon"] = spec.smoke_settings.horizon;
  }
  try {
    out.spec = load_tuning(doc, tsource, tdir);
  } catch (const InputError& e) {
    // the held-out scenarios are the comparison's own: an error in them is the comparison
    // file's; an inline tuning's messages name it already; a file's name that file
    const std::string& path = e.where().path;
    if (e.where().source == tsource && (path == "holdout" || path.rfind("holdout[", 0) == 0)) {
      throw e.relocated(Location(v.source(), path));
    }
    if (objectives && e.where().source == tsource && path.rfind("objectives", 0) == 0) {
      throw e.relocated(Location(v.source(), "pareto." + path));
    }
    if (!t.is_string()) throw;
    throw e.within(v.where("tuning"));
  }
  out.spec.optimiser.portfolio.budget = spec.budget;
  out.spec.optimiser.threads = spec.threads;
  if (objectives) {  // the comparison's budget is the one that must pay
    check_pareto_budget(out.spec, Location(spec.source, spec.budget_key));
  }
  out.spec.optimiser.time_limit = 0;  // a deadline would make the tables depend on load
  return out;
}

// The untuned rows: true, false or a list of variant names.
void load_untuned(JsonObject& root, ComparisonSpec& spec) {
  const json* u = root.get("untuned");
  if (!u) return;
  if (u->is_boolean()) {
    for (ComparisonVariant& v : spec.variants) v.untuned = u->get<bool>();
  } else if (u->is_array()) {
    for (std::size_t i = 0; i < u->size(); ++i) {
      const json& n = (*u)[i];
      const auto it =
          std::find_if(spec.variants.begin(), spec.variants.end(), [&](const ComparisonVariant& v) {
            return n.is_string() && v.name == n.get<std::string>();
          });
      if (it == spec.variants.end()) {
        throw InputError(root.where("untuned").index(i),
                         excerpt(n.dump()) + " is not the name of a variant");
      }
      it->untuned = true;
    }
  } else {
    throw InputError(root.where("untuned"), "expected true, false or a list of variant names");
  }
}

// @throws InputError unless every variant tunes the first one's plant type and channels.
void check_same_plant(const ComparisonSpec& spec) {
  const ComparisonVariant& first = spec.variants.front();
  const json plant_type = first.spec.base["plant"].value("type", json("robot2dof"));
  for (const ComparisonVariant& v : spec.variants) {
    const json type = v.spec.base["plant"].value("type", json("robot2dof"));
    if (type != plant_type || v.spec.channels != first.spec.channels) {
      throw InputError(Location(spec.source, "variants"),
                       "'" + excerpt(v.name) + "' tunes a " + type.dump() + " plant with " +
                           std::to_string(v.spec.channels) + " channel(s), '" +
                           excerpt(first.name) + "' a " + plant_type.dump() + " with " +
                           std::to_string(first.spec.channels) +
                           ": a comparison needs the same plant");
    }
  }
}

// Notes on the settings in which variants differ from the first (training scenarios,
// cost, optimiser pipeline).
void note_differences(ComparisonSpec& spec) {
  const ComparisonVariant& first = spec.variants.front();
  const auto note = [&](const char* what, auto key) {
    std::vector<std::string> differ;
    for (const ComparisonVariant& v : spec.variants) {
      if (key(v) != key(first)) differ.push_back(v.name);
    }
    if (!differ.empty()) {
      spec.notes.push_back(std::string("the ") + what + " of " + join(differ, ", ") +
                           " differ from those of " + first.name);
    }
  };
  note("training scenarios",
       [](const ComparisonVariant& v) { return scenarios_of(v.spec.scenarios); });
  note("cost settings",
       [](const ComparisonVariant& v) { return v.spec.document.value("cost", json::object()); });
  note("optimiser pipeline settings",
       [](const ComparisonVariant& v) { return pipeline_of(v.spec.optimiser); });
}

}  // namespace

ComparisonSpec load_comparison(const json& document, const std::string& source,
                               const fs::path& directory, const ComparisonOverrides& overrides) {
  ComparisonSpec spec;
  spec.source = source;
  spec.document = document;
  JsonObject root(document, source, "");
  load_settings(root, overrides, spec);
  const json& holdout = load_holdout(root, spec);
  const json& variants = root.require("variants");
  if (!variants.is_array() || variants.empty()) {
    throw InputError(root.where("variants"), "expected a non-empty array of {name, tuning}");
  }
  std::set<std::string> names;
  std::vector<JsonObject> entries;
  for (std::size_t i = 0; i < variants.size(); ++i) {
    entries.push_back(variant_entry(variants[i], i, source, names));
  }
  const json* objectives = nullptr;
  if (auto pareto = root.object("pareto")) {
    objectives = &pareto->require("objectives");
    if (!objectives->is_array() || objectives->size() != 2)
      throw InputError(pareto->where("objectives"),
                       "expected 2 objectives: objective 1 is compared at equal levels of "
                       "objective 2");
    spec.pareto = true;
    if (const json* levels = pareto->get("levels")) {
      if (!levels->is_array() || levels->empty() || levels->size() > 50)
        throw InputError(pareto->where("levels"), "expected 1 to 50 numbers");
      for (std::size_t i = 0; i < levels->size(); ++i) {
        if (!(*levels)[i].is_number() || !std::isfinite((*levels)[i].get<double>()))
          throw InputError(pareto->where("levels").index(i), "expected a finite number");
        spec.pareto_levels.push_back((*levels)[i].get<double>());
      }
      std::sort(spec.pareto_levels.begin(), spec.pareto_levels.end());
      spec.pareto_levels.erase(std::unique(spec.pareto_levels.begin(), spec.pareto_levels.end()),
                               spec.pareto_levels.end());
      if (pareto->has("level_count"))
        throw InputError(pareto->where("level_count"),
                         "give \"levels\" or \"level_count\", not both");
    }
    spec.pareto_level_count = static_cast<int>(pareto->integer("level_count", 5, 1, 50));
    pareto->finish();
    if (!spec.ladder.empty())
      throw InputError(root.where("ladder"), "a comparison of fronts runs at one budget");
  }
  if (spec.smoke) spec.ladder.clear();  // smoke mode runs no ladder
  // --budget at or below a rung: that rung is left out, and the report says so
  std::string dropped;
  int dropped_count = 0;
  for (const long b : spec.ladder) {
    if (b < spec.budget) continue;
    dropped += (dropped.empty() ? "" : ", ") + std::to_string(b);
    ++dropped_count;
  }
  if (dropped_count > 0) {
    spec.notes.push_back((dropped_count == 1 ? "the ladder's rung " + dropped + " is"
                                             : "the ladder's rungs " + dropped + " are") +
                         " left out: not below the budget of " + std::to_string(spec.budget) +
                         " simulations");
  }
  std::erase_if(spec.ladder, [&](long b) { return b >= spec.budget; });
  for (const JsonObject& v : entries) {
    spec.variants.push_back(load_variant(v, directory, holdout, objectives, spec, spec.notes));
  }
  // the held-out set as the tuning loader expands it (a Monte-Carlo entry stands for its
  // draws), the same for every variant
  spec.holdout = spec.variants.front().spec.holdout;
  load_untuned(root, spec);
  root.finish();
  check_same_plant(spec);
  note_differences(spec);
  return spec;
}

ComparisonSpec load_comparison_file(const fs::path& path, const ComparisonOverrides& overrides) {
  json doc = read_json_file(path);
  record_input_file(path);
  return load_comparison(std::move(doc), path.filename().string(), path.parent_path(), overrides);
}

// ---- running -----------------------------------------------------------------------------

namespace {

// The variant's aggregate of scenario costs (mean, max, CVaR), for the bootstrap.
ScenarioAggregate aggregate_of(const CostSpec& cost) {
  return [cost](std::span<const double> costs, std::span<const double> weights) {
    return cost.aggregate(costs, weights);
  };
}

// A fresh report of the comparison: its settings, held-out scenarios, channels (from the
// first variant's plant), figures and one tuned row per variant.
ComparisonReport new_report(const ComparisonSpec& spec) {
  ComparisonReport rep;
  rep.name = spec.name;
  rep.description = spec.description;
  rep.source = spec.source;
  rep.budget = spec.budget;
  rep.seeds = spec.seeds;
  rep.smoke = spec.smoke;
  if (spec.smoke) {
    std::ostringstream s;
    s << "horizon " << spec.smoke_settings.horizon << " s, budget " << spec.budget << ", "
      << spec.seeds << " seeds: a check that the comparison runs, not a result";
    rep.smoke_note = s.str();
  }
  rep.notes = spec.notes;
  for (const ScenarioSpec& h : spec.holdout) rep.holdout.push_back(h.name);
  const ComparisonVariant& first = spec.variants.front();
  {
    const Experiment ex = first.spec.load(first.spec.resolved, first.spec.base_source);
    const PlantShape& shape = ex.plant->shape();
    rep.channels = shape.output_names;
    rep.figures = make_figures(rep.channels, shape);
    for (std::size_t c = 0; c < rep.channels.size(); ++c) {
      rep.output_units.push_back(shape.output_unit(c));
      rep.input_units.push_back(shape.input_unit(c));
    }
  }
  for (const ComparisonVariant& v : spec.variants)
    rep.rows.push_back({v.name, true, {}, 0, aggregate_of(v.spec.cost)});
  return rep;
}

// What the tuning runs leave for the plots, per variant: the tuned values and report run
// index of each seed's run, and every run's convergence curve.
struct TuningRuns {
  std::vector<std::vector<std::vector<double>>> tuned_values;
  std::vector<std::vector<std::size_t>> run_index;
  std::vector<std::pair<std::size_t, Curve>> curves;

  /// The tuned values of variant i's best run (rows[i].best_run), if it is one of its seeds.
  const std::vector<double>* best_values(std::size_t i, const ComparisonReport& rep) const {
    if (tuned_values[i].empty()) return nullptr;
    const std::size_t best = rep.rows[i].best_run;
    const auto pos = std::find(run_index[i].begin(), run_index[i].end(), best);
    if (pos == run_index[i].end()) return nullptr;
    return &tuned_values[i][static_cast<std::size_t>(pos - run_index[i].begin())];
  }
};

// Variant i tuned with seed k and `budget` simulations into `dir`.
TuningJobResult tune_variant(const ComparisonSpec& spec, std::size_t i, int k, long budget,
                             const fs::path& dir, const ComparisonOptions& options) {
  TuningSpec job = spec.variants[i].spec;
  job.holdout = spec.holdout;
  job.optimiser.portfolio.seed = static_cast<std::uint64_t>(k);
  job.optimiser.portfolio.budget = budget;
  TuningJobOptions jo;
  jo.out_dir = dir;
  jo.stop = options.stop;
  jo.plots = false;
  jo.syntune_version = options.syntune_version;
  jo.evaluator_for = options.evaluator_for;
  jo.min_threads = options.min_threads;
  return run_tuning_job(job, jo);
}

// The lower rungs of the ladder: every variant and seed tuned again at each budget below
// the comparison's, into runs/<variant>/budget<b>/seed<k>; their costs go to
// rep.ladder_runs. Sets result.interrupted (and stops) when a stop is requested.
void run_ladder(const ComparisonSpec& spec, const ComparisonOptions& options, const fs::path& out,
                ComparisonResult& result) {
  std::vector<std::string> names;
  for (const ComparisonVariant& v : spec.variants) names.push_back(v.name);
  const std::vector<std::string> folders = plot_file_names("", names, "");
  const int per_rung = static_cast<int>(spec.variants.size()) * spec.seeds;
  const int total = per_rung * (1 + static_cast<int>(spec.ladder.size()));
  int done = per_rung;  // the top rung ran first
  for (const long budget : spec.ladder) {
    for (std::size_t i = 0; i < spec.variants.size(); ++i) {
      for (int k = 1; k <= spec.seeds; ++k) {
        if (options.stop && options.stop->load()) {
          result.interrupted = true;
          return;
        }
        const fs::path dir = out / "runs" / folders[i] / ("budget" + std::to_string(budget)) /
                             ("seed" + std::to_string(k));
        const TuningJobResult r = tune_variant(spec, i, k, budget, dir, options);
        if (r.outcome != TuningOutcome::completed) {
          result.interrupted = true;
          return;
        }
        const double holdout = r.summary.cost.holdout;
        result.report.ladder_runs.push_back({i, budget, static_cast<std::uint64_t>(k),
                                             r.summary.cost.training,
                                             std::isfinite(holdout) ? holdout : kNaN});
        if (options.progress)
          options.progress(spec.variants[i].name + " at budget " + std::to_string(budget), k,
                           ++done, total);
      }
    }
  }
}

// Every variant tuned with every seed, one job after another, each into
// runs/<variant>/seed<k>/; their held-out figures go into rep.runs. Sets
// result.interrupted (and stops) when a stop is requested.
TuningRuns run_tunings(const ComparisonSpec& spec, const ComparisonOptions& options,
                       const fs::path& out, ComparisonResult& result) {
  ComparisonReport& rep = result.report;
  std::vector<std::string> names;
  for (const ComparisonVariant& v : spec.variants) names.push_back(v.name);
  const std::vector<std::string> folders = plot_file_names("", names, "");
  TuningRuns runs;
  runs.tuned_values.resize(spec.variants.size());
  runs.run_index.resize(spec.variants.size());
  const int total = static_cast<int>(spec.variants.size()) * spec.seeds *
                    (1 + static_cast<int>(spec.ladder.size()));
  int done = 0;
  for (std::size_t i = 0; i < spec.variants.size() && !result.interrupted; ++i) {
    for (int k = 1; k <= spec.seeds; ++k) {
      if (options.stop && options.stop->load()) {
        result.interrupted = true;
        break;
      }
      const fs::path rel = fs::path("runs") / folders[i] / ("seed" + std::to_string(k));
      const TuningJobResult r = tune_variant(spec, i, k, spec.budget, out / rel, options);
      if (r.outcome != TuningOutcome::completed) {
        result.interrupted = true;
        break;
      }
      ComparisonRun run;
      run.row = i;
      run.seed = static_cast<std::uint64_t>(k);
      const TuningSummary& summary = r.summary;
      const double holdout = summary.cost.holdout;
      run.training_cost = summary.cost.training;
      for (const ScenarioRun& h : summary.holdout_runs) {
        run.scenario_costs.push_back(h.cost);
        run.scenario_weights.push_back(h.weight);
        run.scenario_figures.push_back(scenario_figures(h, rep.channels.size()));
      }
      run.values = figure_values(std::isfinite(holdout) ? holdout : kNaN, run.scenario_figures,
                                 run.scenario_weights, rep.figures.size());
      run.simulations = summary.simulations;
      run.folder = rel.generic_string();
      runs.tuned_values[i].push_back(summary.tuned_values());
      runs.run_index[i].push_back(rep.runs.size());
      if (!spec.ladder.empty())
        rep.ladder_runs.push_back({i, spec.budget, run.seed, run.training_cost, run.values[0]});
      rep.runs.push_back(std::move(run));
      runs.curves.emplace_back(i, job_curve(r.summary));
      ++done;
      if (options.progress) options.progress(spec.variants[i].name, k, done, total);
    }
  }
  return runs;
}

// The untuned rows: each such variant's start values (the base experiment's gains) on the
// held-out set, one row and one run each.
void add_untuned_rows(const ComparisonSpec& spec, const ComparisonOptions& options,
                      ComparisonReport& rep) {
  for (const ComparisonVariant& v : spec.variants) {
    if (!v.untuned) continue;
    TuningSpec job = v.spec;
    job.holdout = spec.holdout;
    // on the threads a tuning job of this variant runs on (the comparison's --threads)
    const tbb::global_control limit(
        tbb::global_control::max_allowed_parallelism,
        static_cast<std::size_t>(tuning_job_threads(job, options.min_threads)));
    const ExperimentObjective objective(job, job.holdout);
    double cost = 0.0;
    const std::vector<ScenarioRun> runs = objective.report(job.space.start_values(), &cost);
    rep.rows.push_back({v.name, false, {}, 0, aggregate_of(v.spec.cost)});
    ComparisonRun run;
    run.row = rep.rows.size() - 1;
    run.seed = 0;
    run.training_cost = kNaN;
    for (const ScenarioRun& h : runs) {
      run.scenario_costs.push_back(h.cost);
      run.scenario_weights.push_back(h.weight);
      run.scenario_figures.push_back(scenario_figures(h, rep.channels.size()));
    }
    run.values =
        figure_values(cost, run.scenario_figures, run.scenario_weights, rep.figures.size());
    rep.runs.push_back(std::move(run));
  }
}

// The traced run of each variant's best tuned gains on the scenario patched by
// `scenario_patch`.
std::vector<TracedRun> trace_best_runs(const ComparisonSpec& spec, const TuningRuns& runs,
                                       const ComparisonReport& rep, const json& scenario_patch) {
  std::vector<TracedRun> traced;
  for (std::size_t i = 0; i < spec.variants.size(); ++i) {
    const std::vector<double>* values = runs.best_values(i, rep);
    if (!values) continue;
    const TuningSpec& ts = spec.variants[i].spec;
    json doc = ts.experiment_with(*values);
    doc["scenario"].merge_patch(scenario_patch);
    const Experiment e = ts.load(doc, spec.variants[i].name);
    RunOptions ro = e.run_options;
    ro.record_trace = true;
    ro.trace_every = 1;
    TracedRun t{spec.variants[i].name, i, is_fuzzy(doc["controller"]), {}};
    SimulationResult sim = simulate(e.closed_loop(), e.scenario, ro);
    if (sim.diverged()) t.variant += " (diverged at t = " + num(sim.end_time) + " s)";
    t.trace = std::move(sim.trace);
    traced.push_back(std::move(t));
  }
  return traced;
}

// A tuned fuzzy µ that hardly moves is a manual µ in disguise: for each fuzzy variant, its
// best run on the nominal scenario; when µ(t) stays within ±kConstantMu of its mean on
// every channel, a note says so with the range.
constexpr double kConstantMu = 0.025;

void note_constant_mu(const ComparisonSpec& spec, const TuningRuns& runs, ComparisonReport& rep) {
  std::vector<TracedRun> traced;
  try {
    traced = trace_best_runs(spec, runs, rep, json::object());
  } catch (const std::exception&) {
    return;  // the plots report what failed; a note is no reason to stop
  }
  for (const TracedRun& run : traced) {
    if (!run.fuzzy) continue;
    bool constant = true;
    std::string ranges;
    for (const std::string& channel : rep.channels) {
      const auto mu = column_of(run.trace, channel + "_mu");
      if (!mu || run.trace.row_count() == 0) {
        constant = false;
        break;
      }
      double lo = kInf, hi = -kInf, sum = 0.0;
      for (std::size_t i = 0; i < run.trace.row_count(); ++i) {
        lo = std::min(lo, run.trace.at(i, *mu));
        hi = std::max(hi, run.trace.at(i, *mu));
        sum += run.trace.at(i, *mu);
      }
      const double mean = sum / static_cast<double>(run.trace.row_count());
      constant = constant && mean > 0 && lo >= (1.0 - kConstantMu) * mean &&
                 hi <= (1.0 + kConstantMu) * mean;
      ranges += (ranges.empty() ? "" : ", ") + channel + " " + report_format::readable_number(lo) +
                " to " + report_format::readable_number(hi);
    }
    if (constant)
      rep.notes.push_back("the tuned fuzzy µ of " + rep.rows[run.colour].name +
                          " stays within ±2.5 % of its mean on the nominal scenario (" + ranges +
                          "): it acts as a manual µ in disguise");
  }
}

// The tracking, control and µ plots of the best runs on the nominal and the first held-out
// scenario, and the convergence of every run; a failure skips them with a note.
void plot_best_runs(const ComparisonSpec& spec, const TuningRuns& runs, const fs::path& out,
                    ComparisonReport& rep) {
  try {
    const ComparisonVariant& first = spec.variants.front();
    const Experiment ex = first.spec.load(first.spec.resolved, first.spec.base_source);
    const PlantShape& shape = ex.plant->shape();
    const std::vector<std::pair<std::string, json>> scenarios = {
        {"nominal", json::object()}, {spec.holdout.front().name, spec.holdout.front().patch}};
    for (std::size_t sc = 0; sc < scenarios.size(); ++sc) {
      const std::vector<TracedRun> traced = trace_best_runs(spec, runs, rep, scenarios[sc].second);
      if (traced.empty()) continue;
      for (ComparisonPlot& p : plot_scenario(traced, shape, scenarios[sc].first,
                                             sc == 0 ? "nominal" : "holdout", out)) {
        rep.plots.push_back(std::move(p));
      }
    }
    std::vector<std::string> names;
    for (const ComparisonVariant& v : spec.variants) names.push_back(v.name);
    rep.plots.push_back(plot_convergence_runs(runs.curves, names, out));
  } catch (const std::exception& e) {
    rep.notes.push_back(std::string("plots skipped: ") + e.what());
  }
}

// µ(|e|, |ė|) of channel 1, untuned beside tuned, for each fuzzy variant; a failure skips
// that variant's surface with a note.
void plot_mu_surfaces(const ComparisonSpec& spec, const TuningRuns& runs, const fs::path& out,
                      ComparisonReport& rep) {
  for (std::size_t i = 0; i < spec.variants.size(); ++i) {
    const std::vector<double>* values = runs.best_values(i, rep);
    if (!values) continue;
    const TuningSpec& ts = spec.variants[i].spec;
    try {
      const json tuned = ts.experiment_with(*values);
      const json untuned = ts.experiment_with(ts.space.start_values());
      if (!channel1_fuzzy(tuned["controller"]) || !channel1_fuzzy(untuned["controller"])) continue;
      constexpr int kGrid = 41;
      const std::string& name = spec.variants[i].name;
      // both panels over one input range: the larger of the two schedules' own
      const MuGrid a = mu_grid(untuned["controller"], name, 2);
      const MuGrid b = mu_grid(tuned["controller"], name, 2);
      const std::pair<double, double> range{std::max(a.e_max, b.e_max),
                                            std::max(a.de_max, b.de_max)};
      rep.plots.push_back(plot_mu_surface(
          name, i + 1, rep.channels.empty() ? std::string("1") : rep.channels.front(),
          mu_grid(untuned["controller"], name, kGrid, range),
          mu_grid(tuned["controller"], name, kGrid, range), kGrid, out));
    } catch (const std::exception& e) {
      rep.notes.push_back("mu surface of " + spec.variants[i].name + " skipped: " + e.what());
    }
  }
}

}  // namespace

ComparisonResult run_comparison(const ComparisonSpec& spec, const ComparisonOptions& options) {
  if (spec.pareto) {
    throw InputError(Location(spec.source, "pareto"),
                     "a comparison of fronts runs with run_pareto_comparison "
                     "(pareto_comparison.hpp)");
  }
  using Seconds = std::chrono::duration<double>;
  const auto t0 = std::chrono::steady_clock::now();
  const fs::path out = options.out_dir;
  refuse_file_as_folder(out);
  prepare_output_folder(out);  // its errors name the folder and the reason
  const FolderLock lock(out);  // two comparisons into one folder would mix their files
  refuse_taken_output_names(
      out, {"report.html", "report.md", "summary.csv", "runs.csv", "pairwise.csv", "ladder.csv",
            "manifest.json", "runs/", "*.png", "*.gnuplot"});
  ResultSet set(out, "manifest.json");  // the earlier set's files go; none of it stays

  ComparisonResult result;
  result.report = new_report(spec);
  ComparisonReport& rep = result.report;
  const TuningRuns runs = run_tunings(spec, options, out, result);
  if (!result.interrupted) run_ladder(spec, options, out, result);
  add_untuned_rows(spec, options, rep);
  compute_statistics(rep);
  if (!rep.runs.empty()) note_constant_mu(spec, runs, rep);
  // plots: the best run (lowest training cost) of each variant, and every convergence
  if (options.plots && !rep.runs.empty()) {
    if (!rep.ladder.empty()) plot_ladder(rep, out);
    plot_tracking_ripple(rep, out);
    plot_best_runs(spec, runs, out, rep);
    plot_mu_surfaces(spec, runs, out, rep);
  }
  rep.seconds = Seconds(std::chrono::steady_clock::now() - t0).count();
  write_comparison_report(rep, out);
  set.adopt_new_files();  // reports, plots and every tuning run under runs/
  set.finish({{"syntune_results", 1}, {"command", "compare"}, {"interrupted", result.interrupted}});
  return result;
}

}  // namespace syntune::studies
