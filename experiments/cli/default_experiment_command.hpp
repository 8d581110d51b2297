#pragma once
// `syntune default-experiment`: prints the embedded default experiment (the arm under
// FINTSC, the document `simulate --default` runs) as JSON.
//
// Exit status: 0.
namespace CLI {
class App;
}

namespace syntune::cli {

/// Adds the `default-experiment` subcommand (no options).
CLI::App* add_default_experiment_subcommand(CLI::App& app);

int default_experiment_command();

}  // namespace syntune::cli
