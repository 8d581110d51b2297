#include "syntune/tuner/objective.hpp"

namespace syntune::tuner {

Evaluation Objective::residuals(std::span<const double>, std::span<double>) const {
  return {INFINITY, EvaluationStatus::failed, 0};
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

}  // namespace syntune::tuner
