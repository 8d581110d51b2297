#pragma once
// `syntune reproduce [NAME | all] [-o DIR] [--retune] [--smoke] [--threads N] [--no-plot]
//                    [--dir FOLDER]`
//
// Runs the paper's results (experiments/paper/NAME.json, "syntune_reproduce": 1; `all` or
// no NAME: every file of the folder) with the paper's printed gains and with the gains
// tuned by syntune (shipped under experiments/paper/gains/), and writes report.html,
// report.md, one CSV per table, claims.csv, the plots (plots/) and their data (data/).
// Prints the claims with their verdicts and the wall time.
//
// NAME may also be a path to a reproduction file. --retune runs the tuning files of the
// gains used (gains/tune_NAME.json) again, into DIR/retune/, and uses their gains.
// --smoke: every run cut to the file's smoke horizon (default 1 s), the CI check.
//
// Exit status: 0 done (a diverged run is a result, reported, not a failure); 2 bad input
// (InputError, thrown to main); 4 interrupted.
#include <atomic>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace syntune::cli {

struct ReproduceArgs {
  std::string name = "all";
  std::string out_dir = "out-reproduce";
  std::string folder;  ///< empty: the source tree's experiments/paper (compiled in)
  bool retune = false;
  bool smoke = false;
  bool no_plot = false;
  std::string backend = "local";  ///< local | mpi (the re-tuning jobs' evaluations)
  std::optional<int> threads;
};

/// Adds the `reproduce` subcommand, its options bound to `args`.
CLI::App* add_reproduce_subcommand(CLI::App& app, ReproduceArgs& args);

/// @throws InputError for bad input (exit 2 in main). @return 0 done, 4 interrupted.
int reproduce_command(const ReproduceArgs& args, const std::atomic<bool>* stop);

}  // namespace syntune::cli
