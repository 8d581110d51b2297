#pragma once
// What a run's figures look like to its user: metrics.json and the printed table. (Its
// trace file is trace_csv.hpp, its plots trace_plot.hpp.) The files themselves are written
// atomically (syntune/io/atomic_file.hpp), so an interrupted or failed run never leaves a
// half-written file in place of a user's.
#include <string>

#include <nlohmann/json.hpp>

#include "syntune/core/simulator.hpp"
#include "syntune/experiment/experiment.hpp"

namespace syntune {

/// The result as JSON: status, end time, reason, per-channel metrics (NaN → null),
/// events, and the experiment document that produced it.
nlohmann::json result_to_json(const Experiment& experiment, const SimulationResult& result);

/// A fixed-width table of the per-channel metrics, for the terminal.
std::string metrics_table(const Experiment& experiment, const SimulationResult& result);

}  // namespace syntune
