// syntune — the command line.
//
//   syntune simulate [FILE.json | --default] [-o DIR] [--plot] [--gains GAINS.json]
//   syntune tune [FILE.json | --default] [-o DIR] [--budget N] [--time S] [--threads N]
//                [--seed S] [--resume DIR]     tune gains; writes gains.json and a report
//   syntune fuzzy eval FILE.json --e 0.1 --de 0.2    firing intervals, yl, yr, µ per reducer
//   syntune fuzzy surface FILE.json [--plot]         µ(|e|, |ė|) for IT2 and type-1, MFs
//   syntune compare FILE.json [-o DIR] [--budget N] [--seeds K] [--threads N] [--smoke]
//                                   tune every variant alike, report on held-out scenarios
//   syntune reproduce [NAME | all] [-o DIR] [--retune] [--smoke]
//                                   the paper's tables and figures, with a claims list
//   syntune resolve FILE.json       the experiment with every default written out
//   syntune validate FILE.json      every problem of an experiment/tuning/gains file
//   syntune plants                  list the built-in plants and their parameters
//   syntune default-experiment      print the embedded default experiment
//
// Exit status: 0 done; 2 bad input (the message names the file and the key);
// 3 the run diverged (results are still written, status in metrics.json);
// 4 interrupted (Ctrl-C, SIGTERM): a tuning job writes the best so far, a simulation
// writes nothing; 1 any other failure (e.g. an output folder that cannot be written,
// checked before any simulation, or one that another syntune run is writing).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <span>
#include <sstream>
#include <vector>

#include "compare_command.hpp"
#include "fuzzy_commands.hpp"
#include "reproduce_command.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/experiment/run_report.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/plants/plant_registry.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"
#include "validate_command.hpp"

namespace fs = std::filesystem;
using namespace syntune;

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitDiverged = 3;
constexpr int kExitInterrupted = 4;

// Set by SIGINT/SIGTERM; a tuning job polls it. A second signal ends the process at once
// (SA_RESETHAND restores the default action).
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int) {
  g_stop.store(true);
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
}

struct SimulateArgs {
  std::string file;
  bool use_default = false;
  std::string out_dir = "out";
  bool plot = false;
  bool no_trace = false;
  bool quiet = false;
  std::string gains;
};

struct TuneArgs {
  std::string file;
  bool use_default = false;
  std::string out_dir = "out";
  std::optional<long> budget;
  std::optional<double> time_limit;
  std::optional<int> threads;
  std::optional<long> seed;
  std::string resume;
  bool no_plot = false;
};

std::string format_seconds(double s) {
  std::ostringstream os;
  if (!std::isfinite(s) || s < 0) return "-";
  if (s < 60) {
    os << std::fixed << std::setprecision(0) << s << " s";
  } else {
    os << static_cast<long>(s) / 60 << " min " << static_cast<long>(s) % 60 << " s";
  }
  return os.str();
}

