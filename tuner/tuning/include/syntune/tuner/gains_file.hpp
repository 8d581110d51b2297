#pragma once
// Gains files ("syntune_gains": 1): what a tuning job exports, and what
// `syntune simulate BASE.json --gains gains.json` and a warm start read back.
//
// {
//   "syntune_gains": 1, "syntune_version": "0.1.0",
//   "plant_type": "robot2dof", "controller_type": "fintsc", "channels": 2,
//   "plant_equations": "9f86d081884c7d65",   // expression plants only (see below)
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
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/plants/plant_registry.hpp"

namespace syntune::tuner {

constexpr int kGainsFormat = 1;

/// Every JSON plant has type "expression": gains tuned for one would replay on another.
/// The identity of an expression plant is the FNV-1a hash of its equations (each
/// channel's f, b, order, output, input and states) and its parameter names, from the
/// resolved plant section; the parameter values may differ (a mismatch study). Empty for
/// a built-in plant, whose type names it.
std::string expression_plant_identity(const nlohmann::json& resolved_plant);

/// Checks a gains document's version and shape. @throws InputError naming `source`.
void validate_gains(const nlohmann::json& gains, const std::string& source);

/// `experiment` (a document) with its controller section replaced by the gains'.
/// Refuses gains of another plant type, controller type or channel count, of another
/// expression plant (plant_equations), and of an unknown version. @throws InputError
/// naming both files.
/// `plants` names the plant types `experiment` may use.
nlohmann::json apply_gains(const nlohmann::json& experiment, const std::string& experiment_source,
                           const nlohmann::json& gains, const std::string& gains_source,
                           const PlantRegistry& plants = PlantRegistry::builtin());

/// The tuned values of `gains` (its "parameters" list, as `syntune tune` writes it) that
/// its controller section no longer holds: the section was edited after tuning, so the
/// cost and metrics the file records are not those of the gains it applies. One line per
/// value, "controller.c1 = 12, tuned 8.27 (parameters[0])"; empty when every value agrees,
/// and for a file without such a list.
std::vector<std::string> gains_edited_since_tuned(const nlohmann::json& gains);

}  // namespace syntune::tuner
