// The tuner's plots: start against tuned traces, and the convergence of the searches. The
// PNGs appear, and the labels of convergence.csv (RFC 4180, with quotes, commas and line
// breaks) reach the script only as gnuplot strings.
#include <gtest/gtest.h>

#include <unistd.h>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "syntune/experiment/run_report.hpp"
#include "syntune/experiment/trace_csv.hpp"
#include "syntune/experiment/trace_plot.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/tuner/tuning_plots.hpp"
#include "test_support.hpp"

using namespace syntune;
using namespace syntune::tuner;
namespace fs = std::filesystem;

namespace {

using syntune::testing::read_text;

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("plots", name);
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream(p, std::ios::binary) << text;
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / program;
    if (::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

void expect_png(const fs::path& p) {
  ASSERT_TRUE(fs::exists(p)) << p;
  EXPECT_GT(fs::file_size(p), 1000u) << p;
  EXPECT_EQ(read_text(p).substr(0, 8), "\x89PNG\r\n\x1a\n") << p;
}

// The default experiment over 0.5 s with FINTSC's c1 set to `c1`.
Experiment short_experiment(double c1) {
  nlohmann::json doc = syntune::testing::default_document();
  doc["scenario"]["horizon"] = 0.5;
  doc["controller"]["c1"] = c1;
  return load_experiment(doc, "short.json");
}

// The traces of the short experiment under the start (c1 = 4) and the tuned (c1 = 11) gains.
struct Traces {
  Experiment tuned;
  Trace start_trace, tuned_trace;
};

// Writes trace_start.csv and trace_tuned.csv into `dir`.
Traces write_traces(const fs::path& dir) {
  const Experiment start = short_experiment(4.0), tuned = short_experiment(11.0);
  const SimulationResult a = syntune::testing::run(start), b = syntune::testing::run(tuned);
  EXPECT_GT(a.trace.row_count(), 100u);
  EXPECT_EQ(a.trace.row_count(), b.trace.row_count());
  write_text(dir / "trace_start.csv", trace_to_csv(a.trace));
  write_text(dir / "trace_tuned.csv", trace_to_csv(b.trace));
  return {tuned, a.trace, b.trace};
}

// The (t, value) rows of the script's inline data block `name`.
std::vector<std::pair<double, double>> data_block(const std::string& script,
                                                  const std::string& name) {
  std::vector<std::pair<double, double>> rows;
  std::size_t at = script.find(name + " << EOD\n");
  if (at == std::string::npos) return rows;
  std::istringstream lines(script.substr(at + name.size() + 8));
  for (std::string line; std::getline(lines, line) && line != "EOD";) {
    const std::size_t comma = line.find(',');
    rows.emplace_back(std::stod(line.substr(0, comma)), std::stod(line.substr(comma + 1)));
  }
  return rows;
}

const std::string kQuotedLabel = "polish 1 (ceres), \"fast\"";
const std::string kBrokenLabel = "GN_DIRECT_L\nsecond line";

// Three searches: a global one, a polish whose label holds a quote and a comma, and one
// with a single point and a line break in its label. Labels are quoted per RFC 4180.
std::string convergence_csv() {
  return "search,label,simulations,best_cost\r\n"
         "0,GN_DIRECT_L,1,12.5\r\n"
         "0,GN_DIRECT_L,10,3.25\r\n"
         "0,GN_DIRECT_L,40,0.75\r\n"
         "1,\"polish 1 (ceres), \"\"fast\"\"\",41,0.5\r\n"
         "1,\"polish 1 (ceres), \"\"fast\"\"\",55,0.0625\r\n"
         "2,\"GN_DIRECT_L\nsecond line\",60,0.125\r\n";
}

}  // namespace

TEST(TunedAgainstStart, WritesTrackingAndControlPngs) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  const fs::path dir = fresh_dir("compare");
  const Traces traces = write_traces(dir);
  const Experiment& ex = traces.tuned;
  const std::vector<fs::path> pngs = plot_tuned_against_start(ex, dir);

  const PlantShape& shape = ex.plant->shape();
  std::vector<fs::path> expected;
  for (const std::string& name : plot_file_names("tracking_", shape.output_names, ".png"))
    expected.push_back(dir / name);
  expected.push_back(dir / "control.png");
  EXPECT_EQ(pngs, expected);
  EXPECT_EQ(pngs.front(), dir / "tracking_theta1.png");
  for (const fs::path& png : pngs) expect_png(png);

