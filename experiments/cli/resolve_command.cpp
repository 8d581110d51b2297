// `syntune resolve` (resolve_command.hpp).
#include "resolve_command.hpp"

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "syntune/experiment/experiment.hpp"

namespace syntune::cli {

CLI::App* add_resolve_subcommand(CLI::App& app, ResolveArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "resolve", "print the experiment with every default written out (each value's path)");
  cmd->add_option("file", args.file, "experiment file (JSON)");
  cmd->add_flag("--default", args.use_default, "the embedded default experiment");
  return cmd;
}

int resolve_command(const ResolveArgs& args) {
  require_file_or_default("resolve", "an experiment", args.file, args.use_default);
  const Experiment ex =
      args.file.empty() ? load_default_experiment() : load_experiment_file(args.file);
  std::cout << ex.resolved.dump(2) << "\n";
  return 0;
}

}  // namespace syntune::cli
