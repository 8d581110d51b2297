#pragma once
// `syntune compare FILE.json [-o DIR] [--budget N] [--seeds K] [--threads N] [--smoke]
//                            [--no-plot]`
//
// Tunes every variant of a comparison file (tuner/comparison.hpp) with seeds 1..K, evaluates
// every tuned controller on the comparison's held-out scenarios, and writes report.html,
// report.md, summary.csv, runs.csv, pairwise.csv, the plots, and runs/<variant>/seed<k>/
// (one tuning job's folder each). Prints the headline table and the verdict.
//
// --smoke: the file's "smoke" settings (default horizon 1 s, budget 20, 2 seeds), the CI
// check that a comparison runs end to end; --budget and --seeds still override them.
//
// Exit status: 0 done; 2 bad input (InputError, thrown to main); 4 interrupted (Ctrl-C:
// the report covers the runs that finished).
#include <atomic>
#include <optional>
#include <string>

namespace CLI {
class App;
}

namespace syntune::cli {

struct CompareArgs {
  std::string file;
  std::string out_dir = "out-compare";
  std::optional<long> budget;
  std::optional<int> seeds;
  std::optional<int> threads;
  bool smoke = false;
  bool no_plot = false;
  std::string backend = "local";  ///< local | mpi (where the tuning runs evaluate)
};

/// Adds the `compare` subcommand, its options bound to `args`.
CLI::App* add_compare_subcommand(CLI::App& app, CompareArgs& args);

/// Runs the comparison. @throws InputError for bad input (exit 2 in main).
/// @return 0 when done, 4 when `*stop` became true before the end.
int compare_command(const CompareArgs& args, const std::atomic<bool>* stop);

}  // namespace syntune::cli
