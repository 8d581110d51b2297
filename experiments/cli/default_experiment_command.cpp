// `syntune default-experiment` (default_experiment_command.hpp).
#include "default_experiment_command.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

#include "syntune/experiment/experiment.hpp"

namespace syntune::cli {

CLI::App* add_default_experiment_subcommand(CLI::App& app) {
  return app.add_subcommand("default-experiment", "print the embedded default experiment (JSON)");
}

int default_experiment_command() {
  std::cout << default_experiment_json();
  return 0;
}

}  // namespace syntune::cli
