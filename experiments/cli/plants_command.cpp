// `syntune plants` (plants_command.hpp).
#include "plants_command.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

#include "syntune/plants/plant_registry.hpp"

namespace syntune::cli {

CLI::App* add_plants_subcommand(CLI::App& app) {
  return app.add_subcommand("plants",
                            "list the built-in plants and their parameters, and the expression "
                            "plant");
}

int plants_command() {
  for (const PlantFactory& f : PlantRegistry::builtin().all()) {
    std::cout << f.type << ": " << f.description << "\n";
    const ParameterTable parameters = f.default_parameters();
    for (const Parameter& p : parameters.entries()) {
      std::cout << "  " << p.name << " = " << p.value << " " << p.unit << "  (" << p.description
                << ")\n";
    }
  }
  std::cout << "expression: a plant the experiment file describes (plant.channels: each\n"
               "  channel's f and b as expressions of t, its states and plant.parameters; see\n"
               "  README, \"A new plant, from JSON to tuned gains\")\n";
  return 0;
}

}  // namespace syntune::cli
