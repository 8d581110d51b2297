#pragma once
// PartedObjective: an Objective whose evaluation is, by construction, parts evaluated in
// order and then combined (a tuning objective's scenarios: one simulation each, then the
// weighted mean, max or CVaR of their costs).
//
//   evaluate(z, b) = combine([part(z, 0, b, []), part(z, 1, b, [c0]), ...], b)
//
// Part k sees the costs of parts 0 .. k-1 (pruning stops a simulation once the cost so
// far proves z worse than b); evaluation stops after a part that was stopped, refused
// (z cannot be built) or threw. With b = +inf no part depends on another, so a distributed
// evaluator (MpiObjective) may compute them all at once on different ranks and combine
// them in order: the same bits as evaluate(), since evaluate() is this composition.
#include <cmath>
#include <cstddef>
#include <span>

#include "syntune/optimisers/objective.hpp"

namespace syntune::optimisers {

enum class PartStatus {
  completed,   ///< cost is the part's
  diverged,    ///< cost is the part's penalised cost
  stopped,     ///< pruned: cost is a lower bound; no later part runs
  refused,     ///< z cannot be evaluated at all (no simulation ran); no later part runs
  threw,       ///< the part's computation failed; no later part runs
  interrupted  ///< cut short by the search's stop (Evaluation::interrupted); no later part runs
};

struct PartResult {
  double cost = 0.0;
  PartStatus status = PartStatus::completed;
  /// What combine() needs beyond the cost: a tuning job's Σ of hard-requirement violations
  /// on this part (requirement.hpp), ≥ 0; 0 where there are none.
  double violation = 0.0;
};

/// Whether a part ends the evaluation (stopped, refused, threw, interrupted).
inline bool ends_evaluation(PartStatus s) {
  return s == PartStatus::stopped || s == PartStatus::refused || s == PartStatus::threw ||
         s == PartStatus::interrupted;
}

class PartedObjective : public Objective {
 public:
  virtual std::size_t part_count() const = 0;
  /// Part k of z's evaluation, given the costs of parts 0 .. k-1. Never throws.
  virtual PartResult evaluate_part(std::span<const double> z, std::size_t k, double prune_above,
                                   std::span<const double> earlier) const = 0;
  /// z's evaluation from its parts 0 .. n-1, in order (n < part_count() when a part ended
  /// the evaluation).
  virtual Evaluation combine(std::span<const PartResult> parts, double prune_above) const = 0;
  /// Whether, for this bound, a part's result may depend on the earlier parts.
  static bool parts_depend_on_earlier(double prune_above) { return std::isfinite(prune_above); }

  /// The parts in order, then combine().
  Evaluation evaluate(std::span<const double> z, double prune_above) const final;
};

}  // namespace syntune::optimisers
