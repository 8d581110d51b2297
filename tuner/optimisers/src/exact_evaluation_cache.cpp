#include "syntune/optimisers/exact_evaluation_cache.hpp"

#include <cmath>

namespace syntune::optimisers {

namespace {

// The key of z's exact answer, whatever bound a query carries.
std::string point_key(std::span<const double> z) {
  return evaluation_key(z, INFINITY);
}

}  // namespace

Evaluation ExactEvaluationCache::evaluate(std::span<const double> z, double prune_above) const {
  std::string key = point_key(z);
  {
    std::lock_guard lock(mutex_);
    if (const auto it = exact_.find(key); it != exact_.end()) {
      Evaluation remembered = it->second;
      remembered.simulations = 0;
      return remembered;
    }
  }
  const Evaluation e = inner_.evaluate(z, prune_above);
  if (is_exact(e)) {
    std::lock_guard lock(mutex_);
    exact_.emplace(std::move(key), e);
  }
  return e;
}

void ExactEvaluationCache::remember(std::span<const double> z, const Evaluation& evaluation) {
  if (!is_exact(evaluation)) return;
  std::lock_guard lock(mutex_);
  exact_.emplace(point_key(z), evaluation);
}

std::size_t ExactEvaluationCache::size() const {
  std::lock_guard lock(mutex_);
  return exact_.size();
}

}  // namespace syntune::optimisers
