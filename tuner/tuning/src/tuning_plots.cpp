#include "syntune/tuner/tuning_plots.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/trace_csv.hpp"
#include "syntune/experiment/trace_plot.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/csv.hpp"
#include "syntune/io/gnuplot.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

namespace {

namespace fs = std::filesystem;

// The look shared by every panel: the same colour means the same controller throughout.
constexpr const char* kReferenceStyle = "with lines lw 2 dt 2 lc rgb '#606060'";
constexpr const char* kStartStyle = "with lines lw 1.5 lc rgb '#d95f02'";
constexpr const char* kTunedStyle = "with lines lw 1.5 lc rgb '#1b9e77'";

// A field as a whole number (surrounding blanks allowed), or nothing.
template <typename T>
bool parse_number(const std::string& field, T& value) {
  const std::size_t first = field.find_first_not_of(" \t");
  if (first == std::string::npos) return false;
  const std::size_t last = field.find_last_not_of(" \t");
  const char* begin = field.data() + first;
  const char* end = field.data() + last + 1;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  return ec == std::errc() && ptr == end;
}

// The lines of a convergence plot, by search number: each search's label and its
// (simulations, best cost) points.
struct ConvergenceLine {
  std::string label;
  std::vector<std::pair<double, double>> points;  // (simulations, best cost)
};
using ConvergenceLines = std::map<long long, ConvergenceLine>;

// Renders out_dir/convergence.png from `searches`; `source` names the data in errors.
fs::path draw_convergence(const fs::path& out_dir, ConvergenceLines searches,
                          const std::string& source) {
  const fs::path folder = out_dir.empty() ? fs::path(".") : out_dir;
  // One inline data block per search: only numbers we formatted reach the script as data.
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,700 noenhanced font 'Sans,10'\n"
     << "set output 'convergence.png'\n"
     << "set title 'Tuning convergence: best cost found so far' noenhanced\n"
     << "set grid\nset key outside top center horizontal noenhanced\n"
     << "set xlabel 'simulations'\nset ylabel 'best cost'\nset logscale y\nset format y '%g'\n"
     << "set xrange [0:*]\nset offsets 0, graph 0.03, 0, 0\n";  // the last point off the frame
  std::string clauses;
  char buf[64];
  int drawn = 0;
  for (auto& [k, search] : searches) {
    if (search.points.empty()) continue;
    ++drawn;
    std::stable_sort(search.points.begin(), search.points.end(),
                     [](const auto& a, const auto& b) { return a.first < b.first; });
    const std::string block = "$search" + std::to_string(drawn);
    gp << block << " << EOD\n";
    for (const auto& [simulations, cost] : search.points) {
      std::snprintf(buf, sizeof buf, "%.17g %.17g\n", simulations, cost);
      gp << buf;
    }
    gp << "EOD\n";
    const std::string label = search.label.empty() ? "search " + std::to_string(k) : search.label;
    const std::string lt = " lt " + std::to_string(drawn);
    // steps draw nothing for a lone point: the points mark every improvement
    clauses += (clauses.empty() ? "" : ", ") + block + " using 1:2 with steps" + lt +
               " lw 1.5 title " + gnuplot_string(label) + " noenhanced, " + block +
               " using 1:2 with points" + lt + " pt 7 ps 0.8 notitle";
  }
  if (drawn == 0) throw std::runtime_error(source + ": no row with a positive best cost");
  gp << "plot " << clauses << "\nset output\n";

  run_gnuplot(folder / "convergence.gnuplot", gp.str());
  return out_dir / "convergence.png";
}

}  // namespace

std::vector<fs::path> plot_tuned_against_start(const Experiment& ex, const fs::path& out_dir) {
  const fs::path folder = out_dir.empty() ? fs::path(".") : out_dir;
  return plot_tuned_against_start(ex, out_dir, read_trace_csv(folder / "trace_start.csv"),
                                  read_trace_csv(folder / "trace_tuned.csv"));
}

