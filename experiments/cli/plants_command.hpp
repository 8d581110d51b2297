#pragma once
// `syntune plants`: lists the built-in plants (PlantRegistry::builtin()), each with its
// parameters, their default values, units and descriptions.
//
// Exit status: 0.
namespace CLI {
class App;
}

namespace syntune::cli {

/// Adds the `plants` subcommand (no options).
CLI::App* add_plants_subcommand(CLI::App& app);

int plants_command();

}  // namespace syntune::cli
