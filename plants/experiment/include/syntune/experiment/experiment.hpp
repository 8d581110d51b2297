#pragma once
// An experiment file (JSON) turned into the objects of a simulation.
//
// {
//   "name": "robot2dof-fintsc",  "description": "…",
//   "plant": {"type": "robot2dof", "parameters": {"m2": 0.8}, "initial_state": [0.6, 0.2, 0, 0],
//             "limits": {"input_min": -50, "input_max": 50, "state_bound": [..],
//             "input_hard_bound": 1e6}},
//   "controller": {"type": "fintsc", "c1": 11, "c2": 10.1, "alpha1": 1.1064, "nu_over_rho": 1.2,
//                  "eta_d": 0, "epsilon_s": 1e-6, "mu": {"type": "manual", "value": 0.002}},
//   "scenario": {"horizon": 20, "Ts": 0.001, "mode": "sampled",
//                "integrator": {"type": "rk4", "substeps": 1},
//                "reference": {"offset": 0, "sines": [{"amplitude": 1, "frequency": 1}]},
//                "disturbance": {"type": "switched_sine", "zeta": 1, "frequency": 3, "t_on": 5},
//                "measurement_noise": {"amplitude": 0.0}, "mismatch": {"m2": 1.2}, "seed": 1},
//   "outputs": {"trace": true, "trace_every": 1, "plot": false,
//               "convergence_band": 0.01, "chatter_cutoff_hz": 10, "chatter_from": 0}
// }
//
// Every key is optional and takes the default documented in README.md; a gain given
// as a number applies to every channel, as an array it is per channel. Unknown keys,
// wrong types and out-of-range values are InputErrors naming the file and the key.
#include <filesystem>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include "syntune/core/controllers/controller.hpp"
#include "syntune/core/plant.hpp"
#include "syntune/core/simulator.hpp"
#include "syntune/plants/plant_registry.hpp"

namespace syntune {

struct OutputOptions {
  bool trace = true;
  bool plot = false;
};

struct Experiment {
  std::string source;  ///< file name (for messages)
  std::string name;
  std::string description;
  std::shared_ptr<const Plant> plant;  ///< true dynamics
  std::shared_ptr<const Plant> model;  ///< nominal, seen by the controller
  std::shared_ptr<const Controller> controller;
  PlantLimits limits;
  Scenario scenario;
  RunOptions run_options;
  OutputOptions outputs;
  nlohmann::json document;  ///< the parsed file, echoed into metrics.json
  /// The document with every default written out (`syntune resolve`): each value in
  /// effect has a path here. Loading it gives the same experiment.
  nlohmann::json resolved;

  ClosedLoop closed_loop() const { return {plant.get(), model.get(), controller.get(), limits}; }
};

/// `plants` names the plant types the file may use ("plant.type"); "expression" (a plant
/// written in the file) is always there.
/// @throws InputError (file, key, allowed range) for any invalid content.
Experiment load_experiment(const nlohmann::json& document, const std::string& source,
                           const PlantRegistry& plants = PlantRegistry::builtin());
/// @throws InputError if the file cannot be read or parsed, or its content is invalid.
Experiment load_experiment_file(const std::filesystem::path& path,
                                const PlantRegistry& plants = PlantRegistry::builtin());

/// The embedded default experiment: the paper's arm under FINTSC with a manual µ
/// (the content of experiments/robot2dof/fintsc.json, compiled in).
const char* default_experiment_json();
Experiment load_default_experiment();

/// The controller section alone, for channels of the given relative degrees.
std::shared_ptr<const Controller> load_controller(class JsonObject& section,
                                                  const std::vector<int>& orders);

}  // namespace syntune
