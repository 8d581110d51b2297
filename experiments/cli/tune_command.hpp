#pragma once
// `syntune tune [FILE.json | --default] [-o DIR] [--budget N] [--time S] [--threads N]
//               [--seed S] [--resume DIR] [--no-plot]`
//
// Runs a tuning job (tuner/tuning_job.hpp) and writes gains.json, tuned_experiment.json,
// base_experiment.json, evaluations.csv and summary.json; prints the report. Progress goes
// to stderr: a redrawn bar on a terminal, otherwise a line every 5 s.
//
// Exit status: 0 done; 2 bad input (InputError, thrown to main); 4 interrupted (Ctrl-C:
// the best so far is written, and the message says how to resume).
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace syntune::cli {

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
  std::string backend = "local";  ///< local | mpi
};

/// Adds the `tune` subcommand, its options bound to `args`.
CLI::App* add_tune_subcommand(CLI::App& app, TuneArgs& args);

/// Runs the tuning job; installs the stop handlers before it starts.
int tune_command(const TuneArgs& args);

}  // namespace syntune::cli
