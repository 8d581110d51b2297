// `syntune resolve` (resolve_command.hpp).
#include "resolve_command.hpp"

#include <CLI/CLI.hpp>
#include <iostream>
#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"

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
  if (!args.file.empty()) {
    // resolve reads experiments: a tuning, gains, comparison or reproduction file is told
    // so by name, not refused over its first key
    const nlohmann::json doc = read_json_file(args.file);
    record_input_file(args.file);
    for (const char* key : {"syntune_tuning", "syntune_gains", "syntune_compare",
                            "syntune_reproduce", "syntune_checkpoint"}) {
      if (doc.is_object() && doc.contains(key)) {
        throw InputError(Location(args.file, key),
                         std::string("this is not an experiment file: resolve prints the "
                                     "experiments that the other formats name (resolve their "
                                     "experiment files, or use validate)"));
      }
    }
  }
  const Experiment ex =
      args.file.empty() ? load_default_experiment() : load_experiment_file(args.file);
  std::cout << ex.resolved.dump(2) << "\n";
  return 0;
}

}  // namespace syntune::cli
