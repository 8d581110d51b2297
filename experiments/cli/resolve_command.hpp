#pragma once
// `syntune resolve [FILE.json | --default]`: prints the experiment with every default
// written out (Experiment::resolved), each value at its path.
//
// Exit status: 0 done; 2 bad input (InputError, thrown to main).
#include <string>

namespace CLI {
class App;
}

namespace syntune::cli {

struct ResolveArgs {
  std::string file;
  bool use_default = false;
};

/// Adds the `resolve` subcommand, its options bound to `args`.
CLI::App* add_resolve_subcommand(CLI::App& app, ResolveArgs& args);

int resolve_command(const ResolveArgs& args);

}  // namespace syntune::cli
