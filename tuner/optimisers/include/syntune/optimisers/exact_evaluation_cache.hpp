#pragma once
// ExactEvaluationCache: an Objective that remembers every exact evaluation (status ok or
// diverged) made through it and answers a repeated point from memory, at no simulation.
//
// Why: a chain of the portfolio evaluates the warm start, then its search starts there
// (Nelder–Mead's, CRS2's and MLSL's first evaluation is their start; COBYLA's too, where
// NLopt's rescaling of x by the initial steps gives the start's bits back, which it does
// for most starts but not every one), and its polish starts at the search's best point,
// which it evaluates first again. Each repeat cost a
// full evaluation (one simulation per training scenario) of the chain's budget; through
// one cache per chain they cost none, and the budget they saved goes to further steps.
//
// It changes no decision: the objective is a pure function of (z, prune_above) (see
// objective.hpp), and a remembered exact value is what the objective returns for z with
// no prune bound; for a query with a finite bound, the exact value is an answer the
// contract allows (pruning is optional) and, for a search that prunes only where the
// exact value and the bound lead to the same step (nlopt_search.hpp), the same decision.
// A search that asks for the same points therefore takes the same path with and without
// the cache (test_optimisers.cpp, ExactEvaluationCache.*); only its simulation count, and
// hence how far its budget reaches, differs. The key is the exact bytes of z.
//
// Thread-safe: evaluate() may be called concurrently (a polish's batch of probes); two
// threads that miss on the same point both evaluate it and store the same bits.
#include <mutex>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include "syntune/optimisers/objective.hpp"

namespace syntune::optimisers {

class ExactEvaluationCache final : public ForwardingObjective {
 public:
  using ForwardingObjective::ForwardingObjective;

  /// Answers z from memory when it was evaluated exactly before (simulations = 0);
  /// otherwise evaluates it and remembers an exact answer.
  Evaluation evaluate(std::span<const double> z, double prune_above) const override;

  /// Remembers an evaluation made elsewhere (e.g. the warm start's); ignored unless exact.
  void remember(std::span<const double> z, const Evaluation& evaluation);

  /// Points remembered so far.
  std::size_t size() const;

 private:
  mutable std::mutex mutex_;
  mutable std::unordered_map<std::string, Evaluation> exact_;
};

}  // namespace syntune::optimisers
