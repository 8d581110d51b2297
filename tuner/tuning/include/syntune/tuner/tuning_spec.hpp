#pragma once
// A tuning file ("syntune_tuning": 1) turned into a tuning problem.
//
// {
//   "syntune_tuning": 1, "name": "arm-fintsc", "description": "...",
//   "experiment": "fintsc.json",            // a path (relative to this file) or an inline document
//   "experiment_patch": {...},              // optional JSON merge patch (RFC 7386) on it
//   "parameters": [{"path": "controller.c1", "min": 0, "max": 50, "scale": "linear",
//                   "start": 11}, ...]   |  "default",
//   "scenarios": [{"name": "nominal", "weight": 1}, {"name": "zeta5", "weight": 1,
//                  "disturbance": {"type": "switched_sine", "zeta": 5}, "mismatch": {"m2": 1.2},
//                  "fuzzy_input_noise": {"amplitude": [0.05, 0.1]}, "seed": 2}],
//   "holdout":   [...same form: evaluated and reported for the final gains, never optimised on],
//   "cost": {"channels": {"rmse_e": 1} | [{...per channel}], "effort": 0, "total_variation": 0,
//            "max_u": {"limit": 50, "weight": 0}, "aggregate": "mean" | "max" | "cvar",
//            "cvar_alpha": 0.2, "divergence_penalty": 1000},
//   "optimiser": {"pipeline": "portfolio" | "single", "algorithm": "GN_DIRECT_L" (single),
//                 "global": ["GN_DIRECT_L", ...], "seeds_per_algorithm": 1,
//                 "global_share": 0.7, "race_share": 0.5, "polish_candidates": 2, "budget": 400,
//                 "time_limit": 0, "seed": 1, "threads": 0, "pruning": true},
//   "warm_start": "gains.json"              // optional: start from a gains file's values
//   "objectives": [...]                     // optional: 2 or 3 objectives make it a Pareto
//                                           // job (objective_spec.hpp, pareto_job.hpp);
//                                           // the optimiser is then "pipeline": "nsga2"
//                                           // with "population", "front_polish", budget,
//                                           // seed, threads, time_limit
// }
//
// A scenario entry's keys other than name and weight are a merge patch on the base
// experiment's `scenario` section (mismatch included). Every key has a default; unknown
// keys, wrong types and values out of range are InputErrors naming the file and key.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/experiment/experiment.hpp"
#include "syntune/optimisers/portfolio.hpp"
#include "syntune/plants/plant_registry.hpp"
#include "syntune/tuner/cost.hpp"
#include "syntune/tuner/objective_spec.hpp"
#include "syntune/tuner/parameter_space.hpp"

namespace syntune::tuner {

struct ScenarioSpec {
  std::string name;
  double weight = 1.0;
  nlohmann::json patch = nlohmann::json::object();  ///< merge patch on `scenario`
  std::size_t entry = 0;                            ///< its entry in the file's list (messages)
  long draw = 0;  ///< 1 … count for a Monte-Carlo draw (monte_carlo.hpp), else 0
};

/// The portfolio options a tuning file starts from: the library's (portfolio.hpp) with a
/// budget of 400 simulations and seed 1.
optimisers::PortfolioOptions tuning_portfolio_defaults();

/// The tuning file's "optimiser" section. The portfolio's options are the portfolio's own
/// struct, filled from the file (global → global_algorithms, seeds_per_algorithm,
/// global_share, race_share, polish_candidates → polish_count, budget, seed, pruning); the
/// job adds the start, the stop flag, the deadline and its observer. The single pipeline
/// runs `algorithm` with the same budget, seed and pruning.
struct OptimiserSpec {
  std::string pipeline = "portfolio";     ///< portfolio | single | nsga2 (with objectives)
  std::string algorithm = "GN_DIRECT_L";  ///< for single
  optimisers::PortfolioOptions portfolio = tuning_portfolio_defaults();
  double time_limit = 0.0;    ///< s of wall time, 0 for none
  int threads = 0;            ///< 0: every core
  int population = 0;         ///< nsga2: N (nsga2_search.hpp), 0: from the budget
  double front_polish = 0.2;  ///< nsga2: the budget's share for the front's polish
};

struct TuningSpec {
  std::string source;  ///< the tuning file's name, for messages
  std::string name;
  std::string description;
  nlohmann::json document;  ///< the tuning file as read
  nlohmann::json base;      ///< the base experiment document, patch applied
  nlohmann::json resolved;  ///< its resolved form (per-channel gains expanded as tuned)
  std::string base_source;  ///< where the base came from (file name or "inline")
  int channels = 0;
  ParameterSpace space;
  std::vector<ScenarioSpec> scenarios;
  std::vector<ScenarioSpec> holdout;
  CostSpec cost;
  /// 2 or 3 for a Pareto job (pareto_job.hpp), else empty
  std::vector<ObjectiveSpec> objectives;
  OptimiserSpec optimiser;
  std::optional<std::vector<double>> warm_start;  ///< physical values, one per parameter
  /// The plant types the experiments may use; null: PlantRegistry::builtin().
  std::shared_ptr<const PlantRegistry> plants;

  const PlantRegistry& plant_registry() const {
    return plants ? *plants : PlantRegistry::builtin();
  }
  /// An experiment document of this job (a scenario's, or one with candidate values)
  /// loaded with the job's plant registry.
  Experiment load(const nlohmann::json& experiment, const std::string& source) const;

  /// The base document with `scenario` patched: the experiment of one scenario.
  nlohmann::json scenario_document(const ScenarioSpec& s) const;
  /// The resolved base with the tuned controller values (physical) written in.
  nlohmann::json experiment_with(const std::vector<double>& values) const;
};

/// `directory` resolves a relative "experiment" path; `plants` (null: the built-in
/// registry) names the plant types the experiment may use.
/// @throws InputError (file, key, allowed range) for any invalid content.
TuningSpec load_tuning(const nlohmann::json& document, const std::string& source,
                       const std::filesystem::path& directory,
                       std::shared_ptr<const PlantRegistry> plants = nullptr);
TuningSpec load_tuning_file(const std::filesystem::path& path,
                            std::shared_ptr<const PlantRegistry> plants = nullptr);

/// The embedded default tuning job (experiments/robot2dof/tune_fintsc.json, compiled
/// in, with its base experiment inlined).
TuningSpec load_default_tuning();

}  // namespace syntune::tuner