  // no file name and no path in the script, the title as a gnuplot string; the curves are
  // inline data
  const std::string script = read_text(dir / "tuning.gnuplot");
  EXPECT_EQ(script.find(dir.string()), std::string::npos);
  EXPECT_EQ(script.find("trace_"), std::string::npos) << script.substr(0, 2000);
  EXPECT_NE(script.find(gnuplot_string(ex.name + " (" + ex.controller->name + "): start vs tuned") +
                        " noenhanced"),
            std::string::npos);
  for (const char* legend : {"title 'reference'", "title 'start'", "title 'tuned'"})
    EXPECT_NE(script.find(legend), std::string::npos) << legend;
  // the first panel's curves: the tuned reference, then y = ref + e under the start and
  // the tuned gains, every row of this short (501-row) trace, to the last bit
  const Trace& a = traces.start_trace;
  const Trace& b = traces.tuned_trace;
  const std::size_t ref = b.column("theta1_ref"), e = b.column("theta1_e");
  const auto reference = data_block(script, "$curve1"), start_y = data_block(script, "$curve2"),
             tuned_y = data_block(script, "$curve3");
  ASSERT_EQ(reference.size(), b.row_count());
  ASSERT_EQ(start_y.size(), a.row_count());
  ASSERT_EQ(tuned_y.size(), b.row_count());
  for (std::size_t r = 0; r < b.row_count(); ++r) {
    EXPECT_EQ(reference[r].first, b.at(r, 0));
    EXPECT_EQ(reference[r].second, b.at(r, ref));
    EXPECT_EQ(start_y[r].second, a.at(r, ref) + a.at(r, e));
    EXPECT_EQ(tuned_y[r].second, b.at(r, ref) + b.at(r, e));
  }

  // as the job draws it, from the traces in memory: the same script
  EXPECT_EQ(plot_tuned_against_start(ex, dir, a, b), pngs);
  EXPECT_EQ(read_text(dir / "tuning.gnuplot"), script);
  fs::remove_all(dir);
}

// A long trace (20 s at 1 ms, 20 000 rows) reaches the script on its line envelope: at
// most 4000 points a curve, each one a row of the trace.
TEST(TunedAgainstStart, ALongTraceIsDrawnOnItsEnvelope) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  const fs::path dir = fresh_dir("envelope");
  const Experiment ex = load_experiment(syntune::testing::default_document(), "default.json");
  const SimulationResult r = syntune::testing::run(ex);
  ASSERT_GT(r.trace.row_count(), 4 * 4000u);  // 20 000 rows: more than the envelope keeps
  (void)plot_tuned_against_start(ex, dir, r.trace, r.trace);
  const std::string script = read_text(dir / "tuning.gnuplot");
  const std::size_t u = r.trace.column("tau1");
  for (int k = 1; k <= 14; ++k) {
    const auto rows = data_block(script, "$curve" + std::to_string(k));
    ASSERT_GT(rows.size(), 1000u) << k;
    EXPECT_LE(rows.size(), 4000u) << k;
  }
  // the first input's curve (block 11: 5 blocks a channel, then the inputs) is a subset of
  // its rows, and keeps the input's full range
  const auto tau1 = data_block(script, "$curve11");
  double lo = INFINITY, hi = -INFINITY;
  for (std::size_t i = 0; i < r.trace.row_count(); ++i) {
    lo = std::min(lo, r.trace.at(i, u));
    hi = std::max(hi, r.trace.at(i, u));
  }
  double kept_lo = INFINITY, kept_hi = -INFINITY;
  std::size_t row = 0;
  for (const auto& [t, value] : tau1) {
    while (row < r.trace.row_count() && r.trace.at(row, 0) != t) ++row;
    ASSERT_LT(row, r.trace.row_count()) << "t = " << t << " is not a row of the trace";
    EXPECT_EQ(value, r.trace.at(row, u));
    kept_lo = std::min(kept_lo, value);
    kept_hi = std::max(kept_hi, value);
  }
  EXPECT_EQ(kept_lo, lo);
  EXPECT_EQ(kept_hi, hi);
  fs::remove_all(dir);
}

// `simulate --plot`'s plot from the trace in memory and from its file: the same script,
// whose curves are the trace's own numbers (every row of this short trace).
TEST(RunPlot, TheTraceInMemoryAndItsFileGiveTheSameScript) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  const fs::path dir = fresh_dir("run");
  const Experiment ex = short_experiment(11.0);
  const SimulationResult r = syntune::testing::run(ex);
  write_text(dir / "trace.csv", trace_to_csv(r.trace));
  const std::vector<fs::path> pngs = plot_run(ex, r.trace, dir);
  ASSERT_EQ(pngs.size(), 3u);
  for (const fs::path& png : pngs) expect_png(png);
  const std::string script = read_text(dir / "plot.gnuplot");
  EXPECT_EQ(script.find("trace.csv"), std::string::npos);
  const auto reference = data_block(script, "$curve1"), error = data_block(script, "$curve3");
  const std::size_t ref = r.trace.column("theta1_ref"), e = r.trace.column("theta1_e");
  ASSERT_EQ(reference.size(), r.trace.row_count());
  ASSERT_EQ(error.size(), r.trace.row_count());
  for (std::size_t i = 0; i < r.trace.row_count(); ++i) {
    EXPECT_EQ(reference[i].second, r.trace.at(i, ref));
    EXPECT_EQ(error[i].second, r.trace.at(i, e));
  }
  EXPECT_EQ(plot_run(ex, dir / "trace.csv", dir), pngs);
  EXPECT_EQ(read_text(dir / "plot.gnuplot"), script);
  // a trace file with a field that is not a number is refused, naming the file and record
  write_text(dir / "bad.csv", "t,x\n0,1\n0.001,one\n");
  try {
    (void)read_trace_csv(dir / "bad.csv");
    ADD_FAILURE() << "a field that is not a number was read";
  } catch (const std::runtime_error& err) {
    EXPECT_NE(std::string(err.what()).find("bad.csv: record 3: field 2 'one' is not a number"),
              std::string::npos)
        << err.what();
  }
  fs::remove_all(dir);
}

