#pragma once
// Gains files ("syntune_gains": 1): what a tuning job exports, and what
// `syntune simulate BASE.json --gains gains.json` and a warm start read back.
//
// {
//   "syntune_gains": 1, "syntune_version": "0.1.0",
//   "plant_type": "robot2dof", "controller_type": "fintsc", "channels": 2,
//   "controller": {...},      // the whole controller section: every tuned and fixed value
//   "parameters": [{"path", "value", "start", "min", "max", "scale"}],
//   "cost": {"training", "holdout", "start_training", "start_holdout"},
//   "scenarios": [{"name", "set", "weight", "cost", "status", "end_time", "metrics"}],
//   "nominal": {"status", "end_time", "channels": [...]},   // the nominal run's metrics
//   "optimiser": {...stages and their results...}, "seed", "evaluations",
//   "base_experiment": {"source", "document"}, "tuning_file": {"source", "document"}
// }
//
// The schema is experiments/schema/gains.schema.json. Replaying is exact: the controller
// section is written with round-trip precision, so the same closed loop is rebuilt bit
// for bit.
#include <string>

#include <nlohmann/json.hpp>

#include "syntune/plants/plant_registry.hpp"

namespace syntune::tuner {

constexpr int kGainsFormat = 1;

/// Checks a gains document's version and shape. @throws InputError naming `source`.
void validate_gains(const nlohmann::json& gains, const std::string& source);

/// `experiment` (a document) with its controller section replaced by the gains'.
/// Refuses gains of another plant type, controller type or channel count, and of an
/// unknown version. @throws InputError naming both files.
/// `plants` names the plant types `experiment` may use.
nlohmann::json apply_gains(const nlohmann::json& experiment, const std::string& experiment_source,
                           const nlohmann::json& gains, const std::string& gains_source,
                           const PlantRegistry& plants = PlantRegistry::builtin());

}  // namespace syntune::tuner
