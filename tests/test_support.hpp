#pragma once
// Helpers shared by the test suites.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "syntune/experiment/experiment.hpp"

namespace syntune::testing {

/// The embedded default experiment (arm, FINTSC, manual µ) as a JSON document to edit.
inline nlohmann::json default_document() {
  return nlohmann::json::parse(default_experiment_json());
}

/// A short arm tuning job (2 s horizon, torque within ±50 N·m, inline base) over c1, c2
/// and a log-scaled µ: fast enough for unit tests.
inline nlohmann::json short_arm_job(long budget) {
  nlohmann::json base = default_document();
  base["scenario"]["horizon"] = 2.0;
  base["plant"]["limits"] = {{"input_min", -50}, {"input_max", 50}};
  return {{"syntune_tuning", 1},
          {"name", "short-arm"},
          {"experiment", base},
          {"parameters",
           {{{"path", "controller.c1"}, {"min", 0}, {"max", 50}},
            {{"path", "controller.c2"}, {"min", 0.1}, {"max", 100}},
            {{"path", "controller.mu.value"}, {"min", 1e-4}, {"max", 1}, {"scale", "log"}}}},
          {"optimiser", {{"budget", budget}, {"seed", 3}}}};
}

/// An empty folder of its own for one test: <tmp>/syntune_<suite>_<name>_<pid>, removed and
/// made anew.
inline std::filesystem::path fresh_dir(const std::string& suite, const std::string& name) {
  const std::filesystem::path d =
      std::filesystem::temp_directory_path() /
      ("syntune_" + suite + "_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// A file's bytes ("" when it cannot be read).
inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// How a command ended, and what it printed.
struct Outcome {
  int status = -1;     ///< the exit code; -1 when it did not exit normally
  std::string output;  ///< stdout and stderr together
};

/// Runs `command` with the shell, its stdout and stderr into `log` (kept for the test).
inline Outcome run_command(const std::string& command, const std::filesystem::path& log) {
  const int s = std::system((command + " >'" + log.string() + "' 2>&1").c_str());
  return {WIFEXITED(s) ? WEXITSTATUS(s) : -1, read_text(log)};
}

#ifdef SYNTUNE_BINARY
/// Runs the syntune command line (SYNTUNE_BINARY) with `args`, its output through a
/// temporary log that is removed again.
inline Outcome run_cli(const std::string& args) {
  static int count = 0;
  const std::filesystem::path log =
      std::filesystem::temp_directory_path() /
      ("syntune_cli_" + std::to_string(::getpid()) + "_" + std::to_string(count++) + ".log");
  Outcome r = run_command("'" + std::string(SYNTUNE_BINARY) + "' " + args, log);
  std::filesystem::remove(log);
  return r;
}
#endif

inline SimulationResult run(const Experiment& ex, bool trace = true) {
  RunOptions options = ex.run_options;
  options.record_trace = trace;
  return simulate(ex.closed_loop(), ex.scenario, options);
}

/// What tests/check_html.py found in a report.html.
struct HtmlFacts {
  bool ok = false;
  std::map<std::string, int> rows;  ///< per table id, the <tbody> rows
  int images = -1;
  std::string output;
};

inline bool have_python() {
  return std::system("python3 -c 'import html.parser' >/dev/null 2>&1") == 0;
}

/// Parses `html` with tests/check_html.py (Python's html.parser); the log goes to `dir`.
inline HtmlFacts check_html(const std::filesystem::path& html, const std::filesystem::path& dir) {
  const std::filesystem::path script =
      std::filesystem::path(SYNTUNE_SOURCE_DIR) / "tests" / "check_html.py";
  const std::filesystem::path log = dir / "check_html.log";
  const int s = std::system(
      ("python3 '" + script.string() + "' '" + html.string() + "' >'" + log.string() + "' 2>&1")
          .c_str());
  HtmlFacts f;
  f.ok = WIFEXITED(s) && WEXITSTATUS(s) == 0;
  std::ifstream in_log(log, std::ios::binary);
  std::ostringstream text;
  text << in_log.rdbuf();
  f.output = text.str();
  std::istringstream in(f.output);
  std::string word;
  while (in >> word) {
    if (word == "table") {
      std::string id;
      int n = 0;
      in >> id >> n;
      f.rows[id] = n;
    } else if (word == "images") {
      in >> f.images;
    }
  }
  return f;
}

}  // namespace syntune::testing
