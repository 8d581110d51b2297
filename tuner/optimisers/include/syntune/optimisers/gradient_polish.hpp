#pragma once
// GradientPolish: a local polish of a point with Ceres 2.1's L-BFGS
// (ceres::GradientProblemSolver) on the TRUE cost, min f(z) over the box, with its
// gradient by finite differences.
//
// Why: a tuning cost is a sum of RMSEs (plus effort and requirement terms), not a sum
// of squares, so a Gauss–Newton polish on the residuals (least_squares_polish.hpp)
// minimises another function. L-BFGS needs only f and ∇f, and every probe it pays for
// is a point of the cost itself.
//
// Algorithmic choices:
//  - The box by a change of variable: z_i = l_i + (u_i − l_i)·(1 − cos y_i)/2, y_i
//    free, so every point Ceres tries lies in the box (Ceres' gradient solver has no
//    bounds). ∂f/∂y_i = ∂f/∂z_i · (u_i − l_i)·sin(y_i)/2: a coordinate that starts ON a
//    bound (or in a box of no width) stays there.
//  - ∇f in z by the stencils of finite_difference.hpp (central, one-sided near a bound,
//    step h_i = rel_step·max(|z_i|, 1)). A point is evaluated alone first; only a point
//    Ceres may accept gets its 2p probes, as ONE batch, so they run concurrently. A probe
//    whose run failed or diverged drops its coordinate to the one-sided secant on the
//    other side: the gradient does not see across a divergence cliff. Where the cost then
//    falls towards the failed probe, that gradient component is set to 0 (the cliff is
//    held like a bound, and the step goes along it).
//  - Trials of the line search (Wolfe, Ceres' default for L-BFGS): a trial whose run
//    failed or diverged, or whose cost is not below the current iterate's, fails the
//    sufficient-decrease condition whatever its gradient. It is refused without probes
//    (Ceres is told it could not be evaluated). While bracketing, Ceres then shortens its
//    step (it steps back from a cliff); while zooming, Ceres 2.1 ends the solve
//    ("Numerical failure in line search"), so the polish stops there with what it has.
//    (Answering such a trial with a high value and a secant gradient instead keeps the
//    solve going, but Wolfe's curvature condition then cannot be met on the slope up to a
//    cliff, and each iteration spends dozens of gradients: measured worse.) A line search
//    that ends where it began is reported as "line search found no lower point".
//  - Budget in simulations, counting every evaluation. A ceres::IterationCallback ends
//    the solve when the rest cannot pay for another gradient (2p probes and a trial),
//    at the deadline, when the stop flag is set, or after an exception; Evaluate polls
//    the same conditions and then refuses the point.
//  - The result is the lowest TRUE cost of everything evaluated (the start, centres,
//    probes): never worse than the start, and the figure a progress line shows. No
//    surrogate, so no final re-evaluation.
#include <atomic>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "syntune/optimisers/evaluation_backend.hpp"
#include "syntune/optimisers/nlopt_search.hpp"
#include "syntune/optimisers/objective.hpp"
#include "syntune/optimisers/polish_options.hpp"

namespace syntune::optimisers {

/// PolishOptions (polish_options.hpp); function_tolerance is on the cost, the gradient and
/// parameter tolerances on y (see above).
struct GradientPolishOptions : PolishOptions {
  /// @throws std::invalid_argument naming the option and its allowed range.
  void validate(const Objective& objective) const;
};

struct GradientPolishResult : SearchOutcome {
  // SearchOutcome: algorithm "ceres_lbfgs"; best_z/best_cost the lowest true cost
  // evaluated (the start's if nothing was lower); history its improvements. stop_reason:
  // "budget", "deadline", "interrupted", "error: …", "start failed", "start diverged",
  // "converged", "iteration limit", "line search found no lower point" or "Ceres failure: …".
  std::vector<double> start_z;
  double start_cost = INFINITY;
  bool improved = false;  ///< best_cost < start_cost
  std::string termination_type;
  std::string message;
  int iterations = 0;  ///< Ceres iterations after the first evaluation
  int gradients = 0;   ///< gradient batches paid for
  /// Trials answered without probes: their run failed or diverged, or they were not
  /// below the iterate (one evaluation each).
  int refused_trials = 0;
};

/// Runs the polish on the calling thread.
/// @throws std::invalid_argument from options.validate().
GradientPolishResult run_gradient_polish(const Objective& objective, EvaluationBackend& backend,
                                         const GradientPolishOptions& options);

}  // namespace syntune::optimisers
