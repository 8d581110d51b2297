// syntune — the command line.
//
//   syntune simulate [FILE.json | --default] [-o DIR] [--plot] [--gains GAINS.json]
//   syntune tune [FILE.json | --default] [-o DIR] [--budget N] [--time S] [--threads N]
//                [--seed S] [--resume DIR]     tune gains; writes gains.json and a report
//   syntune fuzzy eval FILE.json --e 0.1 --de 0.2    firing intervals, yl, yr, µ per reducer
//   syntune fuzzy surface FILE.json [--plot]         µ(|e|, |ė|) for IT2 and type-1, MFs
//   syntune resolve FILE.json       the experiment with every default written out
//   syntune validate FILE.json      every problem of an experiment/tuning/gains file
//   syntune plants                  list the built-in plants and their parameters
//   syntune default-experiment      print the embedded default experiment
//
// Exit status: 0 done; 2 bad input (the message names the file and the key);
// 3 the run diverged (results are still written, status in metrics.json);
// 4 a tuning job was interrupted (Ctrl-C, SIGTERM): the best so far is written;
// 1 any other failure (e.g. an output folder that cannot be written).
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <atomic>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>

#include "fuzzy_commands.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/experiment/json_reader.hpp"
#include "syntune/experiment/report.hpp"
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

int run_simulate(const SimulateArgs& a) {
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
  RunOptions options = ex.run_options;
  options.record_trace = want_trace;
  const SimulationResult result = simulate(ex.closed_loop(), ex.scenario, options);

  fs::create_directories(out);
  if (want_trace) write_file_atomically(out / "trace.csv", trace_to_csv(result.trace));
  write_file_atomically(out / "metrics.json", result_to_json(ex, result).dump(2) + "\n");
  if (!a.quiet) std::cout << metrics_table(ex, result);
  std::cout << "wrote " << (out / "metrics.json").string();
  if (want_trace) std::cout << ", " << (out / "trace.csv").string();
  std::cout << "\n";
  if (want_plot) {
    for (const fs::path& png : plot_run(ex, out / "trace.csv", out)) {
      std::cout << "plot " << png.string() << "\n";
    }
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