std::vector<fs::path> plot_tuned_against_start(const Experiment& ex, const fs::path& out_dir,
                                               const Trace& start, const Trace& tuned) {
  const fs::path folder = out_dir.empty() ? fs::path(".") : out_dir;
  if (start.columns() != tuned.columns()) {
    throw std::runtime_error(folder.string() +
                             ": the start and the tuned traces (trace_start.csv, trace_tuned.csv) "
                             "do not have the same columns");
  }
  if (start.row_count() == 0 || tuned.row_count() == 0)
    throw std::runtime_error(folder.string() + ": a trace to plot has no data row");
  const PlantShape& shape = ex.plant->shape();
  const std::string title = ex.name + " (" + ex.controller->name + "): start vs tuned";
  const std::vector<ChannelColumns> columns =
      trace_channel_columns(shape, csv_header_of(tuned.columns()), folder / "trace_tuned.csv");

  std::ostringstream gp;
  gp << trace_plot_preamble();
  CurveBlocks blocks(gp);
  const auto curve = [&](const Trace& trace, const std::vector<double>& values) {
    return blocks.add(trace, values);
  };
  const std::vector<std::string> png_names =
      plot_file_names("tracking_", shape.output_names, ".png");
  for (std::size_t j = 0; j < shape.output_names.size(); ++j) {
    const std::string& y = shape.output_names[j];
    const std::size_t ref = columns[j].ref, e = columns[j].e;
    const std::string reference = curve(tuned, tuned.column_values(ref)),
                      start_y = curve(start, trace_output(start, columns[j])),
                      tuned_y = curve(tuned, trace_output(tuned, columns[j]));
    gp << "set output " << gnuplot_string(png_names[j]) << "\n"
       << "set multiplot layout 2,1 title " << gnuplot_string(title) << " noenhanced\n"
       << "set ylabel " << gnuplot_string(y) << " noenhanced\n"
       << "plot " << reference << kReferenceStyle << " title 'reference', " << start_y
       << kStartStyle << " title 'start', " << tuned_y << kTunedStyle << " title 'tuned'\n";
    const std::string start_e = curve(start, start.column_values(e)),
                      tuned_e = curve(tuned, tuned.column_values(e));
    gp << "set ylabel " << gnuplot_string("error e = " + y + " - ref") << " noenhanced\n"
       << "plot " << start_e << kStartStyle << " title 'start', " << tuned_e << kTunedStyle
       << " title 'tuned'\nunset multiplot\n";
  }
  gp << "set output 'control.png'\n"
     << "set multiplot layout " << shape.input_names.size() << ",1 title "
     << gnuplot_string(ex.name + " (" + ex.controller->name + "): control signals, start vs tuned")
     << " noenhanced\n";
  for (std::size_t j = 0; j < shape.input_names.size(); ++j) {
    const std::string start_u = curve(start, start.column_values(columns[j].input)),
                      tuned_u = curve(tuned, tuned.column_values(columns[j].input));
    gp << "set ylabel " << gnuplot_string(shape.input_names[j]) << " noenhanced\n"
       << "plot " << start_u << kStartStyle << " title 'start', " << tuned_u << kTunedStyle
       << " title 'tuned'\n";
  }
  gp << "unset multiplot\nset output\n";

  run_gnuplot(folder / "tuning.gnuplot", gp.str());
  return trace_plot_pngs(out_dir, png_names);
}

fs::path plot_convergence(const fs::path& out_dir) {
  const fs::path folder = out_dir.empty() ? fs::path(".") : out_dir;
  const fs::path csv = folder / "convergence.csv";
  const std::vector<std::vector<std::string>> records = read_csv_records(csv);
  if (records.empty()) throw std::runtime_error(csv.string() + ": empty file");
  const auto column = [&](const char* name) {
    const auto& h = records.front();
    const auto it = std::find(h.begin(), h.end(), name);
    if (it == h.end()) throw std::runtime_error(csv.string() + ": no column '" + name + "'");
    return static_cast<std::size_t>(it - h.begin());
  };
  const std::size_t c_search = column("search"), c_label = column("label"),
                    c_simulations = column("simulations"), c_cost = column("best_cost");

  ConvergenceLines searches;
  for (std::size_t r = 1; r < records.size(); ++r) {
    const std::vector<std::string>& row = records[r];
    const auto bad = [&](const std::string& why) {
      return std::runtime_error(csv.string() + ": record " + std::to_string(r + 1) + ": " + why);
    };
    if (row.size() != records.front().size()) {
      throw bad(std::to_string(row.size()) + " fields, the header has " +
                std::to_string(records.front().size()));
    }
    long long k = 0;
    double simulations = 0.0, cost = 0.0;
    if (!parse_number(row[c_search], k))
      throw bad("search '" + printable(row[c_search]) + "' is not an integer");
    if (!parse_number(row[c_simulations], simulations) || !std::isfinite(simulations) ||
        simulations < 0.0)
      throw bad("simulations '" + printable(row[c_simulations]) + "' is not a count");
    if (!parse_number(row[c_cost], cost))  // nan and inf parse, and are left out below
      throw bad("best_cost '" + printable(row[c_cost]) + "' is not a number");
    const auto [it, first_row] = searches.try_emplace(k);
    if (first_row) it->second.label = row[c_label];
    if (std::isfinite(cost) && cost > 0.0) it->second.points.emplace_back(simulations, cost);
  }
  return draw_convergence(out_dir, std::move(searches), csv.string());
}

fs::path plot_convergence(const fs::path& out_dir,
                          const std::vector<tuner::ConvergencePoint>& points) {
  ConvergenceLines searches;
  for (const tuner::ConvergencePoint& p : points) {
    const auto [it, first_row] = searches.try_emplace(static_cast<long long>(p.search));
    if (first_row) it->second.label = p.label;
    if (std::isfinite(p.best_cost) && p.best_cost > 0.0)
      it->second.points.emplace_back(static_cast<double>(p.simulations), p.best_cost);
  }
  return draw_convergence(out_dir, std::move(searches), "the convergence log");
}

}  // namespace syntune::tuner
