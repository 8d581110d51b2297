#pragma once
// Tuning jobs over MPI ranks (tune, Pareto jobs, compare, reproduce --retune): one source of truth
// per job. For each job rank 0 broadcasts its problem document (the tuning file with the base
// experiment, patch applied, written inline and no warm start: what the objective depends
// on, with no path left to resolve); every worker rebuilds the job from it and reports
// tuning_objective_hash, which must equal rank 0's. Then the workers serve the job's
// training evaluations (mpi_objective.hpp) until rank 0's MpiObjective for it ends, and
// wait for the next job; when the session ends, they return. A job with objectives is a
// Pareto job: a worker serves its ParetoObjective carried as residuals
// (optimisers/vector_through_residuals.hpp), as run_pareto_job asks for it.
//
//   rank 0:  MpiTuningSession session(mpi);
//            options.evaluator_for = session.evaluators();  run_tuning_job(spec, options);
//   others:  return serve_tuning_problems(mpi);
#include <chrono>
#include <memory>
#include <mutex>

#include <nlohmann/json.hpp>

#include "syntune/distributed/mpi_runtime.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::distributed {

/// The document every rank rebuilds `spec`'s objective from.
nlohmann::json tuning_problem_document(const tuner::TuningSpec& spec);

/// Rank 0's side of a run of jobs; the workers are in serve_tuning_problems().
class MpiTuningSession {
 public:
  explicit MpiTuningSession(const MpiRuntime& mpi);
  /// Tells the workers there is no further job (they return), however rank 0 ends.
  ~MpiTuningSession();
  MpiTuningSession(const MpiTuningSession&) = delete;
  MpiTuningSession& operator=(const MpiTuningSession&) = delete;

  /// For TuningJobOptions::evaluator_for: shares the job's problem with the workers and
  /// returns an MpiObjective over them (rank 0's `training` when there is no worker).
  /// The factory throws std::runtime_error naming a worker that rebuilt another
  /// objective or could not rebuild it.
  tuner::EvaluatorFactory evaluators();

  int workers() const { return mpi_.size() - 1; }
  /// Evaluations the workers answered, over every job so far.
  long dispatched() const;
  /// The workers' busy share since the session began: each work item's time from send
  /// to answer (MpiObjective::busy_seconds), summed over the jobs, over workers x elapsed.
  double utilisation() const;

 private:
  const MpiRuntime& mpi_;
  mutable std::mutex mutex_;
  long dispatched_ = 0;
  double busy_seconds_ = 0.0;
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
};

/// A worker's whole part: for each job, receive, rebuild, check and serve; return 0 when
/// rank 0's session ends. A job this rank cannot rebuild is reported to rank 0, whose
/// exit status is the run's (mpirun returns the first non-zero one).
int serve_tuning_problems(const MpiRuntime& mpi);

}  // namespace syntune::distributed
