#pragma once
// A tuning job's checkpoint: the trial log so far (trial_log.hpp), so that a resumed job
// answers those calls from memory and follows the same path as the uninterrupted one (the
// objective is a pure function of (z, prune bound)).
//
//   checkpoint.json  {"syntune_checkpoint": 1, "job": {what must match to resume},
//                     "evaluations": [[z, prune_above | null, cost, status, simulations]]}
#include <atomic>
#include <filesystem>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/optimisers/objective.hpp"
#include "syntune/tuner/trial_log.hpp"

namespace syntune::tuner {

/// The objective the optimisers see in a tuning job: answers the calls a checkpoint holds
/// from memory and passes every other call on. Thread-safe like the objective it wraps.
class ReplayingObjective final : public optimisers::ForwardingObjective {
 public:
  ReplayingObjective(const optimisers::Objective& inner, const std::vector<Trial>& cached);
  optimisers::Evaluation evaluate(std::span<const double> z, double prune_above) const override;
  /// Calls answered from the checkpoint.
  long replayed() const { return replayed_.load(); }

 private:
  std::unordered_map<std::string, optimisers::Evaluation> cache_;  // read-only once built
  mutable std::atomic<long> replayed_{0};
};

/// The checkpoint document of `job` (the settings a resume must match) with the trials so
/// far: each trial's point, prune bound and evaluation.
nlohmann::json checkpoint_json(const nlohmann::json& job, const std::vector<Trial>& trials);

/// The trials of dir/checkpoint.json (their points, bounds and evaluations), written by the
/// same `job` for `objective`. A checkpoint is data from outside: every field is checked (a
/// point of the objective's box, a finite prune bound or null, a finite cost >= 0 and,
/// when pruned, at least the bound, a known status, simulations within one evaluation's),
/// two entries of one point (and prune bound) must give the same cost and status, and the
/// entry it claims as best (the lowest exact cost) is evaluated again and must give
/// the same cost and status bit for bit before any of it is trusted.
/// @throws InputError naming the file (and the entry and field) when it is missing, not a
/// checkpoint, written by another job, malformed, out of range, or its best claim does not
/// hold.
std::vector<Trial> read_checkpoint(const std::filesystem::path& dir, const nlohmann::json& job,
                                   const optimisers::Objective& objective);

}  // namespace syntune::tuner
