#pragma once
// MpiObjective: an Objective whose evaluations run on the other ranks of an MPI job.
//
// Rank 0 runs the optimisers; ranks 1 .. N-1 each hold the same objective (rebuilt from
// the same document, see mpi_tuning.hpp) and run serve_evaluations(). It sits where the
// computation is, under every wrapper (a replayed checkpoint, a search's memo), so those
// behave exactly as on one machine; only the simulations move. Each call's point goes to
// whichever worker is idle (a slow point holds up no other) and its answer returns to
// that call, so the optimisers get the same answers, bit for bit, as from `local`: the
// objective is a pure function of (z, prune_above), and nothing here depends on which rank
// computed what or in which order answers arrive.
//
//   work item  (to a worker)   doubles: kind (0 evaluate, 1 residuals), prune_above, z
//   answer     (to rank 0)     doubles: cost, status, simulations, threw (0/1), residuals
//
// evaluate() and residuals() may be called from any number of threads at once (the
// backend's tasks): each call queues its point and waits, and one dispatcher thread makes
// every MPI call. A call waits without computing, so as many calls can be in flight as
// the backend has threads: give it at least one thread per worker. With no worker (N = 1)
// the calls go to `local`.
//
// A worker's objective that throws (which an Objective must not do) is contained there:
// the answer is `failed` with the largest finite cost, as a failed candidate is.
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <span>
#include <thread>
#include <vector>

#include "syntune/distributed/mpi_runtime.hpp"
#include "syntune/optimisers/objective.hpp"

namespace syntune::distributed {

class MpiObjective final : public optimisers::Objective {
 public:
  /// On rank 0 only, while the workers are in serve_evaluations(). `local` is rank 0's
  /// copy of the workers' objective: its box and sizes, and the answers when N = 1.
  MpiObjective(const MpiRuntime& mpi, const optimisers::Objective& local);
  /// Stops the dispatcher and sends every worker its stop message.
  ~MpiObjective() override;
  MpiObjective(const MpiObjective&) = delete;
  MpiObjective& operator=(const MpiObjective&) = delete;

  std::size_t dimension() const override { return local_.dimension(); }
  const optimisers::Box& box() const override { return local_.box(); }
  int simulations_per_evaluation() const override { return local_.simulations_per_evaluation(); }
  std::size_t residual_count() const override { return local_.residual_count(); }
  optimisers::Evaluation evaluate(std::span<const double> z, double prune_above) const override;
  optimisers::Evaluation residuals(std::span<const double> z, std::span<double> r) const override;

  int workers() const { return workers_; }
  /// Calls answered by workers so far.
  long dispatched() const;
  /// The workers' busy share since construction: the time from each work item's send to
  /// its answer, summed, over workers × the time elapsed (1: every worker always busy).
  double utilisation() const;
  /// The sum of each work item's time from send to answer, s.
  double busy_seconds() const;

 private:
  struct Call;
  optimisers::Evaluation run(Call& call) const;
  void dispatcher();

  const optimisers::Objective& local_;
  int workers_ = 0;
  mutable std::mutex mutex_;
  mutable std::condition_variable wake_;
  mutable std::deque<Call*> queue_;
  bool stopping_ = false;
  mutable long dispatched_ = 0;
  double busy_seconds_ = 0.0;  ///< guarded by mutex_
  std::chrono::steady_clock::time_point started_ = std::chrono::steady_clock::now();
  std::thread thread_;
};

/// A worker rank's loop: answers rank 0's work items with `objective` until rank 0 sends
/// its stop message (when its MpiObjective ends).
void serve_evaluations(const MpiRuntime& mpi, const optimisers::Objective& objective);

}  // namespace syntune::distributed
