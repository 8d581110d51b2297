#pragma once
// LocalBackend: runs a batch of evaluations on this machine's TBB worker threads.
//
// One TBB task per point (simple partitioner, grain 1: a closed-loop simulation is long
// enough that chunking buys nothing); out[i] and residuals[i] are written by the task of
// points[i] alone, so the answers do not depend on the scheduling.
//
// The whole batch runs inside tbb::this_task_arena::isolate: while a thread waits for its
// batch it only helps with that batch's own tasks and never picks up an unrelated task
// (e.g. another search of a portfolio). That matters because NLopt keeps its random
// generator per thread: a search seeds it (nlopt_srand) on its thread and then runs
// through many batches; if the thread ran another search's NLopt code in between, the
// two random streams would interleave and the result would depend on the thread count.
//
// A batch of one point is evaluated inline on the calling thread (the same answer, no
// task overhead), still inside the isolated region: an objective that runs parallel work
// of its own (one task per scenario, say) is covered by the same guarantee.
#include <span>
#include <vector>

#include "syntune/optimisers/evaluation_backend.hpp"

namespace syntune::optimisers {

class LocalBackend final : public EvaluationBackend {
 public:
  /// @throws std::invalid_argument if out.size() != points.size().
  void evaluate(const Objective& objective, std::span<const std::vector<double>> points,
                double prune_above, std::span<Evaluation> out) override;
  /// @throws std::invalid_argument if out.size() != points.size().
  void residuals(const Objective& objective, std::span<const std::vector<double>> points,
                 std::vector<std::vector<double>>& residuals, std::span<Evaluation> out) override;
};

}  // namespace syntune::optimisers
