#pragma once
// The evaluator interface of a multi-objective search: what NSGA-II (nsga2_search.hpp)
// sees of a tuning problem with 2 or 3 objectives.
//
// A VectorObjective maps a point z of its box (internal coordinates, as Objective's) to
// either a feasible vector of objective values f(z) (all finite, each to be minimised) or
// an infeasible verdict with a finite rank (lower: less infeasible, e.g. a smaller
// requirement violation or a longer survival before divergence). Every feasible point
// beats every infeasible one.
//
// Contract: evaluate() is const, thread-safe, never throws, and is a pure function of z. (One
// exception, as Objective's: an objective may end its simulations once the search's stop flag
// or deadline fired, e.g. ParetoObjective::interrupt_with, and says so:
// VectorEvaluation::interrupted. NSGA-II and its polish discard such an evaluation.)
#include <cstddef>
#include <span>

#include "syntune/optimisers/objective.hpp"
#include "syntune/optimisers/pareto_front.hpp"

namespace syntune::optimisers {

struct VectorEvaluation {
  ObjectiveVector values;  ///< objective_count() finite values; meaningful when feasible
  bool feasible = false;
  double rank = 0.0;  ///< infeasible only: finite and ≥ 0, lower is better
  EvaluationStatus status = EvaluationStatus::ok;
  int simulations = 0;
  /// Cut short because the asking search's stop flag or deadline fired: no values at all
  /// (not feasible, status failed). No archive or front holds it.
  bool interrupted = false;
};

class VectorObjective {
 public:
  virtual ~VectorObjective() = default;
  virtual std::size_t dimension() const = 0;
  virtual const Box& box() const = 0;
  virtual std::size_t objective_count() const = 0;
  virtual int simulations_per_evaluation() const = 0;
  virtual VectorEvaluation evaluate(std::span<const double> z) const = 0;
};

}  // namespace syntune::optimisers
