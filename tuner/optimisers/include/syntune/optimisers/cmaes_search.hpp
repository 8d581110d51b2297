#pragma once
// CmaesSearch: pagmo2's CMA-ES (Hansen's (µ/µ_w, λ)-CMA-ES, "The CMA evolution strategy: a
// comparing review", 2006) run on an Objective under the contract of run_nlopt_search
// (nlopt_search.hpp), which runs it for the algorithm name kCmaesAlgorithm.
//
//   population λ   options.population, or 4 + ⌊3 ln p⌋ (at least 5: pagmo's least)
//   first sample   the start (the box centre without one), then λ − 1 points uniform in the
//                  box, drawn from the search's seed; the mean starts at their best
//   step size      σ0 = 0.25: a quarter of each coordinate's range (pagmo scales the first
//                  covariance by the box's widths)
//   bounds         enforced (a sample outside the box is moved onto it)
//   generations    until the budget, the stop or the deadline ends the search (it is global:
//                  no tolerance test unless global_tolerances, then xtol_rel and ftol_rel
//                  as pagmo's absolute xtol and ftol)
//
// As an NLopt search, every evaluation goes through the backend one point at a time (pagmo
// 2.18's CMA-ES takes no batch evaluator), the budget counts simulations actually run, the
// search keeps its own best and history, the observer sees every evaluation in order, and
// the stop, the deadline, an interrupted evaluation and an exception end it with the best
// so far and the reason in stop_reason. No evaluation is pruned: CMA-ES ranks every
// sample, so a bound would change its path. The result is a function of the options and the
// seed alone (search_seed), whatever the thread count.
#include "syntune/optimisers/nlopt_search.hpp"

namespace syntune::optimisers {

inline constexpr const char* kCmaesAlgorithm = "PAGMO_CMAES";

/// λ for p coordinates: 4 + ⌊3 ln p⌋, at least 5.
int cmaes_population(std::size_t p);

/// Runs CMA-ES on the calling thread; `options` validated by the caller (run_nlopt_search).
NloptSearchResult run_cmaes_search(const Objective& objective, EvaluationBackend& backend,
                                   const NloptSearchOptions& options);

}  // namespace syntune::optimisers
