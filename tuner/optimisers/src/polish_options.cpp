#include "syntune/optimisers/polish_options.hpp"

#include <stdexcept>

namespace syntune::optimisers {

OwnStop PolishOptions::fired() const {
  return outside_stop(stop, deadline);
}

void PolishOptions::validate_common(const Objective& objective, const std::string& where) const {
  const Box& box = objective.box();
  if (objective.dimension() == 0 || box.size() != objective.dimension() ||
      box.upper.size() != box.size())
    throw std::invalid_argument(where + "objective box does not match its dimension");
  if (objective.simulations_per_evaluation() < 1)
    throw std::invalid_argument(where + "objective.simulations_per_evaluation() must be ≥ 1");
  if (start.size() != box.size())
    throw std::invalid_argument(where + "start has " + std::to_string(start.size()) +
                                " coordinates, the box " + std::to_string(box.size()));
  for (std::size_t i = 0; i < box.size(); ++i)
    if (!(start[i] >= box.lower[i] && start[i] <= box.upper[i]))
      throw std::invalid_argument(where + "start[" + std::to_string(i) +
                                  "] = " + std::to_string(start[i]) + " is outside the box");
  if (start_cost && !std::isfinite(*start_cost))
    throw std::invalid_argument(where + "start_cost = " + std::to_string(*start_cost) +
                                " must be finite (an objective's costs are)");
  if (budget < 0)
    throw std::invalid_argument(where + "budget = " + std::to_string(budget) + " must be ≥ 0");
  if (!(rel_step > 0.0 && rel_step < 0.5))
    throw std::invalid_argument(where + "rel_step = " + std::to_string(rel_step) +
                                " is outside the allowed range (0, 0.5)");
  if (max_iterations < 1)
    throw std::invalid_argument(where + "max_iterations = " + std::to_string(max_iterations) +
                                " must be ≥ 1");
  if (!(function_tolerance >= 0.0) || !(gradient_tolerance >= 0.0) || !(parameter_tolerance >= 0.0))
    throw std::invalid_argument(where + "tolerances must be ≥ 0");
}

}  // namespace syntune::optimisers
