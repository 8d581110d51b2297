// MpiObjective against the objective it stands for, under mpirun -np 3 (ctest
// mpi_objective; rank 0 runs the tests, ranks 1 and 2 serve). Three objectives are served
// in turn: one that throws on part of its box (a worker contains it), then a smooth one
// that a whole portfolio searches through both paths, then a slow one whose items the stop
// cancels.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "syntune/distributed/mpi_objective.hpp"
#include "syntune/distributed/mpi_runtime.hpp"
#include "syntune/optimisers/local_backend.hpp"
#include "syntune/optimisers/portfolio.hpp"

using namespace syntune::optimisers;
using syntune::distributed::MpiObjective;
using syntune::distributed::MpiRuntime;

namespace {

// f(z) = (z0 - 0.3)^2 + (z1 - 0.6)^2 + 0.1 sin(9 z0) z1 (several local minima); with
// `throws`, z0 > 0.75 throws (which an Objective must not do: the worker contains it).
class TestObjective final : public Objective {
 public:
  explicit TestObjective(bool throws) : throws_(throws) { box_ = {{0.0, 0.0}, {1.0, 1.0}}; }
  std::size_t dimension() const override { return 2; }
  const Box& box() const override { return box_; }
  int simulations_per_evaluation() const override { return 1; }
  std::size_t residual_count() const override { return 2; }
  Evaluation evaluate(std::span<const double> z, double) const override {
    if (throws_ && z[0] > 0.75) throw std::runtime_error("a candidate this objective cannot take");
    const double a = z[0] - 0.3, b = z[1] - 0.6;
    return {a * a + b * b + 0.1 * std::sin(9.0 * z[0]) * z[1] + 0.2, EvaluationStatus::ok, 1};
  }
  Evaluation residuals(std::span<const double> z, std::span<double> r) const override {
    r[0] = z[0] - 0.3;
    r[1] = z[1] - 0.6;
    return evaluate(z, INFINITY);
  }

