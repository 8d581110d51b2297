#pragma once
// A Pareto job's checkpoint: every evaluation that completed so far, so that a resumed job
// answers those points from memory and follows the same path as the uninterrupted one.
// NSGA-II and its polish are pure functions of the seed and the values they are told
// (nsga2_search.hpp), so a replay asks for the same points in the same order, and the
// archive, the front and every file come out as the uninterrupted job's.
//
//   checkpoint.json  {"syntune_pareto_checkpoint": 1, "job": {what must match to resume},
//                     "evaluations": [[z, feasible, values, rank, status, simulations]]}
//
// z in internal coordinates (a log-scaled parameter as log10 of its value), so that the
// points are found again bit for bit; entries are sorted by z, so the file does not depend
// on the thread count.
#include <atomic>
#include <filesystem>
#include <mutex>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/optimisers/nsga2_search.hpp"
#include "syntune/optimisers/vector_objective.hpp"

namespace syntune::tuner {

/// What a Pareto job's search evaluates: the checkpoint's points from memory (their
/// simulations as recorded, so the archive is the uninterrupted job's), every other point
/// through `inner` (a repeat too, as without a checkpoint), remembered for the next
/// checkpoint unless the interrupt cut it. Thread-safe like `inner`.
class ReplayingVectorObjective final : public optimisers::VectorObjective {
 public:
  ReplayingVectorObjective(const optimisers::VectorObjective& inner,
                           const std::vector<optimisers::ParetoEvaluation>& cached);
  std::size_t dimension() const override { return inner_.dimension(); }
  const optimisers::Box& box() const override { return inner_.box(); }
  std::size_t objective_count() const override { return inner_.objective_count(); }
  int simulations_per_evaluation() const override { return inner_.simulations_per_evaluation(); }
  optimisers::VectorEvaluation evaluate(std::span<const double> z) const override;

  /// Calls answered from the checkpoint (a point NSGA-II asks for again counts again).
  long replayed() const { return replayed_.load(); }
  /// Every evaluation known, the checkpoint's and the new ones, sorted by z.
  std::vector<optimisers::ParetoEvaluation> known() const;

 private:
  const optimisers::VectorObjective& inner_;
  std::unordered_map<std::string, optimisers::ParetoEvaluation> cache_;  // read-only once built
  mutable std::mutex mutex_;
  mutable std::unordered_map<std::string, optimisers::ParetoEvaluation> recorded_;
  mutable std::atomic<long> replayed_{0};
};

/// The checkpoint document of `job` with `evaluations` (their z and evaluation).
nlohmann::json pareto_checkpoint_json(const nlohmann::json& job,
                                      const std::vector<optimisers::ParetoEvaluation>& evaluations);

/// The evaluations of dir/checkpoint.json, written by the same `job` for `objective`. A
/// checkpoint is data from outside: every field is checked (z a point of the box, no point
/// twice; a feasible entry has objective_count() finite values and status ok, an infeasible
/// one none; a finite rank ≥ 0; a known status; one simulation per scenario unless failed),
/// and every point of the front it claims (its feasible non-dominated entries) is evaluated
/// again and must give the same answer bit for bit before any of it is trusted. An entry
/// edited to look worse than it is can only hide a point: it changes the path, never a value
/// the front shows.
/// @throws InputError naming the file (and the entry and field) when it is missing, not a
/// Pareto checkpoint, written by another job, malformed, out of range, or its claim does not
/// hold.
std::vector<optimisers::ParetoEvaluation> read_pareto_checkpoint(
    const std::filesystem::path& dir, const nlohmann::json& job,
    const optimisers::VectorObjective& objective);

}  // namespace syntune::tuner