int run_tune(const TuneArgs& a) {
  using namespace syntune::tuner;
  TuningSpec spec = a.file.empty() ? load_default_tuning() : load_tuning_file(a.file);
  if (a.budget) {
    if (*a.budget < 1) throw InputError("--budget " + std::to_string(*a.budget) + ": must be >= 1");
    spec.optimiser.budget = *a.budget;
  }
  if (a.time_limit) {
    if (!(*a.time_limit >= 0)) throw InputError("--time: must be >= 0 (0: no limit)");
    spec.optimiser.time_limit = *a.time_limit;
  }
  if (a.threads) {
    if (*a.threads < 0 || *a.threads > 1024) throw InputError("--threads: must be in [0, 1024]");
    spec.optimiser.threads = *a.threads;
  }
  if (a.seed) {
    if (*a.seed < 0) throw InputError("--seed: must be >= 0");
    spec.optimiser.seed = static_cast<std::uint64_t>(*a.seed);
  }
  TuningJobOptions options;
  options.out_dir = a.out_dir;
  if (!a.resume.empty()) {
    options.resume_dir = a.resume;
    if (a.out_dir == "out") options.out_dir = a.resume;
  }
  options.stop = &g_stop;
  options.plots = !a.no_plot;
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  double last_plain = -1e9;
  options.progress = [&](const TuningProgress& p) {
    const double rate = p.elapsed > 0 ? p.simulations / p.elapsed : 0.0;
    const double eta = rate > 0 ? (p.budget - p.simulations) / rate : NAN;
    std::ostringstream line;
    line << "tune [" << p.stage << "] " << p.simulations << "/" << p.budget << " simulations";
    if (std::isfinite(p.best_cost)) line << ", best " << std::setprecision(6) << p.best_cost;
    line << ", " << std::fixed << std::setprecision(1) << rate << "/s";
    if (p.stage != "report") line << ", ETA " << format_seconds(eta);
    if (tty) {
      const int width = 20;
      const int done =
          p.budget > 0 ? static_cast<int>(width * std::min(1.0, double(p.simulations) / p.budget))
                       : 0;
      std::cerr << "\r\033[K[" << std::string(done, '#') << std::string(width - done, '.') << "] "
                << line.str() << std::flush;
      if (p.stage == "report") std::cerr << "\n";
    } else if (p.elapsed - last_plain >= 5.0 || p.stage == "report") {
      last_plain = p.elapsed;
      std::cerr << line.str() << "\n";
    }
  };
  install_stop_handlers();
  const TuningJobResult r = run_tuning_job(spec, options);
  std::cout << r.report;
  std::cout << "wrote " << (fs::path(options.out_dir) / "gains.json").string() << ", "
            << "tuned_experiment.json, base_experiment.json, evaluations.csv, summary.json\n";
  if (r.outcome == TuningOutcome::interrupted) {
    std::cerr << "syntune: interrupted; the best so far is written. Continue with: syntune tune "
              << (a.file.empty() ? std::string("--default") : a.file) << " --resume "
              << options.out_dir.string() << "\n";
    return kExitInterrupted;
  }
  return 0;
}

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
  c.samples = std::max<long>(1, std::lround(std::ceil(sc.horizon / sc.Ts - 1e-9)));
  const bool rk4 = sc.integrator.kind == IntegratorKind::rk4;
  c.steps = static_cast<double>(c.samples) * (rk4 ? sc.integrator.substeps : 1);
  // One sample of the real run, stopped at once: simulate()'s own checks of the inputs (a
  // trace too large for memory, ...) fail here, before the output folder is touched, and
  // the trace's columns are those the simulator makes.
  RunOptions probe = ex.run_options;
  probe.record_trace = trace;
  probe.stop_check_every = 1;
  probe.stop_when = [](std::span<const PartialSums>) { return true; };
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

