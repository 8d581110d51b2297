#pragma once
// The trial log of a tuning job: every evaluation a search asked for and that ran, held in
// memory once. The job's files are writers of it (tuning_job.cpp): checkpoint.json (each
// trial's point, prune bound and evaluation), evaluations.csv (every trial, sorted) and
// the convergence log (each search's improvements).
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "syntune/optimisers/nlopt_search.hpp"
#include "syntune/optimisers/objective.hpp"

namespace syntune::tuner {

struct Trial {
  std::size_t search = 0;     ///< the search's index (Candidate::warm_start for the start)
  std::int64_t sequence = 0;  ///< 0, 1, 2, … within the search
  std::vector<double> z;      ///< internal coordinates
  double prune_above = INFINITY;
  optimisers::Evaluation evaluation;

  /// The trial an observer saw, or nothing for a replay from a search's memory (no
  /// simulation ran and the evaluation did not fail: the original is a trial already).
  static bool is_trial(const optimisers::EvaluationRecord& r) {
    return r.evaluation.simulations > 0 ||
           r.evaluation.status == optimisers::EvaluationStatus::failed;
  }
  static Trial from(const optimisers::EvaluationRecord& r) {
    return {r.search_index, r.sequence, std::vector<double>(r.z.begin(), r.z.end()), r.prune_above,
            r.evaluation};
  }
};

/// The trials in the order of evaluations.csv: (search, sequence), the warm start first, so
/// that nothing written depends on scheduling.
void sort_trials(std::vector<Trial>& trials);

}  // namespace syntune::tuner
