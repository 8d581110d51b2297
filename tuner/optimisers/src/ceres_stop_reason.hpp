#pragma once
// How a Ceres solve's end reads as a search's StopReason (stop_reason.hpp), for the Ceres
// polishes' Solver::Summary and GradientProblemSolver::Summary alike. Private to the
// optimiser library.
#include <ceres/types.h>

#include "syntune/optimisers/stop_reason.hpp"

namespace syntune::optimisers::detail {

template <class CeresSummary>
StopReason ceres_stop_reason(const CeresSummary& summary) {
  using Kind = StopReason::Kind;
  switch (summary.termination_type) {
    case ceres::CONVERGENCE:
      return StopReason::of(Kind::converged, "converged");
    case ceres::NO_CONVERGENCE:
      return StopReason::of(Kind::limit, "iteration limit");
    case ceres::USER_SUCCESS:
    case ceres::USER_FAILURE:
      return StopReason::of(Kind::limit, "user stop");
    default:
      break;
  }
  return StopReason::of(Kind::failed, "Ceres failure: " + summary.message);
}

}  // namespace syntune::optimisers::detail
