// syntune — the command line: the app, one subcommand per command, the dispatch.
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
// Each command is in its own <name>_command.hpp/.cpp (fuzzy: fuzzy_commands); what they
// share (exit codes, the stop flag and its signal handlers) is in cli_support.
//
// Exit status: 0 done; 2 bad input (the message names the file and the key);
// 3 the run diverged (results are still written, status in metrics.json);
// 4 interrupted (Ctrl-C, SIGTERM): a tuning job writes the best so far, a simulation
// writes nothing; 1 any other failure (e.g. an output folder that cannot be written,
// checked before any simulation, or one that another syntune run is writing).
#include <CLI/CLI.hpp>
#include <exception>
#include <iostream>
#include <string>
#include <string_view>

#include "cli_support.hpp"
#include "compare_command.hpp"
#include "default_experiment_command.hpp"
#include "fuzzy_commands.hpp"
#include "plants_command.hpp"
#include "reproduce_command.hpp"
#include "resolve_command.hpp"
#include "simulate_command.hpp"
#include "syntune/core/errors.hpp"
#include "tune_command.hpp"
#include "validate_command.hpp"

int main(int argc, char** argv) {
  using namespace syntune;
  CLI::App app{"syntune: design and tune synergetic and sliding-mode controllers by simulation"};
  app.require_subcommand(1);
  // a command line error reads as every other error, on one line
  app.failure_message(
      [](const CLI::App*, const CLI::Error& e) { return cli::command_line_error(e.what()); });

  // The order of the subcommands is that of `syntune --help`.
  cli::SimulateArgs simulate;
  CLI::App* simulate_cmd = cli::add_simulate_subcommand(app, simulate);
  cli::TuneArgs tune;
  CLI::App* tune_cmd = cli::add_tune_subcommand(app, tune);
  cli::FuzzyArgs fuzzy;
  CLI::App* fuzzy_cmd = cli::add_fuzzy_subcommand(app, fuzzy);
  cli::ResolveArgs resolve;
  CLI::App* resolve_cmd = cli::add_resolve_subcommand(app, resolve);
  std::string validate_path;
  CLI::App* validate_cmd = cli::add_validate_subcommand(app, validate_path);
  cli::CompareArgs compare;
  CLI::App* compare_cmd = cli::add_compare_subcommand(app, compare);
  cli::ReproduceArgs reproduce;
  CLI::App* reproduce_cmd = cli::add_reproduce_subcommand(app, reproduce);
  CLI::App* plants_cmd = cli::add_plants_subcommand(app);
  CLI::App* default_experiment_cmd = cli::add_default_experiment_subcommand(app);
  cli::refuse_empty_values(app);

  // "--out=" is an empty value too
  if (const std::string_view option = cli::first_empty_equals_option(argc, argv); !option.empty()) {
    std::cerr << cli::command_line_error(std::string(option) + ": " +
                                         std::string(cli::kEmptyValueRefused));
    return cli::kExitBadInput;
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : cli::kExitBadInput;
  }

  try {
    if (simulate_cmd->parsed()) return cli::simulate_command(simulate);
    if (tune_cmd->parsed()) return cli::tune_command(tune);
    if (fuzzy_cmd->parsed()) return cli::fuzzy_command(*fuzzy_cmd, fuzzy);
    if (resolve_cmd->parsed()) return cli::resolve_command(resolve);
    if (compare_cmd->parsed()) {
      cli::install_stop_handlers();
      return cli::compare_command(compare, &cli::stop_flag());
    }
    if (reproduce_cmd->parsed()) {
      cli::install_stop_handlers();
      return cli::reproduce_command(reproduce, &cli::stop_flag());
    }
    if (validate_cmd->parsed()) return cli::validate_command(validate_path);
    if (plants_cmd->parsed()) return cli::plants_command();
    if (default_experiment_cmd->parsed()) return cli::default_experiment_command();
  } catch (const InputError& e) {
    std::cerr << "syntune: error: " << cli::terminal_safe_line(e.what()) << "\n";
    return cli::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "syntune: failure: " << cli::terminal_safe_line(e.what()) << "\n";
    return cli::kExitFailure;
  }
  return 0;
}
