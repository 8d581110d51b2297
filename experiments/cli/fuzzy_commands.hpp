#pragma once
// `syntune fuzzy eval` and `syntune fuzzy surface`: inspect a µ fuzzy system.
#include <string>

namespace CLI {
class App;
}

namespace syntune::cli {

struct FuzzyArgs {
  std::string file;  ///< an experiment file (controller.mu) or a bare "mu" object
  int channel = 1;   ///< which channel's mu, when mu is a per-channel array
  double e = 0.0;    ///< |e| for eval
  double de = 0.0;   ///< |ė| for eval
  std::string out_dir = "out-fuzzy";
  int grid = 41;  ///< surface points per axis
  bool plot = false;
};

/// Adds the `fuzzy` subcommand and its `eval` and `surface` subcommands, their options
/// bound to `args`. @return the `fuzzy` subcommand.
CLI::App* add_fuzzy_subcommand(CLI::App& app, FuzzyArgs& args);

/// Runs `eval` or `surface`, whichever `fuzzy` (add_fuzzy_subcommand's) got.
int fuzzy_command(const CLI::App& fuzzy, const FuzzyArgs& args);

int fuzzy_eval(const FuzzyArgs& args);
int fuzzy_surface(const FuzzyArgs& args);

}  // namespace syntune::cli
