#pragma once
// The Objective of a tuning job: the cost (cost.hpp) of a candidate controller over a
// set of scenarios (the training set, or the held-out one).
//
// Built once: per scenario, its Experiment (true plant, nominal model, scenario, run
// options), so every plant and every compiled expression exists once for the whole job.
// Per candidate: only the controller is rebuilt, from the resolved controller section
// with the candidate's values written in (load_controller); nothing else is parsed or
// compiled. Scenarios run in order, so pruning (cost.hpp) can count what the earlier
// ones cost; each is a part (parted_objective.hpp), which an MPI job runs on any rank. evaluate()
// and residuals() are const and thread-safe, and never throw.
//
// A search's objective may be given a SimulationInterrupt (the job's stop flag and deadline):
// once it fires, a simulation in flight ends within stop_check_every samples, and the
// evaluation it belonged to is reported failed and Evaluation::interrupted. That value is no
// result: every search discards it (nlopt_search.hpp, the polishes, the warm start), so no
// search, checkpoint or log sees it, and a resumed job evaluates that point again. An
// evaluation that completed is kept, even when the stop fired meanwhile.
#include <atomic>
#include <chrono>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/core/controllers/controller.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/optimisers/parted_objective.hpp"
#include "syntune/tuner/simulation_interrupt.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::tuner {

struct ScenarioRun {
  std::string name;
  double weight = 1.0;
  double cost = 0.0;
  SimulationResult result;  ///< no trace
};

class ExperimentObjective final : public optimisers::PartedObjective {
 public:
  /// @throws InputError if a scenario cannot be built.
  ExperimentObjective(const TuningSpec& spec, const std::vector<ScenarioSpec>& scenarios);

  /// From now on evaluate() and residuals() end their simulations when `interrupt` fires
  /// (see above); an empty one ends that. report() is never interrupted. Not while another
  /// thread evaluates.
  void interrupt_with(SimulationInterrupt interrupt) { interrupt_ = interrupt; }

  std::size_t dimension() const override { return spec_.space.size(); }
  const optimisers::Box& box() const override { return spec_.space.box(); }
  int simulations_per_evaluation() const override { return static_cast<int>(runs_.size()); }
  /// One scenario of z's evaluation (parted_objective.hpp): the parts are the scenarios.
  std::size_t part_count() const override { return runs_.size(); }
  optimisers::PartResult evaluate_part(std::span<const double> z, std::size_t k, double prune_above,
                                       std::span<const double> earlier) const override;
  optimisers::Evaluation combine(std::span<const optimisers::PartResult> parts,
                                 double prune_above) const override;
  std::size_t residual_count() const override { return residual_count_; }
  optimisers::Evaluation residuals(std::span<const double> z, std::span<double> r) const override;

  /// The controller of physical values `values`. @throws InputError if the loader
  /// refuses them.
  std::shared_ptr<const Controller> controller(const std::vector<double>& values) const;
  /// Every scenario run in full (no pruning) with physical values; the aggregate cost. Not
  /// interrupted by interrupt_with; `cut`, when it fires, ends the runs in flight, which then
  /// have status RunStatus::stopped (ParetoObjective's searches).
  std::vector<ScenarioRun> report(const std::vector<double>& values, double* aggregate,
                                  const SimulationInterrupt& cut = {}) const;
  std::size_t scenario_count() const { return runs_.size(); }
  const Experiment& experiment(std::size_t s) const { return runs_[s].experiment; }

 private:
  struct Built {
    ScenarioSpec spec;
    Experiment experiment;
    ResidualOptions residuals;
    std::size_t residual_size = 0;
  };

  const TuningSpec& spec_;
  std::vector<Built> runs_;
  std::vector<double> weights_;
  double total_weight_ = 0.0;
  std::vector<int> orders_;
  std::size_t residual_count_ = 0;
  SimulationInterrupt interrupt_;
};

}  // namespace syntune::tuner
