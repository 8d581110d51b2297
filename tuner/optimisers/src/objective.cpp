#include "syntune/optimisers/objective.hpp"

#include <cstring>

namespace syntune::optimisers {

Evaluation Objective::residuals(std::span<const double>, std::span<double>) const {
  return {INFINITY, EvaluationStatus::failed, 0};
}

std::string evaluation_key(std::span<const double> z, double prune_above) {
  std::string key(sizeof(double) * (z.size() + 1), '\0');
  std::memcpy(key.data(), z.data(), sizeof(double) * z.size());
  std::memcpy(key.data() + sizeof(double) * z.size(), &prune_above, sizeof(double));
  return key;
}

const char* to_string(EvaluationStatus status) {
  switch (status) {
    case EvaluationStatus::ok:
      return "ok";
    case EvaluationStatus::diverged:
      return "diverged";
    case EvaluationStatus::pruned:
      return "pruned";
    case EvaluationStatus::failed:
      return "failed";
  }
  return "?";
}

}  // namespace syntune::optimisers
