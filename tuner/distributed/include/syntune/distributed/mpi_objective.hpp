#pragma once
// MpiObjective: an Objective whose evaluations run on the other ranks of an MPI job.
//
// Rank 0 runs the optimisers; ranks 1 .. N-1 each hold the same objective (rebuilt from
// the same document, see mpi_tuning.hpp) and run serve_evaluations(). It sits where the
// computation is, under every wrapper (a replayed checkpoint, a search's memo), so those
// behave exactly as on one machine; only the simulations move. A work item goes to
// whichever worker is idle (a slow one holds up no other) and its answer returns to its
// own call, so the optimisers get the same answers, bit for bit, as from `local`: the
// objective is a pure function of (z, prune_above), and nothing here depends on which rank
// computed what or in which order answers arrive.
//
// A work item is one (candidate, part) pair when `local` is a PartedObjective with several
// parts (a tuning objective's scenarios): with no prune bound all parts of a candidate go
// out at once, with one they go one after another, each with the costs before it (what
// pruning decides on); rank 0 combines them in order, as PartedObjective::evaluate does.
// Otherwise (and for residuals) an item is a whole candidate.
//
//   work item  (to a worker)   doubles: kind (0 whole, 1 residuals, 2 part), prune_above,
//                              part, n, the n earlier parts' costs, z
//   answer     (to rank 0)     doubles: cost, status (0 ok, 1 diverged, 2 pruned, 3 failed,
//                              4 failed and interrupted; a part: its PartStatus code, 5
//                              interrupted), simulations, threw (0/1), residuals
//
// evaluate() and residuals() may be called from any number of threads at once (the
// backend's tasks): each call queues its point and waits, and one dispatcher thread makes
// every MPI call. A call waits without computing, so as many calls can be in flight as
// the backend has threads: give it at least one thread per worker. With no worker (N = 1)
// the calls go to `local`.
//
// A worker's objective that throws (which an Objective must not do) is contained there:
// the answer is `failed` with the largest finite cost, as a failed candidate is.
//
// Interrupt (the job's stop flag and deadline, given at construction): once the dispatcher
// sees it fired, no further work item goes out (one handed out just before is cancelled at
// once). A call still queued is answered here, Evaluation::interrupted (a part:
// PartStatus::interrupted), and each worker with an item in flight gets a cancel message.
// A worker that serves with a cancel flag (serve_evaluations) runs each item on a thread of
// its own while its MPI thread watches for that message; on it, the flag is set, and an
// objective armed with the flag (ExperimentObjective::interrupt_with) ends its simulations
// and answers interrupted. An item that completed first is answered as usual, and kept.
//
//   cancel     (to a worker)   no data; one per item in flight, at most; a worker that has
//                              already answered that item drops it when it next looks
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <mutex>
#include <optional>
#include <span>
#include <thread>
#include <vector>

#include "syntune/distributed/mpi_runtime.hpp"
#include "syntune/optimisers/objective.hpp"
#include "syntune/optimisers/parted_objective.hpp"

namespace syntune::distributed {

class MpiObjective final : public optimisers::Objective {
 public:
  /// On rank 0 only, while the workers are in serve_evaluations(). `local` is rank 0's
  /// copy of the workers' objective: its box and sizes, and the answers when N = 1 (then
  /// `local` is to be interrupted, if at all, on its own). `stop` and `deadline`: the
  /// interrupt (above), none by default.
  MpiObjective(const MpiRuntime& mpi, const optimisers::Objective& local,
               const std::atomic<bool>* stop = nullptr,
               std::optional<std::chrono::steady_clock::time_point> deadline = std::nullopt);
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
  /// The sum of each work item's time from send to answer, s.
  double busy_seconds() const;

 private:
  struct Call;
  void run(const std::vector<Call*>& calls) const;
  void dispatcher();
  bool interrupted() const;

  const optimisers::Objective& local_;
  const optimisers::PartedObjective* parted_;  ///< local_ in parts, or null
  const std::atomic<bool>* stop_;
  std::optional<std::chrono::steady_clock::time_point> deadline_;
  int workers_ = 0;
  mutable std::mutex mutex_;
  mutable std::condition_variable wake_;
  mutable std::deque<Call*> queue_;
  bool stopping_ = false;
  mutable long dispatched_ = 0;
  double busy_seconds_ = 0.0;  ///< guarded by mutex_
  std::thread thread_;
};

/// A worker rank's loop: answers rank 0's work items with `objective` until rank 0 sends
/// its stop message (when its MpiObjective ends). With `cancelled`, each item runs on a
/// thread of its own, and `cancelled` is false when it starts and set when rank 0 cancels
/// it: arm the objective with it (ExperimentObjective::interrupt_with). Without, an item
/// runs to its end.
void serve_evaluations(const MpiRuntime& mpi, const optimisers::Objective& objective,
                       std::atomic<bool>* cancelled = nullptr);

}  // namespace syntune::distributed
