// syntune — the command line.
//
//   syntune simulate [FILE.json | --default] [-o DIR] [--plot]
//   syntune fuzzy eval FILE.json --e 0.1 --de 0.2    firing intervals, yl, yr, µ per reducer
//   syntune fuzzy surface FILE.json [--plot]         µ(|e|, |ė|) for IT2 and type-1, MFs
//   syntune resolve FILE.json       the experiment with every default written out
//   syntune plants                  list the built-in plants and their parameters
//   syntune default-experiment      print the embedded default experiment
//
// Exit status: 0 done; 2 bad input (the message names the file and the key);
// 3 the run diverged (results are still written, status in metrics.json);
// 1 any other failure (e.g. an output folder that cannot be written).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <iostream>
#include <nlohmann/json.hpp>

#include "fuzzy_commands.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/experiment/report.hpp"
#include "syntune/plants/plant_registry.hpp"

namespace fs = std::filesystem;
using namespace syntune;

namespace {

constexpr int kExitFailure = 1;
constexpr int kExitBadInput = 2;
constexpr int kExitDiverged = 3;

struct SimulateArgs {
  std::string file;
  bool use_default = false;
  std::string out_dir = "out";
  bool plot = false;
  bool no_trace = false;
  bool quiet = false;
};

int run_simulate(const SimulateArgs& a) {
  Experiment ex = a.file.empty() ? load_default_experiment() : load_experiment_file(a.file);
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
