#pragma once
// LeastSquaresPolish: a local Gauss–Newton polish of a point with Ceres 2.1 on the
// objective's residual form, min Σ r(z)² over the box (objective.residuals()).
//
// Algorithmic choices:
//  - Levenberg–Marquardt trust region, dense QR, ONE parameter block of size p bounded by
//    the box (Problem::SetParameterLowerBound/UpperBound). Ceres runs single-threaded
//    (num_threads = 1) and silent (logging_type SILENT, nothing on stdout); the
//    parallelism is in the Jacobian.
//  - Our own ceres::CostFunction (residual count = objective.residual_count()). Its
//    Jacobian is by finite differences with step h_i = rel_step·max(|z_i|, 1):
//      central      (r(z+h e_i) − r(z−h e_i)) / 2h                    when z ± h fits,
//      one-sided    (−3r(z) + 4r(z+h e_i) − r(z+2h e_i)) / 2h         near the lower bound
//                   (mirrored near the upper one), second order like the central one;
//      shrunk       the one-sided formula with h = (room on the wider side)/2 when the
//                   box is narrower than that; a zero column when it has no width.
//    (The coefficients are those of the parabola through the three points actually
//    taken, after rounding.) The 2p probes, and the centre unless Ceres has just
//    evaluated it, go to the backend as ONE residuals() batch, so they run concurrently;
//    a Jacobian Ceres asks for twice at the same point is not recomputed. A probe whose
//    run failed drops its column to first order (secant to the centre); a failed centre
//    makes Evaluate return false (Ceres then shrinks the trust region).
//  - Active set: a coordinate ON a bound whose gradient component points out of the box
//    gets a zero Jacobian column, so the LM step is the reduced Gauss–Newton step in the
//    free coordinates. Ceres alone projects the full step onto the box, which stalls
//    short of the minimum when an active bound couples to free coordinates.
//  - Budget in simulations, counting every residual call (centre and probes) and the
//    final true-cost evaluation(s), which are reserved first. A ceres::IterationCallback
//    ends the solve (SOLVER_TERMINATE_SUCCESSFULLY: Ceres keeps its current point) when
//    the rest cannot pay for another iteration (one trial point plus 2p probes), at the
//    deadline, when the stop flag is set, or after an exception. Evaluate polls the same
//    conditions: it then refuses a trial point (returns false) and, for the Jacobian at
//    a point Ceres has just accepted, hands back the last Jacobian instead of failing
//    (a failed Jacobian would make Ceres discard its progress); the callback stops the
//    solve right after. Should Ceres still fail, its lowest-Σr² point is kept.
//  - The least-squares surrogate is not the cost: after Ceres returns, the TRUE cost of
//    its final point is evaluated (backend.evaluate, no pruning), and the result is that
//    point only if its true cost is strictly lower than the start's true cost; otherwise
//    the start is returned. The start's true cost is given by the caller (start_cost) or
//    evaluated in the same batch. Once the stop flag or the deadline fired, that batch is
//    not run: the best is then the lowest true cost already evaluated. Every residual call
//    also returns its point's true cost, so a centre or a Jacobian probe whose true cost is
//    lower still than that result is returned instead (best_from_probe): the polish's best
//    is the lowest true cost of everything it evaluated, the figure a progress line shows.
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

/// PolishOptions (polish_options.hpp); function_tolerance is on ½Σr², the gradient on it
/// projected on the box.
struct LeastSquaresPolishOptions : PolishOptions {
  /// @throws std::invalid_argument naming the option and its allowed range, or if the
  ///         objective has no residual form.
  void validate(const Objective& objective) const;
};

struct LeastSquaresPolishResult : SearchOutcome {
  // SearchOutcome: algorithm "ceres_lm"; best_z/best_cost are the start, the final point
  // or a point a residual call evaluated, whichever has the lowest TRUE cost; history holds
  // the start's true cost at 0 simulations and each lower one at the end. stop_reason: "budget",
  // "deadline", "interrupted", "error: …", "start failed" (no residuals there), "converged",
  // "iteration limit" or "Ceres failure: …".
  std::vector<double> start_z;
  double start_cost = INFINITY;  ///< true cost at the start
  std::vector<double> final_z;   ///< Ceres' final point
  double final_cost = INFINITY;  ///< its true cost
  bool improved = false;         ///< final_cost < start_cost, best_z = final_z
  /// A residual call's point (a centre or a probe) had the lowest true cost: best_z.
  bool best_from_probe = false;
  std::string termination_type;  ///< ceres::TerminationTypeToString
  std::string message;           ///< Ceres' summary message
  int iterations = 0;            ///< successful + unsuccessful Ceres steps
  /// Best surrogate Σr² at the Jacobian centres against simulations (not the cost).
  std::vector<HistoryPoint> surrogate_history;
};

/// Runs the polish on the calling thread.
/// @throws std::invalid_argument from options.validate().
LeastSquaresPolishResult run_least_squares_polish(const Objective& objective,
                                                  EvaluationBackend& backend,
                                                  const LeastSquaresPolishOptions& options);

}  // namespace syntune::optimisers
