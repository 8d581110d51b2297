#pragma once
// A VectorObjective carried through an evaluator made for scalar objectives (MpiObjective,
// whose work items and answers are Objective calls): on the far side VectorThroughResiduals
// answers residuals() with one VectorEvaluation written into an Evaluation and its residual
// vector; on the near side VectorFromResiduals reads it back.
//
//   Evaluation   cost: 0 for a feasible point, else its rank; status, simulations and
//                interrupted: the VectorEvaluation's
//   residuals    1 + objective_count() doubles: 1 for a feasible point (else 0), then its
//                values (0 for an infeasible one)
//
// Doubles pass through unchanged, so the decoded evaluation is the encoded one bit for bit.
// The carrier's residuals are no least-squares form of a cost: it is for a transport, never
// for a search. An answer the transport made itself (a call cut before it went out:
// Evaluation::interrupted with zero residuals; a far side that threw: status failed) decodes
// as interrupted, or as infeasible and failed with the answer's cost as its rank.
#include <cstddef>
#include <span>

#include "syntune/optimisers/objective.hpp"
#include "syntune/optimisers/vector_objective.hpp"

namespace syntune::optimisers {

class VectorThroughResiduals final : public Objective {
 public:
  explicit VectorThroughResiduals(const VectorObjective& inner) : inner_(inner) {}
  std::size_t dimension() const override { return inner_.dimension(); }
  const Box& box() const override { return inner_.box(); }
  int simulations_per_evaluation() const override { return inner_.simulations_per_evaluation(); }
  std::size_t residual_count() const override { return 1 + inner_.objective_count(); }
  /// The Evaluation residuals() returns (prune_above is ignored: a vector is never pruned).
  Evaluation evaluate(std::span<const double> z, double prune_above) const override;
  Evaluation residuals(std::span<const double> z, std::span<double> r) const override;

 private:
  const VectorObjective& inner_;
};

class VectorFromResiduals final : public VectorObjective {
 public:
  /// `carrier`: an Objective whose residuals() are a VectorThroughResiduals' over a copy of
  /// the objective with `objective_count` objectives (e.g. an MpiObjective over workers that
  /// serve one). @throws std::invalid_argument if its residual count is not 1 + objective_count.
  VectorFromResiduals(const Objective& carrier, std::size_t objective_count);
  std::size_t dimension() const override { return carrier_.dimension(); }
  const Box& box() const override { return carrier_.box(); }
  std::size_t objective_count() const override { return objective_count_; }
  int simulations_per_evaluation() const override { return carrier_.simulations_per_evaluation(); }
  VectorEvaluation evaluate(std::span<const double> z) const override;

 private:
  const Objective& carrier_;
  std::size_t objective_count_;
};

}  // namespace syntune::optimisers
