#pragma once
// A tuning job over MPI ranks: one source of truth for the problem. Rank 0 loads the
// tuning file and broadcasts its problem document (the tuning file with the base
// experiment, patch applied, written inline and no warm start: what the objective
// depends on, with no path left to resolve); every worker rebuilds the job from it and
// reports tuning_objective_hash, which must equal rank 0's. Then the workers serve the
// training objective's evaluations (mpi_objective.hpp) until rank 0's MpiObjective ends.
//
//   rank 0:  share_tuning_problem(mpi, spec); MpiObjective remote(mpi, local); run_tuning_job(...)
//   others:  return serve_tuning_problem(mpi);
#include <nlohmann/json.hpp>

#include "syntune/distributed/mpi_runtime.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::distributed {

/// The document every rank rebuilds `spec`'s objective from.
nlohmann::json tuning_problem_document(const tuner::TuningSpec& spec);

/// Rank 0: broadcasts the problem and checks every worker's hash of it.
/// @throws std::runtime_error naming a worker that rebuilt another objective or failed
/// to rebuild it (the workers are then told to end).
void share_tuning_problem(const MpiRuntime& mpi, const tuner::TuningSpec& spec);

/// Rank 0 without a job (its input was refused): tells the workers to end.
void cancel_tuning_problem(const MpiRuntime& mpi);

/// A worker's whole part: receive, rebuild, check, serve. Returns 0, also when the job was
/// cancelled or this rank could not rebuild it: rank 0 reports why, and its exit status
/// is the job's (mpirun returns the first non-zero one).
int serve_tuning_problem(const MpiRuntime& mpi);

}  // namespace syntune::distributed
