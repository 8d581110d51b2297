#include "syntune/optimisers/vector_through_residuals.hpp"

#include <algorithm>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

namespace syntune::optimisers {

Evaluation VectorThroughResiduals::residuals(std::span<const double> z, std::span<double> r) const {
  // a buffer of another size (no caller that asked residual_count()): failed, as the
  // Objective contract contains what it cannot compute
  if (r.size() != residual_count())
    return {std::numeric_limits<double>::max(), EvaluationStatus::failed, 0, false};
  const VectorEvaluation v = inner_.evaluate(z);
  std::fill(r.begin(), r.end(), 0.0);
  if (v.feasible) {
    r[0] = 1.0;
    std::copy_n(v.values.begin(), std::min(v.values.size(), r.size() - 1), r.begin() + 1);
  }
  Evaluation e;
  e.cost = v.feasible ? 0.0 : v.rank;
  e.status = v.status;
  e.simulations = v.simulations;
  e.interrupted = v.interrupted;
  return e;
}

Evaluation VectorThroughResiduals::evaluate(std::span<const double> z, double) const {
  std::vector<double> r(residual_count());
  return residuals(z, r);
}

VectorFromResiduals::VectorFromResiduals(const Objective& carrier, std::size_t objective_count)
    : carrier_(carrier), objective_count_(objective_count) {
  if (carrier.residual_count() != 1 + objective_count)
    throw std::invalid_argument("VectorFromResiduals: the carrier has " +
                                std::to_string(carrier.residual_count()) + " residuals, not 1 + " +
                                std::to_string(objective_count));
}

VectorEvaluation VectorFromResiduals::evaluate(std::span<const double> z) const {
  std::vector<double> r(1 + objective_count_);
  const Evaluation e = carrier_.residuals(z, r);
  VectorEvaluation v;
  v.status = e.status;
  v.simulations = e.simulations;
  v.interrupted = e.interrupted;
  v.feasible = !e.interrupted && r[0] == 1.0;
  if (v.feasible)
    v.values.assign(r.begin() + 1, r.end());
  else
    v.rank = e.cost;
  return v;
}

}  // namespace syntune::optimisers
