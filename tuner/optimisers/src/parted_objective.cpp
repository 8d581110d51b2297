#include "syntune/optimisers/parted_objective.hpp"

#include <vector>

namespace syntune::optimisers {

Evaluation PartedObjective::evaluate(std::span<const double> z, double prune_above) const {
  std::vector<PartResult> parts;
  std::vector<double> earlier;
  for (std::size_t k = 0; k < part_count(); ++k) {
    parts.push_back(evaluate_part(z, k, prune_above, earlier));
    if (ends_evaluation(parts.back().status)) break;
    earlier.push_back(parts.back().cost);
  }
  return combine(parts, prune_above);
}

}  // namespace syntune::optimisers
