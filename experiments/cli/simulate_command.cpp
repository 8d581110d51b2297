// `syntune simulate` (simulate_command.hpp): the cost estimate, the run and its files.
#include "simulate_command.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <span>
#include <sstream>
#include <vector>

#include "cli_support.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/experiment/run_report.hpp"
#include "syntune/experiment/trace_csv.hpp"
#include "syntune/experiment/trace_plot.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/csv.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/tuner/gains_file.hpp"

namespace fs = std::filesystem;

namespace syntune::cli {

namespace {

// What an accepted experiment will cost, known before it runs: the integrator steps
// (samples x RK4 substeps; at least one adaptive step per sample) and trace.csv's size.
struct RunCost {
  long samples = 0;
  double steps = 0.0;
  long trace_rows = 0;
  std::size_t trace_columns = 0;
  double trace_bytes = 0.0;  ///< about 20 bytes a value (up to 17 digits, a comma)
};

RunCost estimate_cost(const Experiment& ex, bool trace) {
  const Scenario& sc = ex.scenario;
  RunCost c;
  c.samples = sc.sample_count();
  const bool rk4 = sc.integrator.kind == IntegratorKind::rk4;
  c.steps = static_cast<double>(c.samples) * (rk4 ? sc.integrator.substeps : 1);
  // One sample of the real run, stopped at once: simulate()'s own checks of the inputs (a
  // trace too large for memory, ...) fail here, before the output folder is touched, and
  // the trace's columns are those the simulator makes.
  RunOptions probe = ex.run_options;
  probe.record_trace = trace;
  probe.stop_check_every = 1;
  probe.stop_when = [](std::span<const PartialSums>) { return true; };
  // the loader judged the trace the file asks for (outputs.trace, outputs.plot); one that
  // only --plot asks for is judged here
  if (trace && !ex.outputs.trace && !ex.outputs.plot) {
    try {
      require_trace_fits(*ex.plant, sc, ex.run_options.trace_every);
    } catch (const InputError&) {
      throw InputError(Location(ex.source, "outputs.trace_every"),
                       std::to_string(ex.run_options.trace_every) +
                           ": the trace --plot draws from would be too large to hold in "
                           "memory; raise trace_every or drop --plot",
                       InputError::Form::equals);
    }
  }
  c.trace_columns = simulate(ex.closed_loop(), sc, probe).trace.column_count();
  if (trace) {
    const long every = std::max(1, ex.run_options.trace_every);
    c.trace_rows = (c.samples - 1) / every + 1;
    c.trace_bytes = 20.0 * static_cast<double>(c.trace_rows) * static_cast<double>(c.trace_columns);
  }
  return c;
}

std::string format_bytes(double b) {
  std::ostringstream os;
  os << std::setprecision(3);
  if (b >= 1e9) {
    os << b / 1e9 << " GB";
  } else if (b >= 1e6) {
    os << b / 1e6 << " MB";
  } else {
    os << b / 1e3 << " kB";
  }
  return os.str();
}

// A few seconds' worth of work, and a trace worth a warning.
constexpr double kLongRunSteps = 2e7;
constexpr double kLargeTraceBytes = 5e8;

void warn_if_costly(const Experiment& ex, const RunCost& c) {
  const Scenario& sc = ex.scenario;
  if (c.steps > kLongRunSteps) {
    const bool rk4 = sc.integrator.kind == IntegratorKind::rk4;
    std::cerr << "syntune: a long run: " << c.samples << " samples (scenario.horizon " << sc.horizon
              << " s / scenario.Ts " << sc.Ts << " s) x "
              << (rk4 ? std::to_string(sc.integrator.substeps) + " RK4 substep(s) = "
                      : std::string("adaptive steps: at least "))
              << std::setprecision(3) << c.steps
              << " integrator steps; shorten it with scenario.horizon, scenario.Ts"
              << (rk4 ? " or scenario.integrator.substeps" : "") << " (Ctrl-C stops it)\n";
  }
  if (c.trace_bytes > kLargeTraceBytes) {
    std::cerr << "syntune: a large trace: trace.csv about " << format_bytes(c.trace_bytes) << " ("
              << c.trace_rows << " rows x " << c.trace_columns
              << " columns), held in memory until written; thin it with outputs.trace_every or "
                 "leave it out with --no-trace\n";
  }
}

// --no-trace stands for "outputs": {"trace": false}, so that a trace that is not recorded
// is not judged (its size, at load). A plot the file asks for is drawn from the trace, so
// it is refused with --no-trace before the run. A section or key of the wrong type is left
// as it is: the file's error is still named.
nlohmann::json without_trace(nlohmann::json doc, const std::string& source) {
  if (!doc.is_object()) return doc;
  if (!doc.contains("outputs")) doc["outputs"] = nlohmann::json::object();
  nlohmann::json& outputs = doc["outputs"];
  if (!outputs.is_object()) return doc;
  if (outputs.value("plot", nlohmann::json()) == true) {
    throw InputError(Location(source, "outputs.plot"),
                     "true: a plot is drawn from the trace, which --no-trace leaves out; drop "
                     "one of them",
                     InputError::Form::equals);
  }
  if (!outputs.contains("trace") || outputs["trace"].is_boolean()) outputs["trace"] = false;
  return doc;
}

// `document` loaded as `source`; under --no-trace without its trace (without_trace), but
// echoed into metrics.json as given.
Experiment load_document(const nlohmann::json& document, const std::string& source, bool no_trace) {
  if (!no_trace) return load_experiment(document, source);
  Experiment ex = load_experiment(without_trace(document, source), source);
  ex.document = document;
  return ex;
}

// The experiment to run: the file or the embedded default, with --gains applied.
Experiment load_for_simulate(const SimulateArgs& a) {
  if (a.no_trace && a.plot)
    throw InputError("--no-trace and --plot: a plot is drawn from the trace; give one of them");
  Experiment ex;
  if (a.file.empty()) {
    ex = load_default_experiment();  // its trace is small: --no-trace lifts nothing there
  } else {
    const nlohmann::json doc = read_json_file(a.file);
    record_input_file(a.file);
    ex = load_document(doc, fs::path(a.file).filename().string(), a.no_trace);
  }
  if (!a.gains.empty()) {
    const std::string base_source =
        a.file.empty() ? ex.source : fs::path(a.file).filename().string();
    const nlohmann::json gains = read_json_file(a.gains);
    record_input_file(a.gains);
    ex = load_document(
        tuner::apply_gains(ex.document, base_source, gains, fs::path(a.gains).filename().string()),
        base_source + " with " + fs::path(a.gains).filename().string(), a.no_trace);
    // once the gains are known good: edited by hand, they replay as they are, but what the
    // file records is not theirs
    const std::vector<std::string> edited = tuner::gains_edited_since_tuned(gains);
    constexpr std::size_t kShown = 5;
    for (std::size_t i = 0; i < edited.size() && i < kShown; ++i)
      std::cerr << "warning: " << terminal_safe_line(a.gains + ": " + edited[i]) << "\n";
    if (edited.size() > kShown)
      std::cerr << "warning: " << terminal_safe_line(a.gains) << ": and " << edited.size() - kShown
                << " more values\n";
    if (!edited.empty())
      std::cerr << "warning: " << terminal_safe_line(a.gains)
                << ": its controller section differs from the tuned values it records, so its "
                   "cost and metrics are not those of this run\n";
  }
  return ex;
}

// The run, polled for Ctrl-C (stop_flag()) and, on a terminal, printing a progress line
// once it has taken 2 s. A check about every 1e4 integrator steps keeps Ctrl-C prompt.
SimulationResult run_with_progress(const Experiment& ex, bool want_trace) {
  RunOptions options = ex.run_options;
  options.record_trace = want_trace;
  const int substeps =
      ex.scenario.integrator.kind == IntegratorKind::rk4 ? ex.scenario.integrator.substeps : 16;
  options.stop_check_every = std::clamp(10000 / std::max(1, substeps), 1, 64);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool tty = stderr_is_terminal();
  double last_progress = -1.0;
  const double Ts = ex.scenario.Ts, horizon = ex.scenario.horizon;
  options.stop_when = [&](std::span<const PartialSums> partial) {
    if (stop_flag().load()) return true;
    if (!tty) return false;
    const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    if (elapsed >= 2.0 && elapsed - last_progress >= 0.25) {
      last_progress = elapsed;
      const double t = partial.empty() ? 0.0 : static_cast<double>(partial[0].samples) * Ts;
      std::cerr << "\r\033[Ksimulate: t = " << std::fixed << std::setprecision(1) << t << " / "
                << std::defaultfloat << std::setprecision(6) << horizon << " s (" << std::fixed
                << std::setprecision(0) << 100.0 * t / horizon << "%)" << std::defaultfloat
                << std::flush;
    }
    return false;
  };
  SimulationResult result = simulate(ex.closed_loop(), ex.scenario, options);
  if (last_progress >= 0) std::cerr << "\r\033[K" << std::flush;
  return result;
}

}  // namespace

CLI::App* add_simulate_subcommand(CLI::App& app, SimulateArgs& args) {
  CLI::App* cmd =
      app.add_subcommand("simulate", "simulate an experiment file; write trace.csv, metrics.json");
  cmd->add_option("file", args.file, "experiment file (JSON)");
  cmd->add_flag("--default", args.use_default,
                "run the embedded default experiment (the arm under FINTSC)");
  add_output_option(*cmd, args.out_dir);
  cmd->add_flag("--plot", args.plot, "render PNG plots with gnuplot");
  cmd->add_flag("--no-trace", args.no_trace, "do not write trace.csv");
  cmd->add_flag("-q,--quiet", args.quiet, "do not print the metrics table");
  cmd->add_option("--gains", args.gains,
                  "replace the controller section by a gains file's (syntune tune)");
  return cmd;
}

int simulate_command(const SimulateArgs& a) {
  require_file_or_default("simulate", "an experiment", a.file, a.use_default);
  install_stop_handlers();  // Ctrl-C from here on: stop the run, write nothing, exit 4
  const Experiment ex = load_for_simulate(a);
  const bool want_trace = !a.no_trace && (ex.outputs.trace || a.plot || ex.outputs.plot);
  const bool want_plot = a.plot || ex.outputs.plot;
  const fs::path out(a.out_dir);
  refuse_file_as_folder(out);
  const RunCost cost = estimate_cost(ex, want_trace);
  warn_if_costly(ex, cost);

  // Before any simulation: the folder can be written, and this run alone writes it.
  prepare_output_folder(out);
  const FolderLock lock(out);
  refuse_taken_output_names(
      out, {"metrics.json", "trace.csv", "*.png", "*.gnuplot"});  // now, not after the simulation

  SimulationResult result = run_with_progress(ex, want_trace);
  if (result.status == RunStatus::stopped) {
    std::cerr << "syntune: interrupted at t = " << result.end_time << " s of "
              << ex.scenario.horizon << " s; nothing written\n";
    return kExitInterrupted;
  }

  // A result set (metrics.json its manifest): the earlier run's files go first, then
  // trace.csv, the plots, and metrics.json LAST with the size and hash of each file, so a
  // folder with a metrics.json holds one complete run.
  ResultSet set(out, "metrics.json");
  nlohmann::json metrics = result_to_json(ex, result);
  metrics["trace"] = nullptr;
  if (want_trace) {
    const std::string csv = trace_to_csv(result.trace);
    if (!want_plot) result.trace = Trace();  // the text alone from here
    set.write("trace.csv", csv);
    metrics["trace"] = file_fingerprint("trace.csv", csv);
  }
  std::vector<fs::path> pngs;
  std::string plot_error;
  if (want_plot && !stop_flag().load()) {  // with a trace: --no-trace and a plot are refused
    try {
      pngs = plot_run(ex, result.trace, out);
    } catch (const std::exception& e) {
      plot_error = e.what();  // the results are still written; the exit status says it
    }
  }
  if (stop_flag().load()) {  // Ctrl-C while the files were written: no complete run
    std::error_code ec;
    fs::remove(out / "trace.csv", ec);
    std::cerr << "syntune: interrupted while writing the results; " << out.string()
              << " holds no complete run (no metrics.json)\n";
    return kExitInterrupted;
  }
  set.adopt_new_files();  // the plots and their gnuplot scripts
  set.finish(metrics);
  if (!a.quiet) std::cout << terminal_safe(metrics_table(ex, result));
  std::cout << "wrote " << (out / "metrics.json").string();
  if (want_trace) std::cout << ", " << (out / "trace.csv").string();
  std::cout << "\n";
  for (const fs::path& png : pngs) std::cout << "plot " << png.string() << "\n";
  if (!plot_error.empty()) {
    std::cerr << "syntune: failure: " << plot_error << "\n";
    return kExitFailure;
  }
  return result.diverged() ? kExitDiverged : 0;
}

}  // namespace syntune::cli