 private:
  bool throws_;
  Box box_;
};

// An evaluation at z0 ≥ 0.5 takes `seconds` unless the flag it is armed with (the worker's
// cancel flag) is set first; then it stops within a millisecond and answers interrupted, as
// an ExperimentObjective armed with it does. Elsewhere it answers at once.
class SlowObjective final : public Objective {
 public:
  SlowObjective(double seconds, const std::atomic<bool>* cancelled)
      : seconds_(seconds), cancelled_(cancelled) {
    box_ = {{0.0, 0.0}, {1.0, 1.0}};
  }
  std::size_t dimension() const override { return 2; }
  const Box& box() const override { return box_; }
  int simulations_per_evaluation() const override { return 1; }
  Evaluation evaluate(std::span<const double> z, double) const override {
    const auto end = std::chrono::steady_clock::now() +
                     std::chrono::duration<double>(z[0] >= 0.5 ? seconds_ : 0.0);
    while (std::chrono::steady_clock::now() < end) {
      if (cancelled_ != nullptr && cancelled_->load())
        return {std::numeric_limits<double>::max(), EvaluationStatus::failed, 1, true};
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    return {z[0] + z[1], EvaluationStatus::ok, 1};
  }

 private:
  double seconds_;
  const std::atomic<bool>* cancelled_;
  Box box_;
};

constexpr double kSlowSeconds = 30.0;  // far longer than the test takes when it works

const MpiRuntime* g_mpi = nullptr;

}  // namespace

TEST(MpiObjective, AnswersAsTheObjectiveAndContainsAWorkersException) {
  ASSERT_GE(g_mpi->size(), 2) << "run under mpirun -np 3";
  const TestObjective local(true);
  const MpiObjective remote(*g_mpi, local);
  EXPECT_EQ(remote.workers(), g_mpi->size() - 1);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::vector<std::vector<double>> points(64);
  for (auto& p : points) p = {u(rng), u(rng)};
  std::vector<Evaluation> out(points.size());
  LocalBackend backend;  // many calls in flight at once, from several threads
  backend.evaluate(remote, points, INFINITY, out);
  int thrown = 0;
  for (std::size_t i = 0; i < points.size(); ++i) {
    if (points[i][0] > 0.75) {
      ++thrown;
      EXPECT_EQ(out[i].status, EvaluationStatus::failed);
      EXPECT_EQ(out[i].cost, std::numeric_limits<double>::max());
      EXPECT_EQ(out[i].simulations, 1);
    } else {
      const Evaluation e = local.evaluate(points[i], INFINITY);
      EXPECT_EQ(out[i].cost, e.cost) << i;  // bit for bit
      EXPECT_EQ(out[i].status, e.status);
    }
  }
  EXPECT_GT(thrown, 0);
  std::vector<std::vector<double>> r;
  std::vector<Evaluation> rout(8);
  const std::vector<std::vector<double>> few(points.begin(), points.begin() + 8);
  backend.residuals(remote, few, r, rout);
  for (std::size_t i = 0; i < few.size(); ++i) {
    if (few[i][0] > 0.75) continue;
    EXPECT_EQ(r[i][0], few[i][0] - 0.3);
    EXPECT_EQ(r[i][1], few[i][1] - 0.6);
  }
  EXPECT_EQ(remote.dispatched(), 64 + 8);
}

TEST(MpiObjective, APortfolioTakesTheSamePathThroughTheWorkers) {
  const TestObjective local(false);
  PortfolioOptions po;
  po.budget = 300;
  po.seed = 5;
  po.start = std::vector<double>{0.9, 0.1};
  LocalBackend backend;
  const PortfolioResult here = run_portfolio(local, backend, po);
  const MpiObjective remote(*g_mpi, local);
  const PortfolioResult there = run_portfolio(remote, backend, po);
  EXPECT_EQ(there.best_z, here.best_z);
  EXPECT_EQ(there.best_cost, here.best_cost);
  EXPECT_EQ(there.simulations, here.simulations);
  EXPECT_EQ(there.evaluations, here.evaluations);
  EXPECT_GT(remote.dispatched(), 0);
}

// The stop ends the job's evaluations: an item in flight is cancelled on its worker, whose
// objective answers interrupted (a worker's answer: one simulation); a call made after the
// stop is answered interrupted here, without going out (no simulation). An item that
// completed before the stop is answered as usual. The slow items would take 30 s each.
TEST(MpiObjective, TheStopCancelsTheItemsInFlightAndAnswersTheLaterOnes) {
  const SlowObjective local(kSlowSeconds, nullptr);
  std::atomic<bool> stop{false};
  const MpiObjective remote(*g_mpi, local, &stop);
  const long workers = remote.workers();
  // a quick round completes, then the stop fires while slow items run
  std::vector<std::vector<double>> round(static_cast<std::size_t>(workers), {0.25, 0.5});
  std::vector<Evaluation> first(round.size());
  LocalBackend backend;
  backend.evaluate(remote, round, INFINITY, first);
  for (const Evaluation& e : first) {
    EXPECT_FALSE(e.interrupted);
    EXPECT_EQ(e.cost, 0.75);
  }
  EXPECT_EQ(remote.dispatched(), workers);
  // more calls than workers: as many in flight as the backend's threads and the workers
  // allow (a second is far more than sending them takes), the rest made after the stop
  std::vector<std::vector<double>> points(2 * round.size(), {0.75, 0.5});
  std::vector<Evaluation> out(points.size());
  std::thread signal([&] {
    std::this_thread::sleep_for(std::chrono::seconds(1));
    stop = true;
  });
  backend.evaluate(remote, points, INFINITY, out);
  signal.join();
  long cancelled = 0;
  for (const Evaluation& e : out) {
    EXPECT_TRUE(e.interrupted);
    EXPECT_EQ(e.status, EvaluationStatus::failed);
    cancelled += e.simulations;  // 1: a worker's answer after its cancel; 0: never sent
  }
  EXPECT_GE(cancelled, 1);
  EXPECT_LE(cancelled, workers);
  EXPECT_EQ(remote.dispatched(), workers + cancelled);
}

int main(int argc, char** argv) {
  const MpiRuntime mpi;
  if (mpi.rank() != 0) {  // the objectives, served in the order the tests use them
    syntune::distributed::serve_evaluations(mpi, TestObjective(true));
    syntune::distributed::serve_evaluations(mpi, TestObjective(false));
    std::atomic<bool> cancelled{false};
    syntune::distributed::serve_evaluations(mpi, SlowObjective(kSlowSeconds, &cancelled),
                                            &cancelled);
    return 0;
  }
  g_mpi = &mpi;
  ::testing::InitGoogleTest(&argc, argv);
  return RUN_ALL_TESTS();
}
