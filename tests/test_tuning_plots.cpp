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

// Writes trace_start.csv and trace_tuned.csv into `dir`; returns the tuned experiment.
Experiment write_traces(const fs::path& dir) {
  const Experiment start = short_experiment(4.0), tuned = short_experiment(11.0);
  const SimulationResult a = syntune::testing::run(start), b = syntune::testing::run(tuned);
  EXPECT_GT(a.trace.row_count(), 100u);
  EXPECT_EQ(a.trace.row_count(), b.trace.row_count());
  write_text(dir / "trace_start.csv", trace_to_csv(a.trace));
  write_text(dir / "trace_tuned.csv", trace_to_csv(b.trace));
  return tuned;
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
  const Experiment ex = write_traces(dir);
  const std::vector<fs::path> pngs = plot_tuned_against_start(ex, dir);

  const PlantShape& shape = ex.plant->shape();
  std::vector<fs::path> expected;
  for (const std::string& name : plot_file_names("tracking_", shape.output_names, ".png"))
    expected.push_back(dir / name);
  expected.push_back(dir / "control.png");
  EXPECT_EQ(pngs, expected);
  EXPECT_EQ(pngs.front(), dir / "tracking_theta1.png");
  for (const fs::path& png : pngs) expect_png(png);

  // fixed file names relative to the folder; the title as a gnuplot string; y = ref + e
  const std::string script = read_text(dir / "tuning.gnuplot");
  EXPECT_EQ(script.find(dir.string()), std::string::npos);
  EXPECT_NE(script.find(gnuplot_string(ex.name + " (" + ex.controller->name + "): start vs tuned") +
                        " noenhanced"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("'trace_start.csv' skip 1 using 1:($"), std::string::npos) << script;
  for (const char* legend : {"title 'reference'", "title 'start'", "title 'tuned'"})
    EXPECT_NE(script.find(legend), std::string::npos) << legend;

  // as the job draws it, from the traces' columns in memory: the same script
  const Experiment start = short_experiment(4.0);
  const CsvHeader columns = csv_header_of(syntune::testing::run(start).trace.columns());
  EXPECT_EQ(plot_tuned_against_start(ex, dir, columns, columns), pngs);
  EXPECT_EQ(read_text(dir / "tuning.gnuplot"), script);
  fs::remove_all(dir);
}

TEST(TunedAgainstStart, TracesWithDifferentColumnsAreRefused) {
  const fs::path dir = fresh_dir("mismatch");
  const Experiment ex = write_traces(dir);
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
