#pragma once
// PolishOptions: what every local polish from one point shares (the Ceres polishes,
// least_squares_polish.hpp and gradient_polish.hpp): where it starts, its budget in
// simulations, its stops, its finite-difference step and Ceres' limits.
#include <atomic>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "syntune/optimisers/nlopt_search.hpp"
#include "syntune/optimisers/objective.hpp"
#include "syntune/optimisers/stop_reason.hpp"

namespace syntune::optimisers {

struct PolishOptions {
  /// Where the polish starts; must lie in the box.
  std::vector<double> start;
  /// The start's true cost, if the caller knows it (e.g. a search's best); else the polish
  /// spends an evaluation on it.
  std::optional<double> start_cost;
  /// In simulations, ≥ 0.
  std::int64_t budget = 1000;
  /// Polled before each batch; a batch the objective cut short when one fired (an
  /// Evaluation::interrupted in it) is discarded whole, and the polish stops.
  std::optional<Clock::time_point> deadline;
  const std::atomic<bool>* stop = nullptr;
  /// Relative finite-difference step, in (0, 0.5): h_i = rel_step·max(|z_i|, 1).
  double rel_step = 1e-3;
  /// Ceres limits; the budget usually ends the solve first. ≥ 1.
  int max_iterations = 200;
  /// Relative change of the minimised function below which Ceres stops (its default,
  /// 1e-6, stops too early here). ≥ 0.
  double function_tolerance = 1e-10;
  /// Largest (projected) gradient component below which Ceres stops. ≥ 0.
  double gradient_tolerance = 1e-12;
  /// |Δx| < parameter_tolerance·(|x| + parameter_tolerance) stops Ceres. ≥ 0.
  double parameter_tolerance = 1e-10;
  std::size_t search_index = 0;
  /// Sees every evaluation the polish makes.
  EvaluationObserver observer;

  /// OwnStop::interrupted once the stop flag is set, OwnStop::deadline once the deadline
  /// has passed, else OwnStop::none.
  OwnStop fired() const;

  /// @throws std::invalid_argument naming `where` + the option and its allowed range.
  void validate_common(const Objective& objective, const std::string& where) const;
};

}  // namespace syntune::optimisers