TEST(TunedAgainstStart, TracesWithDifferentColumnsAreRefused) {
  const fs::path dir = fresh_dir("mismatch");
  const Experiment ex = write_traces(dir).tuned;
  write_text(dir / "trace_start.csv", "t,x\n0,1\n");
  EXPECT_THROW(plot_tuned_against_start(ex, dir), std::runtime_error);
  fs::remove(dir / "trace_start.csv");
  EXPECT_THROW(plot_tuned_against_start(ex, dir), std::runtime_error);
  fs::remove_all(dir);
}

// The tuning job draws its convergence plot from its log in memory; the same points give
// the same script as convergence.csv does.
TEST(Convergence, TheJobsLogGivesTheScriptTheFileGives) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  const fs::path dir = fresh_dir("convergence_log");
  write_text(dir / "convergence.csv", convergence_csv());
  (void)plot_convergence(dir);
  const std::string from_file = read_text(dir / "convergence.gnuplot");
  fs::remove(dir / "convergence.gnuplot");
  const std::string polish = "polish 1 (ceres), \"fast\"";
  const std::vector<tuner::ConvergencePoint> log = {
      {0, "GN_DIRECT_L", 1, 12.5},  {0, "GN_DIRECT_L", 10, 3.25},
      {0, "GN_DIRECT_L", 40, 0.75}, {1, polish, 41, 0.5},
      {1, polish, 55, 0.0625},      {2, "GN_DIRECT_L\nsecond line", 60, 0.125}};
  EXPECT_EQ(plot_convergence(dir, log), dir / "convergence.png");
  EXPECT_EQ(read_text(dir / "convergence.gnuplot"), from_file);
  EXPECT_THROW(plot_convergence(dir, {{0, "x", 3, 0.0}}), std::runtime_error);  // nothing to draw
  fs::remove_all(dir);
}

TEST(Convergence, WritesOneLinePerSearchWithEscapedLabels) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  const fs::path dir = fresh_dir("convergence");
  write_text(dir / "convergence.csv", convergence_csv());
  const fs::path png = plot_convergence(dir);
  EXPECT_EQ(png, dir / "convergence.png");
  expect_png(png);

  const std::string script = read_text(dir / "convergence.gnuplot");
  EXPECT_NE(script.find("set logscale y"), std::string::npos);
  EXPECT_EQ(script.find("convergence.csv"), std::string::npos) << "gnuplot never parses the CSV";
  for (const std::string& label : {std::string("GN_DIRECT_L"), kQuotedLabel, kBrokenLabel}) {
    EXPECT_NE(script.find("with steps lt "), std::string::npos);
    EXPECT_NE(script.find("title " + gnuplot_string(label) + " noenhanced"), std::string::npos)
        << label << "\n"
        << script;
  }
  EXPECT_NE(script.find("$search3 << EOD\n60 0.125\nEOD\n"), std::string::npos) << script;
  // every line is a command of ours or a row of numbers in a data block
  std::istringstream lines(script);
  bool in_block = false;
  for (std::string line; std::getline(lines, line);) {
    if (in_block) {
      in_block = line != "EOD";
      if (in_block) {
        EXPECT_EQ(line.find_first_not_of("0123456789.e+- "), std::string::npos) << line;
      }
      continue;
    }
    in_block = line.rfind("$search", 0) == 0;
    const bool ours = in_block || line.rfind("set ", 0) == 0 || line.rfind("plot ", 0) == 0;
    EXPECT_TRUE(ours) << "unexpected script line: " << line;
  }
  fs::remove_all(dir);
}

TEST(Convergence, MalformedFilesAreRefused) {
  const fs::path dir = fresh_dir("bad_convergence");
  EXPECT_THROW(plot_convergence(dir), std::runtime_error);  // no file
  const char* bad[] = {
      "search,label,simulations,best_cost\n0,\"open,1,2\n",       // unterminated quote
      "search,label,simulations,best_cost\n0,a\"b,1,2\n",         // quote in an unquoted field
      "search,label,simulations\n0,a,1\n",                        // no best_cost column
      "search,label,simulations,best_cost\nx,a,1,2\n",            // search not an integer
      "search,label,simulations,best_cost\n0,a,1,2,3\n",          // too many fields
      "search,label,simulations,best_cost\n0,a,1,cheap\n",        // cost not a number
      "search,label,simulations,best_cost\n0,a,-1,2\n",           // simulations not a count
      "search,label,simulations,best_cost\n0,a,1,0\n0,a,2,-1\n",  // nothing to draw on log y
  };
  for (const char* text : bad) {
    write_text(dir / "convergence.csv", text);
    EXPECT_THROW(plot_convergence(dir), std::runtime_error) << text;
  }
  fs::remove_all(dir);
}
