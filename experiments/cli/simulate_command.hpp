#pragma once
// `syntune simulate [FILE.json | --default] [-o DIR] [--plot] [--no-trace] [-q]
//                   [--gains GAINS.json]`
//
// Runs one experiment (with --gains: its controller section replaced by a gains file's)
// and writes trace.csv, the plots, then metrics.json last, with trace.csv's size and hash.
// Before any simulation it warns of a long run or a large trace and checks that the
// output folder can be written and that no other syntune run is writing it.
//
// Exit status: 0 done; 2 bad input (InputError, thrown to main); 3 the run diverged
// (results still written); 4 interrupted (nothing written); 1 a plot failed.
#include <string>

namespace CLI {
class App;
}

namespace syntune::cli {

struct SimulateArgs {
  std::string file;
  bool use_default = false;
  std::string out_dir = "out";
  bool plot = false;
  bool no_trace = false;
  bool quiet = false;
  std::string gains;
};

/// Adds the `simulate` subcommand, its options bound to `args`.
CLI::App* add_simulate_subcommand(CLI::App& app, SimulateArgs& args);

/// Runs the experiment; installs the stop handlers first.
int simulate_command(const SimulateArgs& args);

}  // namespace syntune::cli
