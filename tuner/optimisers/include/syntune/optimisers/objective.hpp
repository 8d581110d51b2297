#pragma once
// The evaluator interface: all that an optimiser sees of a tuning problem.
//
// An Objective maps a point z of its box (internal coordinates: a log-scaled parameter
// appears as log10 of its value, so every optimiser works on a plain box) to a finite
// cost. One call of evaluate() runs simulations_per_evaluation() closed-loop
// simulations (one per training scenario); budgets are counted in simulations.
//
// Contract, for every implementation:
//  - evaluate() and residuals() are const and may be called concurrently from any
//    number of threads; they never throw and never return NaN or ±inf. A candidate
//    whose evaluation throws or gives NaN is contained: status `failed` and a finite
//    penalty cost above any completed run's cost.
//  - The result is a pure function of (z, prune_above): no hidden state, so a search
//    that asks again for the same point gets the same bits. (One exception: an objective
//    may end its simulations once the search's stop flag or deadline fired, e.g.
//    ExperimentObjective::interrupt_with, and says so: Evaluation::interrupted. Every
//    search discards such an evaluation, so no such value is ever used.)
//  - prune_above is a bound the asking search would act on the same above (+inf for none;
//    nlopt_search.hpp, Pruning). The objective may stop early once it can prove that the
//    cost is ≥ prune_above; it then returns status `pruned` with a cost that is a valid
//    lower bound and ≥ prune_above, so the search does what it would do with the cost.
//  - residuals() fills r (size residual_count()) such that Σ r² is a least-squares
//    surrogate of the cost (the sampled errors scaled by √(w/N), ...), for Gauss–Newton
//    methods; residual_count() == 0 means the objective has no residual form.
#include <cmath>
#include <cstddef>
#include <span>
#include <string>
#include <vector>

namespace syntune::optimisers {

/// Lower and upper bounds per coordinate, lower[i] ≤ upper[i], all finite.
struct Box {
  std::vector<double> lower;
  std::vector<double> upper;
  std::size_t size() const { return lower.size(); }
};

enum class EvaluationStatus {
  ok,        ///< every simulation completed
  diverged,  ///< at least one simulation diverged: penalised cost (bounded, finite)
  pruned,    ///< stopped early: cost is a lower bound ≥ prune_above
  failed     ///< threw or gave NaN: penalised cost, counted and reported
};

struct Evaluation {
  double cost = INFINITY;
  EvaluationStatus status = EvaluationStatus::ok;
  int simulations = 0;  ///< closed-loop simulations run (what the budget counts)
  /// Cut short because the asking search's stop flag or deadline fired (an objective may
  /// end its simulations then, e.g. ExperimentObjective::interrupt_with): no cost at all
  /// (status failed). Every search discards such an evaluation and stops.
  bool interrupted = false;
};

/// Whether the stop cut any of a batch's evaluations short (Evaluation::interrupted): then
/// none of the batch is a result.
inline bool any_interrupted(std::span<const Evaluation> batch) {
  for (const Evaluation& e : batch)
    if (e.interrupted) return true;
  return false;
}

/// Whether `e` is the point's cost itself (ok or diverged), not a pruned bound or a
/// failure's penalty: what a candidate, a best point or a cache may keep.
inline bool is_exact(const Evaluation& e) {
  return e.status == EvaluationStatus::ok || e.status == EvaluationStatus::diverged;
}

class Objective {
 public:
  virtual ~Objective() = default;
  virtual std::size_t dimension() const = 0;
  virtual const Box& box() const = 0;
  /// Simulations one evaluate() or residuals() call costs (≥ 1).
  virtual int simulations_per_evaluation() const = 0;
  virtual Evaluation evaluate(std::span<const double> z, double prune_above) const = 0;
  virtual std::size_t residual_count() const { return 0; }
  /// Writes r(z) and returns z's evaluation: the same cost and status as evaluate(z, +inf)
  /// (an optimiser may keep a point found this way). The default has no residual form:
  /// status failed.
  virtual Evaluation residuals(std::span<const double> z, std::span<double> r) const;
};

const char* to_string(EvaluationStatus status);

/// Forwards everything to `inner`; a cache or a recorder overrides evaluate() only.
class ForwardingObjective : public Objective {
 public:
  explicit ForwardingObjective(const Objective& inner) : inner_(inner) {}
  std::size_t dimension() const override { return inner_.dimension(); }
  const Box& box() const override { return inner_.box(); }
  int simulations_per_evaluation() const override { return inner_.simulations_per_evaluation(); }
  std::size_t residual_count() const override { return inner_.residual_count(); }
  Evaluation evaluate(std::span<const double> z, double prune_above) const override {
    return inner_.evaluate(z, prune_above);
  }
  Evaluation residuals(std::span<const double> z, std::span<double> r) const override {
    return inner_.residuals(z, r);
  }

 protected:
  const Objective& inner_;
};

/// The exact bytes of (z, prune_above): the key under which an answer of an objective
/// (a pure function of these, see above) may be cached and replayed.
std::string evaluation_key(std::span<const double> z, double prune_above);

}  // namespace syntune::optimisers