int run_simulate(const SimulateArgs& a) {
  install_stop_handlers();  // Ctrl-C from here on: stop the run, write nothing, exit 4
  Experiment ex = a.file.empty() ? load_default_experiment() : load_experiment_file(a.file);
  if (!a.gains.empty()) {
    const std::string base_source =
        a.file.empty() ? ex.source : fs::path(a.file).filename().string();
    const nlohmann::json gains = read_json_file(a.gains);
    ex = load_experiment(
        tuner::apply_gains(ex.document, base_source, gains, fs::path(a.gains).filename().string()),
        base_source + " with " + fs::path(a.gains).filename().string());
  }
  const bool want_trace = !a.no_trace && (ex.outputs.trace || a.plot || ex.outputs.plot);
  const bool want_plot = a.plot || ex.outputs.plot;
  const fs::path out(a.out_dir);
  if (fs::exists(out) && !fs::is_directory(out)) {
    throw InputError("-o " + a.out_dir + ": exists and is not a folder");
  }
  const RunCost cost = estimate_cost(ex, want_trace);
  warn_if_costly(ex, cost);

  // Before any simulation: the folder can be written, and this run alone writes it.
  prepare_output_folder(out);
  const FolderLock lock(out);

  RunOptions options = ex.run_options;
  options.record_trace = want_trace;
  // Polled during the run: Ctrl-C (g_stop) and, on a terminal, a progress line once the
  // run has taken 2 s. A check about every 1e4 integrator steps keeps Ctrl-C prompt.
  const int substeps =
      ex.scenario.integrator.kind == IntegratorKind::rk4 ? ex.scenario.integrator.substeps : 16;
  options.stop_check_every = std::clamp(10000 / std::max(1, substeps), 1, 64);
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  double last_progress = -1.0;
  const double Ts = ex.scenario.Ts, horizon = ex.scenario.horizon;
  options.stop_when = [&](std::span<const PartialSums> partial) {
    if (g_stop.load()) return true;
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
  if (result.status == RunStatus::stopped) {
    std::cerr << "syntune: interrupted at t = " << result.end_time << " s of " << horizon
              << " s; nothing written\n";
    return kExitInterrupted;
  }

  // trace.csv, then the plots, then metrics.json LAST with the trace's size and hash: a
  // folder whose metrics.json exists and matches its trace.csv holds one complete run.
  nlohmann::json metrics = result_to_json(ex, result);
  metrics["trace"] = nullptr;
  if (want_trace) {
    const std::string csv = trace_to_csv(result.trace);
    result.trace = Trace();  // the text alone from here
    write_file_atomically(out / "trace.csv", csv);
    metrics["trace"] = file_fingerprint("trace.csv", csv);
  }
  std::vector<fs::path> pngs;
  std::string plot_error;
  if (want_plot) {
    try {
      pngs = plot_run(ex, out / "trace.csv", out);
    } catch (const std::exception& e) {
      plot_error = e.what();  // the results are still written; the exit status says it
    }
  }
  write_file_atomically(out / "metrics.json", metrics.dump(2) + "\n");
  if (!a.quiet) std::cout << metrics_table(ex, result);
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

int run_plants() {
  for (const PlantFactory& f : PlantRegistry::builtin().all()) {
    std::cout << f.type << ": " << f.description << "\n";
    const ParameterTable parameters = f.default_parameters();
    for (const Parameter& p : parameters.entries()) {
      std::cout << "  " << p.name << " = " << p.value << " " << p.unit << "  (" << p.description
                << ")\n";
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"syntune: design and tune synergetic and sliding-mode controllers by simulation"};
  app.require_subcommand(1);

  SimulateArgs sim;
  CLI::App* simulate_cmd =
      app.add_subcommand("simulate", "simulate an experiment file; write trace.csv, metrics.json");
  simulate_cmd->add_option("file", sim.file, "experiment file (JSON)");
  simulate_cmd->add_flag("--default", sim.use_default,
                         "run the embedded default experiment (the arm under FINTSC)");
  simulate_cmd->add_option("-o,--out", sim.out_dir, "output folder")->capture_default_str();
  simulate_cmd->add_flag("--plot", sim.plot, "render PNG plots with gnuplot");
  simulate_cmd->add_flag("--no-trace", sim.no_trace, "do not write trace.csv");
  simulate_cmd->add_flag("-q,--quiet", sim.quiet, "do not print the metrics table");
  simulate_cmd->add_option("--gains", sim.gains,
                           "replace the controller section by a gains file's (syntune tune)");

  TuneArgs tune;
  CLI::App* tune_cmd = app.add_subcommand(
      "tune", "tune a controller's gains (a tuning file); write gains.json and a report");
  tune_cmd->add_option("file", tune.file, "tuning file (JSON, \"syntune_tuning\": 1)");
  tune_cmd->add_flag("--default", tune.use_default,
                     "the embedded default job (experiments/robot2dof/tune_fintsc.json)");
  tune_cmd->add_option("-o,--out", tune.out_dir, "output folder")->capture_default_str();
  tune_cmd->add_option("--budget", tune.budget, "evaluation budget, in simulations");
  tune_cmd->add_option("--time", tune.time_limit, "wall-time limit, s (0: none)");
  tune_cmd->add_option("--threads", tune.threads, "worker threads (0: every core)");
  tune_cmd->add_option("--seed", tune.seed, "job seed");
  tune_cmd->add_option("--resume", tune.resume, "continue the interrupted job of this folder");
  tune_cmd->add_flag("--no-plot", tune.no_plot, "do not render PNGs");

  cli::FuzzyArgs fz;
  CLI::App* fuzzy_cmd = app.add_subcommand("fuzzy", "inspect a fuzzy mu schedule");
  fuzzy_cmd->require_subcommand(1);
  CLI::App* eval_cmd = fuzzy_cmd->add_subcommand(
      "eval", "print each rule's firing interval, yl, yr and mu for every type reducer");
  CLI::App* surface_cmd = fuzzy_cmd->add_subcommand(
      "surface", "write mu(|e|, |de|) for IT2 and type-1; --plot for PNGs");
  for (CLI::App* cmd : {eval_cmd, surface_cmd}) {
    cmd->add_option("file", fz.file, "experiment file with a fuzzy controller.mu, or a mu object")
        ->required();
    cmd->add_option("--channel", fz.channel, "channel whose mu to use (per-channel mu arrays)")
        ->capture_default_str();
  }
  eval_cmd->add_option("--e", fz.e, "|e|, in the channel's output units")->capture_default_str();
  eval_cmd->add_option("--de", fz.de, "|de|, in output units per second")->capture_default_str();
  surface_cmd->add_option("-o,--out", fz.out_dir, "output folder")->capture_default_str();
  surface_cmd->add_option("--grid", fz.grid, "points per axis")->capture_default_str();
  surface_cmd->add_flag("--plot", fz.plot, "render PNGs with gnuplot");

  std::string resolve_file;
  bool resolve_default = false;
  CLI::App* resolve_cmd = app.add_subcommand(
      "resolve", "print the experiment with every default written out (each value's path)");
  resolve_cmd->add_option("file", resolve_file, "experiment file (JSON)");
  resolve_cmd->add_flag("--default", resolve_default, "the embedded default experiment");

  std::string validate_path;
  CLI::App* validate_cmd = app.add_subcommand(
      "validate", "check an experiment, tuning, gains or comparison file without running it");
  validate_cmd->add_option("file", validate_path, "the file (JSON)")->required();

  cli::CompareArgs compare;
  cli::add_compare_subcommand(app, compare);
  cli::ReproduceArgs reproduce;
  cli::add_reproduce_subcommand(app, reproduce);

  app.add_subcommand("plants", "list the built-in plants and their parameters");
  app.add_subcommand("default-experiment", "print the embedded default experiment (JSON)");

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : kExitBadInput;
  }

  try {
    if (app.got_subcommand("simulate")) {
      if (sim.use_default == !sim.file.empty()) {
        throw InputError("simulate: give either an experiment FILE or --default");
      }
      return run_simulate(sim);
    }
    if (app.got_subcommand("tune")) {
      if (tune.use_default == !tune.file.empty()) {
        throw InputError("tune: give either a tuning FILE or --default");
      }
      return run_tune(tune);
    }
    if (app.got_subcommand("fuzzy")) {
      return eval_cmd->parsed() ? cli::fuzzy_eval(fz) : cli::fuzzy_surface(fz);
    }
    if (app.got_subcommand("resolve")) {
      if (resolve_default == !resolve_file.empty()) {
        throw InputError("resolve: give either an experiment FILE or --default");
      }
      const Experiment ex =
          resolve_file.empty() ? load_default_experiment() : load_experiment_file(resolve_file);
      std::cout << ex.resolved.dump(2) << "\n";
      return 0;
    }
    if (app.got_subcommand("compare")) {
      install_stop_handlers();
      return cli::compare_command(compare, &g_stop);
    }
    if (app.got_subcommand("reproduce")) {
      install_stop_handlers();
      return cli::reproduce_command(reproduce, &g_stop);
    }
    if (app.got_subcommand("validate"))
      return cli::validate_file(validate_path, std::cout, std::cerr);
    if (app.got_subcommand("plants")) return run_plants();
    if (app.got_subcommand("default-experiment")) {
      std::cout << default_experiment_json();
      return 0;
    }
  } catch (const InputError& e) {
    std::cerr << "syntune: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "syntune: failure: " << e.what() << "\n";
    return kExitFailure;
  }
  return 0;
}
