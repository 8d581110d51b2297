#pragma once
// The VectorObjective of a Pareto job: a tuning spec's objectives (objective_spec.hpp) of a
// candidate controller over a set of scenarios (the training set, or the held-out one).
//
// Each evaluation runs every scenario in full (no pruning: there is no single bound to prune
// against). Feasible: no scenario diverged, every hard requirement holds on every scenario;
// its values are f_k as objective_spec.hpp defines them. Otherwise the rank is the
// candidate's feasibility-first cost (cost.hpp: completed but infeasible < diverged <
// failed), and a candidate whose controller cannot be built or whose run throws is failed.
// A feasible value that is not finite, or above 1e100, makes the candidate failed too.
//
// A search's objective may be given a SimulationInterrupt (experiment_objective.hpp): once it
// fires, evaluate()'s simulations in flight end, and the evaluation is
// VectorEvaluation::interrupted, which NSGA-II and its polish discard. values_of() is never
// interrupted.
#include <optional>
#include <vector>

#include "syntune/optimisers/vector_objective.hpp"
#include "syntune/tuner/experiment_objective.hpp"

namespace syntune::tuner {

/// A candidate's objective values on one scenario set, with what decided its feasibility.
struct ObjectiveValues {
  optimisers::VectorEvaluation evaluation;
  std::vector<ScenarioRun> runs;  ///< every scenario (empty if the controller was refused)
};

class ParetoObjective final : public optimisers::VectorObjective {
 public:
  /// @throws InputError if a scenario cannot be built.
  ParetoObjective(const TuningSpec& spec, const std::vector<ScenarioSpec>& scenarios);

  std::size_t dimension() const override { return scenarios_.dimension(); }
  const optimisers::Box& box() const override { return scenarios_.box(); }
  std::size_t objective_count() const override { return spec_.objectives.size(); }
  int simulations_per_evaluation() const override {
    return scenarios_.simulations_per_evaluation();
  }
  optimisers::VectorEvaluation evaluate(std::span<const double> z) const override;

  /// From now on evaluate() ends its simulations when `interrupt` fires (see above); an empty
  /// one ends that. Not while another thread evaluates.
  void interrupt_with(SimulationInterrupt interrupt) { interrupt_ = interrupt; }

  /// The same for physical values, with the runs kept (reports, gains files); never
  /// interrupted.
  ObjectiveValues values_of(const std::vector<double>& values) const {
    return values_of(values, {});
  }

 private:
  ObjectiveValues values_of(const std::vector<double>& values,
                            const SimulationInterrupt& cut) const;

  const TuningSpec& spec_;
  ExperimentObjective scenarios_;
  SimulationInterrupt interrupt_;
};

}  // namespace syntune::tuner
