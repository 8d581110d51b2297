#pragma once
// What a Pareto job (pareto_job.hpp) found, as values: the front on the training set, the
// same points on the held-out set, the hypervolumes and the knee. summary.json and the
// printed report are made from it at the edge.
//
// The front is sorted by the first objective, then the next. The held-out front is the
// subset of front points that stay feasible on the held-out set and that no other such
// point dominates there; its hypervolume is that of their held-out values.
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/optimisers/pareto_front.hpp"
#include "syntune/tuner/objective_spec.hpp"
#include "syntune/tuner/tuning_summary.hpp"

namespace syntune::tuner {

struct ParetoPoint {
  std::vector<double> values;  ///< physical, one per parameter
  optimisers::ObjectiveVector training;
  /// on the held-out set; empty when the job has none or the point is infeasible there
  optimisers::ObjectiveVector holdout;
  bool on_holdout_front = false;
  long evaluation = 0;  ///< its row in evaluations.csv (0-based)
  int generation = 0;
  int polish = 0;  ///< 0: found by NSGA-II; k: by the k-th polish (nsga2_search.hpp)
};

struct ParetoSummary {
  std::string name;
  TuningOutcome outcome = TuningOutcome::completed;
  std::string stop;  ///< why NSGA-II stopped (stop_reason.hpp's words)
  std::vector<ObjectiveSpec> objectives;
  std::vector<TunedValue> parameters;  ///< start, bounds; `tuned` is the knee's value
  optimisers::ObjectiveVector start_training, start_holdout;  ///< empty: infeasible there
  std::vector<ParetoPoint> front;
  std::size_t knee = 0;  ///< index in front (when not empty)
  bool reference_given = false;
  optimisers::ObjectiveVector reference, holdout_reference;
  double hypervolume = 0.0;
  double holdout_hypervolume = NAN;  ///< NaN without a held-out set
  std::size_t holdout_front_size = 0;
  std::size_t training_scenarios = 0, holdout_scenarios = 0;
  int population = 0, generations = 0, threads = 1;
  int polishes = 0;             ///< polish searches run
  double front_polish = 0.0;    ///< the budget's share for them (the file's setting)
  long polish_simulations = 0;  ///< what they ran: the budget NSGA-II left
  long evaluations = 0, infeasible = 0, simulations = 0, budget = 0;
  /// Calls a resumed job answered from its checkpoint (a repeated point counts again; their
  /// simulations, as recorded, are in `simulations`).
  long replayed_from_checkpoint = 0;
  std::uint64_t seed = 1;
  double seconds = 0.0;
  std::vector<std::string> warnings;
  bool plotted = false;  ///< pareto.png was drawn

  /// The printed summary: the objectives, the front (at most 15 rows, evenly spread, the
  /// knee among them), the hypervolumes, the knee's gains and the warnings.
  std::string brief_report() const;
};

/// summary.json's document (without its "files" list).
nlohmann::json pareto_summary_json(const ParetoSummary& summary);

/// What each objective is, in words: "mean over the scenarios of rmse_e[1] + rmse_e[2]".
std::string objective_definition(const ObjectiveSpec& objective);

}  // namespace syntune::tuner
