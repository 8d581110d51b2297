#pragma once
// Where evaluations run. Optimisers hand every evaluation to a backend, never call the
// Objective themselves, so that a backend on a distributed engine can be added without
// touching them. LocalBackend (local_backend.hpp) runs a batch on this machine's TBB
// worker threads.
//
// Contract: out[i] belongs to points[i] whatever the scheduling; a backend never
// reorders or merges results, so a search that submits the same batches gets the same
// answers with any number of threads.
#include <span>
#include <vector>

#include "syntune/optimisers/objective.hpp"

namespace syntune::optimisers {

class EvaluationBackend {
 public:
  virtual ~EvaluationBackend() = default;
  /// Cost of every point, each with the same prune bound.
  virtual void evaluate(const Objective& objective, std::span<const std::vector<double>> points,
                        double prune_above, std::span<Evaluation> out) = 0;
  /// Residual vectors of every point; residuals[i] is resized to residual_count().
  virtual void residuals(const Objective& objective, std::span<const std::vector<double>> points,
                         std::vector<std::vector<double>>& residuals,
                         std::span<Evaluation> out) = 0;
};

}  // namespace syntune::optimisers
