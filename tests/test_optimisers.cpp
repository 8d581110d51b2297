// The optimiser layer of syntune::tuner on analytic objectives with known minima, all
// through the Objective / EvaluationBackend interface: every NLopt algorithm, the Ceres
// least-squares polish and the portfolio reach the minimum within a stated budget; the
// budget holds; failed regions are survived and counted; a stop flag interrupts and keeps
// the best; pruning keeps every search's path; the portfolio gives the same bits on 1 and 2
// threads.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>

#include "syntune/optimisers/cmaes_search.hpp"
#include "syntune/optimisers/exact_evaluation_cache.hpp"
#include "syntune/optimisers/gradient_polish.hpp"
#include "syntune/optimisers/least_squares_polish.hpp"
#include "syntune/optimisers/local_backend.hpp"
#include "syntune/optimisers/nlopt_search.hpp"
#include "syntune/optimisers/portfolio.hpp"

using namespace syntune::optimisers;

namespace {

using Point = std::span<const double>;

// A few microseconds of arithmetic the compiler cannot drop.
void busy_work() {
  volatile double x = 1.0;
  for (int i = 0; i < 4000; ++i) x = x * 1.0000001 + 1e-9;
}

/// An analytic objective. Each evaluation "runs" spe scenarios, each contributing cost/spe,
/// so an honouring objective can prune after k < spe of them with the partial sum (a valid
/// lower bound) once it reaches prune_above. In `fails` the run fails with a large finite
/// penalty, as the contract asks.
class Analytic final : public Objective {
 public:
  Analytic(Box box, std::function<double(Point)> cost)
      : box_(std::move(box)), cost_(std::move(cost)) {}

  std::function<void(Point, std::span<double>)> residual_form;  // empty: none
  std::size_t residual_size = 0;
  std::function<bool(Point)> fails;  // empty: never
  int spe = 1;
  bool honour_prune = false;
  /// Called at the start of every evaluate() and residuals() (e.g. to set a stop flag while
  /// an evaluation runs, as a signal does); true: this evaluation is cut short by it, as an
  /// interruptible objective reports (Evaluation::interrupted). Empty: nothing.
  std::function<bool()> while_evaluating;
  /// The harshest objective a bound can meet: whenever the cost is ≥ prune_above, it tells
  /// prune_above itself (one simulation), so any bound below what a search acts on shows.
  bool prune_at_bound = false;
  /// Runs its scenarios as nested TBB tasks, as a real objective may: a thread waiting on
  /// them could pick up another search unless the optimisers isolate their waits.
  bool nested_parallel = false;
  static constexpr double penalty = 1e6;

  std::size_t dimension() const override { return box_.size(); }
  const Box& box() const override { return box_; }
  int simulations_per_evaluation() const override { return spe; }

  Evaluation evaluate(Point z, double prune_above) const override {
    ++*calls;
    if (while_evaluating && while_evaluating())
      return {penalty, EvaluationStatus::failed, spe, true};
    if (fails && fails(z)) return {penalty, EvaluationStatus::failed, spe};
    std::vector<double> terms(static_cast<std::size_t>(spe));
    const auto scenario = [&](std::size_t k) {
      if (nested_parallel) busy_work();  // long enough for another thread to steal
      terms[k] = cost_(z) / spe;
    };
    if (nested_parallel)
      tbb::parallel_for(std::size_t{0}, terms.size(), scenario);
    else
      for (std::size_t k = 0; k < terms.size(); ++k) scenario(k);
    double sum = 0.0;
    for (int k = 1; k <= spe; ++k) {
      sum += terms[static_cast<std::size_t>(k - 1)];
      if (honour_prune && k < spe && sum >= prune_above) return {sum, EvaluationStatus::pruned, k};
    }
    if (prune_at_bound && sum >= prune_above) return {prune_above, EvaluationStatus::pruned, 1};
    return {sum, EvaluationStatus::ok, spe};
  }

  std::size_t residual_count() const override { return residual_form ? residual_size : 0; }

  Evaluation residuals(Point z, std::span<double> r) const override {
    ++*calls;
    if (while_evaluating && while_evaluating()) {
      std::fill(r.begin(), r.end(), 0.0);
      return {penalty, EvaluationStatus::failed, spe, true};
    }
    if (!residual_form) return Objective::residuals(z, r);
    if (fails && fails(z)) {
      std::fill(r.begin(), r.end(), 0.0);
      return {penalty, EvaluationStatus::failed, spe};
    }
    residual_form(z, r);
    return {cost_(z), EvaluationStatus::ok, spe};
  }

  double exact(Point z) const { return cost_(z); }
  /// Objective calls, shared by copies.
  std::shared_ptr<std::atomic<long>> calls = std::make_shared<std::atomic<long>>(0);

 private:
  Box box_;
  std::function<double(Point)> cost_;
};

double sq(double v) {
  return v * v;
}

/// Rosenbrock on [-2, 2]², minimum 0 at (1, 1); residuals (10(y − x²), 1 − x).
Analytic rosenbrock() {
  Analytic f({{-2.0, -2.0}, {2.0, 2.0}},
             [](Point z) { return 100.0 * sq(z[1] - z[0] * z[0]) + sq(1.0 - z[0]); });
  f.residual_size = 2;
  f.residual_form = [](Point z, std::span<double> r) {
    r[0] = 10.0 * (z[1] - z[0] * z[0]);
    r[1] = 1.0 - z[0];
  };
  return f;
}

/// Branin on [-5, 10] × [0, 15]: three global minima of value 0.397887.
constexpr double kBraninMin = 0.39788735772973816;
const std::vector<std::vector<double>> kBraninMinima = {
    {-std::numbers::pi, 12.275}, {std::numbers::pi, 2.275}, {9.42477796076938, 2.475}};

Analytic branin() {
  return Analytic({{-5.0, 0.0}, {10.0, 15.0}}, [](Point z) {
    const double pi = std::numbers::pi;
    const double x = z[0], y = z[1];
    return sq(y - 5.1 / (4 * pi * pi) * x * x + 5.0 / pi * x - 6.0) +
           10.0 * (1.0 - 1.0 / (8.0 * pi)) * std::cos(x) + 10.0;
  });
}

/// min (a − 3)² + (b − 1)² subject to a < b, a, b ∈ [0, 5]-ish, with the ordering by
/// reparametrisation: z = (a, d), b = a + d, d ∈ [0.5, 5] (so b − a ≥ 0.5). The minimum
/// sits on the bound d = 0.5: a = 1.75, b = 2.25, cost 3.125.
Analytic ordered_quadratic() {
  Analytic f({{0.0, 0.5}, {5.0, 5.0}},
             [](Point z) { return sq(z[0] - 3.0) + sq(z[0] + z[1] - 1.0); });
  f.residual_size = 2;
  f.residual_form = [](Point z, std::span<double> r) {
    r[0] = z[0] - 3.0;
    r[1] = z[0] + z[1] - 1.0;
  };
  return f;
}
const std::vector<double> kOrderedMin = {1.75, 0.5};
constexpr double kOrderedMinCost = 3.125;

double distance(Point a, Point b) {
  double s = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) s += sq(a[i] - b[i]);
  return std::sqrt(s);
}

double distance_to_nearest(Point z, const std::vector<std::vector<double>>& minima) {
  double d = INFINITY;
  for (const auto& m : minima) d = std::min(d, distance(z, m));
  return d;
}

/// A backend that counts the points it is given, over a LocalBackend.
class CountingBackend final : public EvaluationBackend {
 public:
  void evaluate(const Objective& objective, std::span<const std::vector<double>> points,
                double prune_above, std::span<Evaluation> out) override {
    points_ += static_cast<long>(points.size());
    max_batch_ = std::max<long>(max_batch_, static_cast<long>(points.size()));
    local_.evaluate(objective, points, prune_above, out);
  }
  void residuals(const Objective& objective, std::span<const std::vector<double>> points,
                 std::vector<std::vector<double>>& residuals, std::span<Evaluation> out) override {
    points_ += static_cast<long>(points.size());
    max_batch_ = std::max<long>(max_batch_, static_cast<long>(points.size()));
    local_.residuals(objective, points, residuals, out);
  }
  long points() const { return points_; }
  long max_batch() const { return max_batch_; }

 private:
  LocalBackend local_;
  std::atomic<long> points_{0};
  std::atomic<long> max_batch_{0};
};

NloptSearchResult search(const Objective& f, const std::string& algorithm, std::int64_t budget,
                         std::uint64_t seed = 1) {
  LocalBackend backend;
  NloptSearchOptions options;
  options.algorithm = algorithm;
  options.budget = budget;
  options.job_seed = seed;
  return run_nlopt_search(f, backend, options);
}

void expect_same(const SearchOutcome& a, const SearchOutcome& b, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(a.algorithm, b.algorithm);
  EXPECT_EQ(a.best_z, b.best_z);  // exact: bit-identical doubles
  EXPECT_EQ(a.best_cost, b.best_cost);
  EXPECT_EQ(a.evaluations, b.evaluations);
  EXPECT_EQ(a.simulations, b.simulations);
  EXPECT_EQ(a.status_counts, b.status_counts);
  EXPECT_EQ(a.stop_reason, b.stop_reason);
  EXPECT_EQ(a.history, b.history);
}

}  // namespace

// ---- every NLopt algorithm on its own, with a stated budget and a tolerance suited to it

struct AlgorithmCase {
  const char* algorithm;
  std::int64_t budget;    // simulations (= evaluations here)
  double z_tolerance;     // distance to the nearest minimiser
  double cost_tolerance;  // above the minimum
};

class EachAlgorithm : public ::testing::TestWithParam<AlgorithmCase> {};

TEST_P(EachAlgorithm, FindsAGlobalMinimumOfBranin) {
  const AlgorithmCase c = GetParam();
  const Analytic f = branin();
  const NloptSearchResult r = search(f, c.algorithm, c.budget);
  EXPECT_LE(r.simulations, c.budget);
  EXPECT_LT(distance_to_nearest(r.best_z, kBraninMinima), c.z_tolerance);
  EXPECT_LT(r.best_cost - kBraninMin, c.cost_tolerance);
  EXPECT_GE(r.best_cost, kBraninMin - 1e-12);
  EXPECT_EQ(r.best_cost, f.exact(r.best_z));
}

TEST_P(EachAlgorithm, FindsTheBoundMinimumOfTheOrderedQuadratic) {
  const AlgorithmCase c = GetParam();
  const Analytic f = ordered_quadratic();
  const NloptSearchResult r = search(f, c.algorithm, c.budget);
  EXPECT_LE(r.simulations, c.budget);
  EXPECT_LT(distance(r.best_z, kOrderedMin), c.z_tolerance);
  EXPECT_LT(r.best_cost - kOrderedMinCost, c.cost_tolerance);
  EXPECT_GE(r.best_z[1], 0.5);  // the ordering a < b holds by construction: b − a = d ≥ 0.5
}

// ESCH converges slowest; ISRES needs more samples to close in on a minimiser
INSTANTIATE_TEST_SUITE_P(Nlopt, EachAlgorithm,
                         ::testing::Values(AlgorithmCase{"GN_DIRECT_L", 3000, 1e-4, 1e-8},
                                           AlgorithmCase{"GN_CRS2_LM", 3000, 1e-4, 1e-8},
                                           AlgorithmCase{"GN_ISRES", 5000, 5e-2, 5e-3},
                                           AlgorithmCase{"GN_ESCH", 5000, 1e-1, 1e-2},
                                           AlgorithmCase{"G_MLSL_LDS", 3000, 1e-4, 1e-8},
                                           AlgorithmCase{"PAGMO_CMAES", 3000, 1e-4, 1e-8},
                                           AlgorithmCase{"LN_BOBYQA", 1000, 1e-4, 1e-8},
                                           AlgorithmCase{"LN_SBPLX", 1000, 1e-4, 1e-8},
                                           AlgorithmCase{"LN_NELDERMEAD", 1000, 1e-4, 1e-8},
                                           AlgorithmCase{"LN_COBYLA", 1000, 1e-4, 1e-8}),
                         [](const auto& test_info) {
                           return std::string(test_info.param.algorithm);
                         });

struct RosenbrockCase {
  const char* algorithm;
  std::int64_t budget;
  double z_tolerance;
};

class EachAlgorithmOnRosenbrock : public ::testing::TestWithParam<RosenbrockCase> {};

TEST_P(EachAlgorithmOnRosenbrock, ReachesOneOne) {
  const RosenbrockCase c = GetParam();
  const Analytic f = rosenbrock();
  const NloptSearchResult r = search(f, c.algorithm, c.budget);
  EXPECT_LE(r.simulations, c.budget);
  EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), c.z_tolerance)
      << r.stop_reason.text();
}

// GN_ESCH is left out: with 10⁴ evaluations it stalls near cost 0.2 in the curved valley.
INSTANTIATE_TEST_SUITE_P(Nlopt, EachAlgorithmOnRosenbrock,
                         ::testing::Values(RosenbrockCase{"GN_DIRECT_L", 3000, 1e-4},
                                           RosenbrockCase{"GN_CRS2_LM", 3000, 1e-4},
                                           RosenbrockCase{"GN_ISRES", 10000, 5e-2},
                                           RosenbrockCase{"G_MLSL_LDS", 3000, 1e-4},
                                           RosenbrockCase{"PAGMO_CMAES", 3000, 1e-4},
                                           RosenbrockCase{"LN_BOBYQA", 1000, 1e-4},
                                           RosenbrockCase{"LN_SBPLX", 1000, 1e-4},
                                           RosenbrockCase{"LN_NELDERMEAD", 1000, 1e-4},
                                           RosenbrockCase{"LN_COBYLA", 10000, 2e-3}),
                         [](const auto& test_info) {
                           return std::string(test_info.param.algorithm);
                         });

// ---- NLopt search mechanics

TEST(NloptSearch, UnknownAlgorithmListsTheAllowedNames) {
  const Analytic f = branin();
  try {
    search(f, "GN_NOPE", 100);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    const std::string message = e.what();
    EXPECT_NE(message.find("GN_NOPE"), std::string::npos);
    for (const auto& name : nlopt_algorithm_names())
      EXPECT_NE(message.find(name), std::string::npos) << name;
  }
}

TEST(NloptSearch, BudgetCountsSimulationsAndOnlyTheBackendEvaluates) {
  Analytic f = rosenbrock();
  f.spe = 3;
  for (const auto& name : nlopt_algorithm_names()) {
    SCOPED_TRACE(name);
    *f.calls = 0;
    CountingBackend backend;
    NloptSearchOptions options;
    options.algorithm = name;
    options.budget = 1000;  // 333 evaluations of 3 simulations
    const NloptSearchResult r = run_nlopt_search(f, backend, options);
    EXPECT_LE(r.simulations, 1000);
    EXPECT_LE(r.evaluations, 333);
    EXPECT_EQ(r.simulations, 3 * r.evaluations);
    EXPECT_EQ(r.status_counts.total(), r.evaluations);
    EXPECT_EQ(backend.points(), r.evaluations);
    EXPECT_EQ(f.calls->load(), r.evaluations);
    if (is_global_algorithm(name)) {
      EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::budget);
    }
  }
}

TEST(NloptSearch, ZeroBudgetEvaluatesNothing) {
  const Analytic f = rosenbrock();
  const NloptSearchResult r = search(f, "LN_BOBYQA", 0);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::budget);
  EXPECT_EQ(r.best_z, (std::vector<double>{0.0, 0.0}));
}

// From a start within rounding of a bound, NLopt's default first step (0.75 of the distance
// to the nearer bound) would make a flat first simplex, and Nelder–Mead would fail at once
// with its whole budget unspent; with the least step it walks to the interior minimum. Every
// local algorithm makes progress from there, and a start away from the bounds keeps NLopt's
// own step (the same path as NLopt alone: the least step is not below it).
TEST(NloptSearch, AStartWithinRoundingOfABoundStillMoves) {
  const Analytic f({{1.01, 0.0}, {1.99, 1.0}},
                   [](Point z) { return sq(z[0] - 1.5) + sq(z[1] - 0.5); });
  const std::vector<double> start = {std::nextafter(1.01, 2.0), 0.2};  // 2.2e-16 above
  for (const std::string algorithm : {"LN_NELDERMEAD", "LN_SBPLX", "LN_COBYLA", "LN_BOBYQA"}) {
    SCOPED_TRACE(algorithm);
    LocalBackend backend;
    NloptSearchOptions options;
    options.algorithm = algorithm;
    options.budget = 200;
    options.start = start;
    const NloptSearchResult r = run_nlopt_search(f, backend, options);
    EXPECT_NE(r.stop_reason.kind, StopReason::Kind::failed) << r.stop_reason.text();
    EXPECT_GT(r.evaluations, 10);
    EXPECT_LT(r.best_cost, 1e-6 * f.exact(start)) << r.best_z[0] << ", " << r.best_z[1];
  }
}

TEST(NloptSearch, HistoryIsMonotoneAndEndsAtTheBest) {
  const Analytic f = branin();
  const NloptSearchResult r = search(f, "GN_CRS2_LM", 2000);
  ASSERT_FALSE(r.history.empty());
  for (std::size_t k = 1; k < r.history.size(); ++k) {
    EXPECT_LT(r.history[k].best_cost, r.history[k - 1].best_cost);
    EXPECT_GT(r.history[k].simulations, r.history[k - 1].simulations);
  }
  EXPECT_EQ(r.history.back().best_cost, r.best_cost);
  EXPECT_LE(r.history.back().simulations, r.simulations);
}

TEST(NloptSearch, SameSeedSameRunOtherSeedOtherRun) {
  const Analytic f = branin();
  for (const char* name : {"GN_ISRES", "PAGMO_CMAES"}) {
    SCOPED_TRACE(name);
    const NloptSearchResult a = search(f, name, 1000, 7);
    const NloptSearchResult b = search(f, name, 1000, 7);
    const NloptSearchResult c = search(f, name, 1000, 8);
    expect_same(a, b, "same seed");
    EXPECT_NE(a.best_z, c.best_z);
  }
  EXPECT_NE(search_seed(7, 0), search_seed(7, 1));
  EXPECT_NE(search_seed(7, 0), search_seed(8, 0));
  EXPECT_LE(search_seed(7, 3), 0xFFFFFFFFULL);
}

void observer_sees_every_evaluation_in_sequence(const char* algorithm);

TEST(NloptSearch, ObserverSeesEveryEvaluationInSequence) {
  for (const char* name : {"LN_NELDERMEAD", "PAGMO_CMAES"}) {
    SCOPED_TRACE(name);
    observer_sees_every_evaluation_in_sequence(name);
  }
}

// Evaluations that cost no simulation (replayed from a memory, answered by a cache) leave
// the budget for more: every search spends its budget in simulations all the same.
TEST(NloptSearch, FreeEvaluationsLeaveTheBudgetForMore) {
  class FirstOnesFree final : public ForwardingObjective {
   public:
    using ForwardingObjective::ForwardingObjective;
    Evaluation evaluate(std::span<const double> z, double prune_above) const override {
      Evaluation e = inner_.evaluate(z, prune_above);
      if (calls_++ < 150) e.simulations = 0;
      return e;
    }

   private:
    mutable std::atomic<int> calls_{0};
  };
  const Analytic f = branin();
  for (const char* name : {"GN_CRS2_LM", "PAGMO_CMAES"}) {
    SCOPED_TRACE(name);
    const FirstOnesFree free(f);
    const NloptSearchResult r = search(free, name, 200);
    EXPECT_EQ(r.simulations, 200);
    EXPECT_EQ(r.evaluations, 350);
    EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::budget);
  }
}

// CMA-ES: a stop during its first population ends it there; with global_tolerances it stops
// once converged (pagmo's tests on the step and the population's spread), before its budget.
TEST(CmaesSearch, StopsInItsFirstPopulationAndOnConvergence) {
  const Analytic f = branin();
  LocalBackend backend;
  NloptSearchOptions options;
  options.algorithm = "PAGMO_CMAES";
  options.budget = 5000;
  std::atomic<bool> stop{false};
  options.stop = &stop;
  int count = 0;
  options.observer = [&](const EvaluationRecord&) {
    if (++count == 3) stop = true;
  };
  ASSERT_GT(cmaes_population(2), 3);
  NloptSearchResult r = run_nlopt_search(f, backend, options);
  EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::interrupted);
  EXPECT_EQ(r.evaluations, 3);
  EXPECT_EQ(f.exact(r.best_z), r.best_cost);
  options.stop = nullptr;
  options.observer = nullptr;
  options.global_tolerances = true;
  options.xtol_rel = 1e-6;
  r = run_nlopt_search(f, backend, options);
  EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::converged) << r.stop_reason.text();
  EXPECT_LT(r.evaluations, 5000);
  EXPECT_LT(distance_to_nearest(r.best_z, kBraninMinima), 1e-4);
}

void observer_sees_every_evaluation_in_sequence(const char* algorithm) {
  const Analytic f = rosenbrock();
  LocalBackend backend;
  NloptSearchOptions options;
  options.algorithm = algorithm;
  options.budget = 300;
  options.search_index = 5;
  std::vector<EvaluationRecord> seen;
  std::vector<std::vector<double>> points;
  options.observer = [&](const EvaluationRecord& record) {
    seen.push_back(record);
    points.emplace_back(record.z.begin(), record.z.end());
  };
  const NloptSearchResult r = run_nlopt_search(f, backend, options);
  ASSERT_EQ(static_cast<std::int64_t>(seen.size()), r.evaluations);
  double best = INFINITY;
  std::vector<double> best_z;
  for (std::size_t k = 0; k < seen.size(); ++k) {
    EXPECT_EQ(seen[k].search_index, 5u);
    EXPECT_EQ(seen[k].sequence, static_cast<std::int64_t>(k));
    if (seen[k].evaluation.cost < best) {
      best = seen[k].evaluation.cost;
      best_z = points[k];
    }
  }
  EXPECT_EQ(r.best_cost, best);
  EXPECT_EQ(r.best_z, best_z);
}

// A failed region: the objective reports status failed with a large finite penalty there
// (it never throws, per contract). The searches still find the minimum and count them.
TEST(NloptSearch, SurvivesAndCountsAFailedRegion) {
  Analytic f = rosenbrock();
  f.fails = [](Point z) { return z[0] < -0.5 || z[1] > 1.6; };
  for (const char* name :
       {"GN_DIRECT_L", "GN_CRS2_LM", "G_MLSL_LDS", "PAGMO_CMAES", "LN_BOBYQA", "LN_SBPLX"}) {
    SCOPED_TRACE(name);
    const NloptSearchResult r = search(f, name, 3000);
    EXPECT_GT(r.status_counts.failed, 0);
    EXPECT_EQ(r.status_counts.total(), r.evaluations);
    EXPECT_EQ(r.best_status, EvaluationStatus::ok);
    EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), 1e-3);
  }
}

TEST(NloptSearch, StopFlagFromTheObserverInterruptsAndKeepsTheBest) {
  const Analytic f = branin();
  for (const char* name : {"GN_CRS2_LM", "G_MLSL_LDS", "PAGMO_CMAES", "LN_BOBYQA"}) {
    SCOPED_TRACE(name);
    std::atomic<bool> stop{false};
    LocalBackend backend;
    NloptSearchOptions options;
    options.algorithm = name;
    options.budget = 5000;
    options.stop = &stop;
    double best_seen = INFINITY;
    int count = 0;
    options.observer = [&](const EvaluationRecord& record) {
      best_seen = std::min(best_seen, record.evaluation.cost);
      if (++count == 40) stop = true;
    };
    const NloptSearchResult r = run_nlopt_search(f, backend, options);
    EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::interrupted);
    EXPECT_EQ(r.evaluations, 40);
    EXPECT_EQ(r.best_cost, best_seen);
    EXPECT_EQ(f.exact(r.best_z), r.best_cost);
  }
}

// A stop that fires while an evaluation runs cuts it short (ExperimentObjective ends its
// simulations then and says so, Evaluation::interrupted): the search discards it, so no
// observer (the checkpoint, the log) and no best ever holds it, and stops.
TEST(NloptSearch, AnEvaluationDuringWhichTheStopFiredIsNoResult) {
  for (const char* name :
       {"GN_CRS2_LM", "GN_DIRECT_L", "PAGMO_CMAES", "LN_NELDERMEAD", "LN_BOBYQA"}) {
    SCOPED_TRACE(name);
    Analytic f = branin();
    std::atomic<bool> stop{false};
    f.while_evaluating = [&, calls = f.calls] {
      if (*calls == 30) stop = true;
      return stop.load();  // from then on, every evaluation is cut
    };
    LocalBackend backend;
    NloptSearchOptions options;
    options.algorithm = name;
    options.budget = 5000;
    options.stop = &stop;
    std::vector<std::vector<double>> seen;
    options.observer = [&](const EvaluationRecord& r) {
      seen.emplace_back(r.z.begin(), r.z.end());
    };
    const NloptSearchResult r = run_nlopt_search(f, backend, options);
    EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::interrupted);
    EXPECT_EQ(*f.calls, 30);
    EXPECT_EQ(r.evaluations, 29);
    EXPECT_EQ(seen.size(), 29u);
    EXPECT_EQ(f.exact(r.best_z), r.best_cost);
  }
}

TEST(NloptSearch, AnExceptionFromTheObserverStopsTheSearchAndKeepsTheBest) {
  const Analytic f = branin();
  LocalBackend backend;
  NloptSearchOptions options;
  options.algorithm = "GN_DIRECT_L";
  options.budget = 1000;
  int count = 0;
  options.observer = [&](const EvaluationRecord&) {
    if (++count == 25) throw std::runtime_error("observer broke");
  };
  NloptSearchResult r;
  EXPECT_NO_THROW(r = run_nlopt_search(f, backend, options));
  EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::error);
  EXPECT_EQ(r.stop_reason.text(), "error: observer broke");
  EXPECT_EQ(r.evaluations, 25);
  EXPECT_TRUE(std::isfinite(r.best_cost));
}

TEST(NloptSearch, DeadlineInThePastStopsBeforeAnyEvaluation) {
  const Analytic f = branin();
  LocalBackend backend;
  NloptSearchOptions options;
  options.algorithm = "GN_CRS2_LM";
  options.deadline = Clock::now();
  const NloptSearchResult r = run_nlopt_search(f, backend, options);
  EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::deadline);
  EXPECT_EQ(r.evaluations, 0);
}

// The four problems of the pruning tests: Rosenbrock, a 3-D one whose middle coordinate
// has no room, Branin, and a rugged bowl (a quadratic plus a sine ripple), on which
// Nelder–Mead's contractions fail and its shrinks put vertices above the worst; each "runs"
// 4 scenarios.
std::vector<Analytic> pruning_problems() {
  std::vector<Analytic> problems{
      rosenbrock(),
      Analytic({{-2.0, 0.5, -2.0}, {2.0, 0.5, 2.0}},
               [](Point z) { return 100.0 * sq(z[2] - z[0] * z[0]) + sq(1.0 - z[0]) + z[1]; }),
      branin(), Analytic({{-2.0, -2.0}, {2.0, 2.0}}, [](Point z) {
        return sq(z[0]) + sq(z[1]) + 0.5 * std::sin(13.0 * z[0]) * std::cos(11.0 * z[1]) + 1.5;
      })};
  for (Analytic& f : problems) f.spe = 4;
  return problems;
}

// One search's points, in order, with pruning on or off.
NloptSearchResult search_path(const Objective& f, const char* algorithm, std::int64_t budget,
                              std::uint64_t seed, bool pruning,
                              std::vector<std::vector<double>>& points) {
  LocalBackend backend;
  NloptSearchOptions options;
  options.algorithm = algorithm;
  options.budget = budget;
  options.job_seed = seed;
  options.pruning = pruning;
  options.observer = [&](const EvaluationRecord& r) {
    points.emplace_back(r.z.begin(), r.z.end());
  };
  return run_nlopt_search(f, backend, options);
}

// Pruning keeps every search's path. An objective that honours prune_above stops a run
// once its partial cost reaches the bound, and tells a lower bound. For each algorithm, the
// points it evaluates with pruning on are, bit for bit and in order, those it evaluates
// without (then, since the budget counts simulations actually run, it goes on further).
// Only GN_CRS2_LM (against its population's worst, after its first population) and
// LN_NELDERMEAD (against its worst vertex, its reflection or the lower of the two) are
// pruned at all; in the second box one coordinate has no room, which changes NLopt's
// population size, 10(n' + 1), and the simplex, n' + 1 vertices, n' the free coordinates.
TEST(NloptSearch, PruningKeepsEverySearchsPath) {
  for (Analytic& f : pruning_problems()) {
    f.honour_prune = true;
    for (const char* name : {"GN_CRS2_LM", "GN_DIRECT_L", "GN_ISRES", "GN_ESCH", "PAGMO_CMAES",
                             "LN_BOBYQA", "LN_NELDERMEAD", "LN_SBPLX", "LN_COBYLA"}) {
      SCOPED_TRACE(std::string(name) + " in " + std::to_string(f.box().size()) + "-D");
      std::vector<std::vector<double>> plain_path, pruned_path;
      const NloptSearchResult plain = search_path(f, name, 4000, 11, false, plain_path);
      const NloptSearchResult pruned = search_path(f, name, 4000, 11, true, pruned_path);
      ASSERT_GE(pruned_path.size(), plain_path.size());
      EXPECT_TRUE(std::equal(plain_path.begin(), plain_path.end(), pruned_path.begin()))
          << "the paths part";
      EXPECT_EQ(plain.status_counts.pruned, 0);
      EXPECT_LE(pruned.best_cost, plain.best_cost);
      if (std::string(name) == "GN_CRS2_LM" || std::string(name) == "LN_NELDERMEAD") {
        EXPECT_GT(pruned.status_counts.pruned, 0);
        // CRS2 runs to its budget and goes further; Nelder–Mead may converge first
        if (plain.stop_reason.text() == "budget")
          EXPECT_GT(pruned.evaluations, plain.evaluations);
        else
          EXPECT_EQ(pruned_path, plain_path);
        EXPECT_EQ(pruned.best_status, EvaluationStatus::ok);
      } else {
        EXPECT_EQ(pruned.status_counts.pruned, 0);
        EXPECT_EQ(pruned_path, plain_path);
        EXPECT_EQ(pruned.best_cost, plain.best_cost);
      }
    }
  }
}

// The same with the harshest objective: every trial whose cost reaches its bound is told the
// bound itself, so a bound below the value a search acts on would change its path (the test
// fails with a Nelder–Mead reflection pruned against the second worst vertex, a contraction
// against the lowest, an expansion just below the reflection, or a shrink's vertex against
// the worst vertex, on the rugged bowl; the test above catches the first two only, since its
// partial sums reach a bound only well above it).
TEST(NloptSearch, PrunedToTheBoundItselfEverySearchKeepsItsPath) {
  for (Analytic& f : pruning_problems()) {
    f.prune_at_bound = true;
    for (const char* name : {"GN_CRS2_LM", "LN_NELDERMEAD"}) {
      SCOPED_TRACE(std::string(name) + " in " + std::to_string(f.box().size()) + "-D");
      std::vector<std::vector<double>> plain_path, pruned_path;
      search_path(f, name, 2000, 5, false, plain_path);
      const NloptSearchResult pruned = search_path(f, name, 2000, 5, true, pruned_path);
      EXPECT_GT(pruned.status_counts.pruned, 10);
      ASSERT_GE(pruned_path.size(), plain_path.size());
      EXPECT_TRUE(std::equal(plain_path.begin(), plain_path.end(), pruned_path.begin()))
          << "the paths part";
    }
  }
}

// The default pipeline's searches take the path of the unpruned objective, with pruning
// off (the default) and on: DIRECT-L, CRS2 and Nelder–Mead on a problem where pruning bites
// (four "scenarios"), the points the portfolio evaluates, bit for bit, against those it
// evaluates on the same objective with prune bounds ignored (with pruning on, CRS2's and
// Nelder–Mead's searches go on further in the same budget, so the unpruned path is a prefix).
TEST(Portfolio, TheDefaultSearchesTakeTheUnprunedPath) {
  const auto path_of = [](const Objective& f, const char* algorithm, bool pruning) {
    PortfolioOptions po;  // the defaults, one search, no polish
    if (pruning) po.pruning = true;
    po.global_algorithms = {algorithm};
    po.global_share = 1.0;
    po.race_share = 1.0;
    po.polish_count = 0;
    po.budget = 600;
    po.seed = 7;
    std::vector<std::vector<double>> points;
    po.observer = [&](const EvaluationRecord& r) { points.emplace_back(r.z.begin(), r.z.end()); };
    LocalBackend backend;
    (void)run_portfolio(f, backend, po);
    return points;
  };
  for (const char* algorithm : {"GN_DIRECT_L", "GN_CRS2_LM", "LN_NELDERMEAD"}) {
    SCOPED_TRACE(algorithm);
    Analytic honours = rosenbrock();
    honours.spe = 4;
    honours.honour_prune = true;
    Analytic ignores = rosenbrock();
    ignores.spe = 4;
    const auto by_default = path_of(honours, algorithm, false);
    ASSERT_GT(by_default.size(), 50u);
    EXPECT_EQ(by_default, path_of(ignores, algorithm, false));
    const auto pruned = path_of(honours, algorithm, true);
    ASSERT_GE(pruned.size(), by_default.size());
    EXPECT_TRUE(std::equal(by_default.begin(), by_default.end(), pruned.begin()));
  }
}

// ---- the Ceres least-squares polish

// One polish (run_least_squares_polish or run_gradient_polish) with default options.
template <class Options, class Result>
Result polish_with(Result (*run)(const Objective&, EvaluationBackend&, const Options&),
                   const Objective& f, std::vector<double> start, std::int64_t budget,
                   CountingBackend* counting) {
  LocalBackend local;
  Options options;
  options.start = std::move(start);
  options.budget = budget;
  EvaluationBackend& backend = counting ? static_cast<EvaluationBackend&>(*counting) : local;
  return run(f, backend, options);
}

LeastSquaresPolishResult polish(const Objective& f, std::vector<double> start, std::int64_t budget,
                                CountingBackend* counting = nullptr) {
  return polish_with(&run_least_squares_polish, f, std::move(start), budget, counting);
}

TEST(LeastSquaresPolish, RosenbrockFromTheClassicStart) {
  const Analytic f = rosenbrock();
  CountingBackend backend;
  const LeastSquaresPolishResult r = polish(f, {-1.2, 1.0}, 1000, &backend);
  EXPECT_TRUE(r.improved);
  EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), 1e-6) << r.message;
  EXPECT_LT(r.best_cost, 1e-12);
  EXPECT_EQ(r.start_cost, f.exact(std::vector<double>{-1.2, 1.0}));
  EXPECT_LE(r.simulations, 1000);
  EXPECT_EQ(backend.points(), r.evaluations);
  EXPECT_EQ(backend.max_batch(), 5);  // centre + 2p probes in one batch
  EXPECT_EQ(r.history.front().best_cost, r.start_cost);
  EXPECT_EQ(r.history.back().best_cost, r.best_cost);
}

TEST(LeastSquaresPolish, MinimumOnABoundWithOneSidedDifferences) {
  const Analytic f = ordered_quadratic();
  const LeastSquaresPolishResult r = polish(f, {4.0, 3.0}, 500);
  EXPECT_LT(distance(r.best_z, kOrderedMin), 1e-6) << r.message;
  EXPECT_NEAR(r.best_cost, kOrderedMinCost, 1e-9);
  EXPECT_GE(r.best_z[1], 0.5);
}

TEST(LeastSquaresPolish, StartingOnTheBoundaryOfAThinBox) {
  // width 1e-3 < 2h in x: the shrunk one-sided stencil keeps every probe in the box
  Analytic f({{0.999, -2.0}, {1.0, 2.0}},
             [](Point z) { return 100.0 * sq(z[1] - z[0] * z[0]) + sq(1.0 - z[0]); });
  f.residual_size = 2;
  const Box box = f.box();
  f.residual_form = [box](Point z, std::span<double> r) {
    EXPECT_GE(z[0], box.lower[0]);
    EXPECT_LE(z[0], box.upper[0]);
    r[0] = 10.0 * (z[1] - z[0] * z[0]);
    r[1] = 1.0 - z[0];
  };
  const LeastSquaresPolishResult r = polish(f, {1.0, -2.0}, 500);
  EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), 1e-6) << r.message;
}

TEST(LeastSquaresPolish, TheBudgetEndsTheSolveAndTheResultIsNeverWorse) {
  Analytic f = rosenbrock();
  f.spe = 2;
  for (const std::int64_t budget : {9, 24, 40, 61, 100, 150}) {
    SCOPED_TRACE(budget);
    const LeastSquaresPolishResult r = polish(f, {-1.2, 1.0}, budget);
    EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::budget);
    EXPECT_LE(r.simulations, budget);
    EXPECT_LE(r.best_cost, r.start_cost);
    EXPECT_EQ(r.best_cost, f.exact(r.best_z));
    if (!r.improved && !r.best_from_probe) {
      EXPECT_EQ(r.best_z, r.start_z);
    }
  }
}

TEST(LeastSquaresPolish, KeepsTheBestTrueCostWhenTheSurrogateMisleads) {
  // residuals pull to (1, 1) but the true cost is lowest at (−1, −1): Ceres' final point is
  // worse than the start, and the best point evaluated is the first Jacobian's probe
  // towards (−1, −1) in each coordinate, z_i − h with h = rel_step·max(|z_i|, 1)
  Analytic f({{-2.0, -2.0}, {2.0, 2.0}}, [](Point z) { return sq(z[0] + 1.0) + sq(z[1] + 1.0); });
  f.residual_size = 2;
  f.residual_form = [](Point z, std::span<double> r) {
    r[0] = z[0] - 1.0;
    r[1] = z[1] - 1.0;
  };
  const LeastSquaresPolishResult r = polish(f, {0.0, 0.0}, 500);
  EXPECT_LT(distance(r.final_z, std::vector<double>{1.0, 1.0}), 1e-6);
  EXPECT_FALSE(r.improved);
  EXPECT_TRUE(r.best_from_probe);
  EXPECT_LT(r.best_cost, 2.0);  // never worse than the start
  EXPECT_EQ(r.best_cost, f.exact(r.best_z));
  EXPECT_LE(distance(r.best_z, std::vector<double>{0.0, 0.0}), 1e-3 * (1.0 + 1e-12));
}

// The polish's best is the lowest true cost of everything it evaluated (the figure the
// tuning job's progress line shows), on a problem where the surrogate and the cost agree
// and on one where they do not.
TEST(LeastSquaresPolish, ItsBestIsTheLowestTrueCostItEvaluated) {
  Analytic misleading({{-2.0, -2.0}, {2.0, 2.0}},
                      [](Point z) { return sq(z[0] + 1.0) + sq(z[1] + 1.0); });
  misleading.residual_size = 2;
  misleading.residual_form = [](Point z, std::span<double> r) {
    r[0] = z[0] - 1.0;
    r[1] = z[1] - 1.0;
  };
  const Analytic agreeing = rosenbrock();
  for (const Analytic* f : std::initializer_list<const Analytic*>{&misleading, &agreeing}) {
    for (const std::int64_t budget : {7, 30, 200}) {
      LocalBackend backend;
      LeastSquaresPolishOptions options;
      options.start = {-1.2, 1.0};
      options.budget = budget;
      double lowest = INFINITY;
      std::mutex mutex;
      options.observer = [&](const EvaluationRecord& e) {
        std::lock_guard lock(mutex);
        if (e.evaluation.status == EvaluationStatus::ok)
          lowest = std::min(lowest, e.evaluation.cost);
      };
      const LeastSquaresPolishResult r = run_least_squares_polish(*f, backend, options);
      EXPECT_EQ(r.best_cost, lowest) << "budget " << budget;
      EXPECT_EQ(r.best_cost, f->exact(r.best_z));
    }
  }
}

TEST(LeastSquaresPolish, StopFlagFromTheObserverInterrupts) {
  const Analytic f = rosenbrock();
  std::atomic<bool> stop{false};
  LocalBackend backend;
  LeastSquaresPolishOptions options;
  options.start = {-1.2, 1.0};
  options.budget = 5000;
  options.stop = &stop;
  int count = 0;
  options.observer = [&](const EvaluationRecord&) {
    if (++count == 12) stop = true;
  };
  const LeastSquaresPolishResult r = run_least_squares_polish(f, backend, options);
  EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::interrupted);
  // the batch in flight (≤ 2p + 1 points) completes, then the start's true cost
  EXPECT_LE(r.evaluations, 12 + 5 + 1);
  EXPECT_LE(r.best_cost, r.start_cost);
}

TEST(LeastSquaresPolish, FailedRegionIsSteppedAround) {
  Analytic f = rosenbrock();
  f.fails = [](Point z) { return z[1] > 1.3; };
  const LeastSquaresPolishResult r = polish(f, {-1.2, 1.0}, 2000);
  EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), 1e-6) << r.message;
}

TEST(LeastSquaresPolish, AStartInTheFailedRegionIsKept) {
  Analytic f = rosenbrock();
  f.fails = [](Point z) { return z[0] < -1.0; };
  const LeastSquaresPolishResult r = polish(f, {-1.2, 1.0}, 500);
  EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::failed);
  EXPECT_EQ(r.stop_reason.text(), "start failed");
  EXPECT_EQ(r.best_z, r.start_z);
  EXPECT_EQ(r.best_cost, Analytic::penalty);
  EXPECT_EQ(r.best_status, EvaluationStatus::failed);
  EXPECT_GE(r.status_counts.failed, 2);  // the probe batch's centre, then the true cost
}

TEST(LeastSquaresPolish, NeedsAResidualForm) {
  const Analytic f = branin();
  EXPECT_THROW(polish(f, {0.0, 0.0}, 100), std::invalid_argument);
}

// ---- the Ceres L-BFGS polish on the true cost

GradientPolishResult gradient_polish(const Objective& f, std::vector<double> start,
                                     std::int64_t budget, CountingBackend* counting = nullptr) {
  return polish_with(&run_gradient_polish, f, std::move(start), budget, counting);
}

TEST(GradientPolish, RosenbrockFromTheClassicStart) {
  const Analytic f = rosenbrock();
  CountingBackend backend;
  const GradientPolishResult r = gradient_polish(f, {-1.2, 1.0}, 3000, &backend);
  EXPECT_TRUE(r.improved);
  EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), 1e-3) << r.message;
  EXPECT_LT(r.best_cost, 1e-6);
  EXPECT_EQ(r.start_cost, f.exact(std::vector<double>{-1.2, 1.0}));
  EXPECT_LE(r.simulations, 3000);
  EXPECT_EQ(backend.points(), r.evaluations);
  EXPECT_EQ(backend.max_batch(), 4);  // the 2p probes of a gradient in one batch
  EXPECT_EQ(r.history.front().best_cost, r.start_cost);
  EXPECT_EQ(r.history.back().best_cost, r.best_cost);
}

// The cost is a weighted sum of root-mean-squares, g(x) = Σ a_i √(0.01 + (x − b_i)²), plus
// (y − 0.3)²: its minimiser (g'(x) = 0, found here by bisection, g being convex) is not the
// least-squares one, x = Σ a_i b_i / Σ a_i, which a Gauss–Newton polish on the residuals
// √a_i·(0.1, x − b_i) would approach. The L-BFGS polish minimises the cost itself.
TEST(GradientPolish, MinimisesASumOfRootMeanSquaresNotItsSquares) {
  const std::array<double, 3> a = {1.0, 3.0, 0.5};
  const std::array<double, 3> b = {-2.0, 0.5, 2.5};
  const auto g_prime = [&](double x) {
    double d = 0.0;
    for (std::size_t i = 0; i < a.size(); ++i)
      d += a[i] * (x - b[i]) / std::sqrt(0.01 + sq(x - b[i]));
    return d;
  };
  double lo = -3.0, hi = 3.0;
  for (int k = 0; k < 200; ++k) (g_prime(0.5 * (lo + hi)) > 0.0 ? hi : lo) = 0.5 * (lo + hi);
  const double x_star = 0.5 * (lo + hi);
  double sa = 0.0, sab = 0.0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    sa += a[i];
    sab += a[i] * b[i];
  }
  const double x_squares = sab / sa;
  ASSERT_GT(std::abs(x_star - x_squares), 0.05);  // the two minimisers differ
  const Analytic f({{-3.0, -3.0}, {3.0, 3.0}}, [&](Point z) {
    double c = sq(z[1] - 0.3);
    for (std::size_t i = 0; i < a.size(); ++i) c += a[i] * std::sqrt(0.01 + sq(z[0] - b[i]));
    return c;
  });
  const GradientPolishResult r = gradient_polish(f, {-2.0, 2.0}, 2000);
  EXPECT_NEAR(r.best_z[0], x_star, 1e-4) << r.message;
  EXPECT_NEAR(r.best_z[1], 0.3, 1e-4) << r.message;
  EXPECT_LT(r.best_cost, f.exact(std::vector<double>{x_squares, 0.3}));
}

TEST(GradientPolish, MinimumOnABound) {
  const Analytic f = ordered_quadratic();
  const GradientPolishResult r = gradient_polish(f, {4.0, 3.0}, 2000);
  EXPECT_LT(distance(r.best_z, kOrderedMin), 1e-3) << r.message;
  EXPECT_NEAR(r.best_cost, kOrderedMinCost, 1e-5);
  EXPECT_GE(r.best_z[1], 0.5);
}

TEST(GradientPolish, TheBudgetEndsTheSolveAndTheResultIsNeverWorse) {
  Analytic f = rosenbrock();
  f.spe = 2;
  for (const std::int64_t budget : {0, 9, 11, 24, 40, 61, 100, 150}) {
    SCOPED_TRACE(budget);
    CountingBackend backend;
    const GradientPolishResult r = gradient_polish(f, {-1.2, 1.0}, budget, &backend);
    EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::budget) << r.stop_reason.text();
    EXPECT_LE(r.simulations, budget);
    EXPECT_EQ(backend.points() * 2, r.simulations);
    if (r.evaluations > 0) {
      EXPECT_LE(r.best_cost, r.start_cost);
      EXPECT_EQ(r.best_cost, f.exact(r.best_z));
    }
    if (!r.improved && r.evaluations > 0) {
      EXPECT_EQ(r.best_z, r.start_z);
    }
  }
}

// A cliff: beyond x = 0.8 every run fails, and the minimum of the smooth part lies beyond
// it, at (1, 1). Trials across the cliff are refused (Ceres shortens its step), gradients
// at points near it use the one-sided secant away from it, and the polish ends close to
// the cliff's edge without ever taking a failed point.
TEST(GradientPolish, StepsBackFromADivergenceCliff) {
  Analytic f({{-2.0, -2.0}, {2.0, 2.0}}, [](Point z) { return sq(z[0] - 1.0) + sq(z[1] - 1.0); });
  f.fails = [](Point z) { return z[0] > 0.8; };
  const GradientPolishResult r = gradient_polish(f, {-1.0, -1.0}, 1000);
  EXPECT_EQ(r.best_status, EvaluationStatus::ok);
  EXPECT_LE(r.best_z[0], 0.8);
  EXPECT_GT(r.best_z[0], 0.75) << r.message;
  EXPECT_NEAR(r.best_z[1], 1.0, 1e-3)
      << r.stop_reason.text() << "; " << r.message << "; " << r.evaluations << " evaluations, "
      << r.gradients << " gradients, " << r.refused_trials << " answered without probes";
  EXPECT_GT(r.refused_trials, 0);
}

TEST(GradientPolish, ItsBestIsTheLowestTrueCostItEvaluated) {
  for (const std::int64_t budget : {7, 30, 200}) {
    const Analytic f = rosenbrock();
    LocalBackend backend;
    GradientPolishOptions options;
    options.start = {-1.2, 1.0};
    options.budget = budget;
    double lowest = INFINITY;
    options.observer = [&](const EvaluationRecord& e) {
      if (e.evaluation.status == EvaluationStatus::ok) lowest = std::min(lowest, e.evaluation.cost);
    };
    const GradientPolishResult r = run_gradient_polish(f, backend, options);
    EXPECT_EQ(r.best_cost, lowest) << "budget " << budget;
  }
}

TEST(GradientPolish, AStartInTheFailedRegionIsKept) {
  Analytic f = rosenbrock();
  f.fails = [](Point z) { return z[0] < -1.0; };
  const GradientPolishResult r = gradient_polish(f, {-1.2, 1.0}, 500);
  EXPECT_EQ(r.stop_reason.text(), "start failed");
  EXPECT_EQ(r.best_z, r.start_z);
  EXPECT_EQ(r.best_cost, Analytic::penalty);
  EXPECT_EQ(r.best_status, EvaluationStatus::failed);
  EXPECT_EQ(r.evaluations, 1);
}

TEST(GradientPolish, StopFlagFromTheObserverInterrupts) {
  const Analytic f = rosenbrock();
  std::atomic<bool> stop{false};
  LocalBackend backend;
  GradientPolishOptions options;
  options.start = {-1.2, 1.0};
  options.budget = 5000;
  options.stop = &stop;
  int count = 0;
  options.observer = [&](const EvaluationRecord&) {
    if (++count == 12) stop = true;
  };
  const GradientPolishResult r = run_gradient_polish(f, backend, options);
  EXPECT_EQ(r.stop_reason.kind, StopReason::Kind::interrupted);
  EXPECT_LE(r.evaluations, 12 + 4);  // the batch in flight completes
  EXPECT_LE(r.best_cost, r.start_cost);
}

// One polish (ceres_lbfgs or ceres_lm) of `f` from (-1.2, 1) with a stop flag and an
// observer: its stop reason and evaluations.
struct PolishEnd {
  StopReason reason;
  std::int64_t evaluations = 0;
};
PolishEnd polish_with_stop(bool gradient, const Analytic& f, const std::atomic<bool>& stop,
                           const EvaluationObserver& observe) {
  LocalBackend backend;
  PolishEnd end;
  const auto polish = [&](auto o, auto run) {
    o.start = {-1.2, 1.0};
    o.budget = 5000;
    o.stop = &stop;
    o.observer = observe;
    const auto r = run(f, backend, o);
    end = {r.stop_reason, r.evaluations};
  };
  if (gradient)
    polish(GradientPolishOptions{}, run_gradient_polish);
  else
    polish(LeastSquaresPolishOptions{}, run_least_squares_polish);
  return end;
}

// The same for the polishes: a batch the stop cut short is no result, none of its
// evaluations is counted or seen, and the polish stops.
TEST(Polishes, ABatchDuringWhichTheStopFiredIsNoResult) {
  for (const bool gradient : {false, true}) {
    SCOPED_TRACE(gradient ? "ceres_lbfgs" : "ceres_lm");
    Analytic f = rosenbrock();  // with its residuals
    std::atomic<bool> stop{false};
    f.while_evaluating = [&, calls = f.calls] {
      if (*calls >= 12) stop = true;
      return stop.load();
    };
    long seen = 0;
    const PolishEnd end =
        polish_with_stop(gradient, f, stop, [&](const EvaluationRecord&) { ++seen; });
    EXPECT_EQ(end.reason.kind, StopReason::Kind::interrupted);
    EXPECT_LT(seen, 12);  // the batch that held call 12 is not seen
    EXPECT_EQ(end.evaluations, seen);
  }
}

// A stop that fires without cutting anything (an objective that cannot end its runs, e.g. a
// remote one) ends a polish after the batch in flight: no batch starts once that batch has
// been seen, the least-squares polish's final true-cost batch included.
TEST(Polishes, NoBatchStartsAfterTheStopFired) {
  for (const bool gradient : {false, true}) {
    SCOPED_TRACE(gradient ? "ceres_lbfgs" : "ceres_lm");
    Analytic f = rosenbrock();  // with its residuals
    std::atomic<bool> stop{false}, seen_since{false};
    std::atomic<int> started_after{0};
    f.while_evaluating = [&, calls = f.calls] {
      if (seen_since) ++started_after;
      if (*calls >= 12) stop = true;
      return false;  // never cut
    };
    long seen = 0;
    // the observer sees a batch once it has completed
    const PolishEnd end = polish_with_stop(gradient, f, stop, [&](const EvaluationRecord&) {
      ++seen;
      if (stop) seen_since = true;
    });
    EXPECT_EQ(end.reason.kind, StopReason::Kind::interrupted);
    EXPECT_GE(seen, 12);  // the batch in flight completed, and is kept
    EXPECT_EQ(started_after.load(), 0);
  }
}

// ---- the portfolio

PortfolioResult portfolio(const Objective& f, std::int64_t budget, PortfolioOptions options = {}) {
  LocalBackend backend;
  options.budget = budget;
  options.seed = 42;
  return run_portfolio(f, backend, options);
}

TEST(Portfolio, TheContinuedWinnerEqualsTheAlgorithmRunAloneWithItsWholeBudget) {
  // the continuation replays the race from memory, so it follows the same path as one
  // uninterrupted run of the winner with the race's and the continuation's budgets
  const Analytic f = branin();
  PortfolioOptions options;
  options.global_algorithms = {"GN_DIRECT_L", "GN_CRS2_LM"};
  options.global_share = 1.0;
  options.race_share = 0.5;
  options.polish_count = 0;
  options.pruning = false;
  const PortfolioResult r = portfolio(f, 400, options);
  ASSERT_EQ(r.global.size(), 3u);
  const NloptSearchResult& continued = r.global[2];
  std::size_t winner = r.global[1].best_cost < r.global[0].best_cost ? 1 : 0;
  EXPECT_EQ(continued.algorithm, r.global[winner].algorithm + " (continued)");
  EXPECT_LE(continued.best_cost, r.global[winner].best_cost);
  EXPECT_LE(r.simulations, 400);
  // the same search alone, with the budget the continued run saw in all
  LocalBackend backend;
  NloptSearchOptions alone;
  alone.algorithm = r.global[winner].algorithm;
  alone.budget = r.global[winner].simulations + continued.simulations;
  alone.job_seed = 42;
  alone.search_index = winner;
  const NloptSearchResult single = run_nlopt_search(f, backend, alone);
  EXPECT_EQ(single.best_cost, continued.best_cost);
  EXPECT_EQ(single.best_z, continued.best_z);
  EXPECT_EQ(single.simulations, r.global[winner].simulations + continued.simulations);
}

// Race mode as it was the default: four racers, the winner continued, Ceres polishes.
PortfolioOptions race_mode() {
  PortfolioOptions options;
  options.global_algorithms = {"LN_NELDERMEAD", "GN_DIRECT_L", "GN_CRS2_LM", "G_MLSL_LDS"};
  options.global_share = 0.7;
  options.race_share = 0.5;
  options.polish_algorithm = kCeresPolish;
  return options;
}

TEST(Portfolio, RosenbrockWithCeresPolish) {
  const Analytic f = rosenbrock();
  const PortfolioResult r = portfolio(f, 4000, race_mode());
  EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), 1e-6) << r.brief_report();
  EXPECT_LE(r.simulations, 4000);
  ASSERT_EQ(r.global.size(), 5u);  // four racers and the continued winner
  ASSERT_EQ(r.candidates.size(), 2u);
  EXPECT_GT(distance(r.candidates[0].z, r.candidates[1].z), 0.05 * 4.0 - 1e-12);
  EXPECT_LE(r.candidates[0].cost, r.candidates[1].cost);
  for (const auto& run : r.polish) {
    EXPECT_EQ(run.outcome().algorithm, "ceres_lm");
    EXPECT_LE(run.outcome().best_cost, run.candidate.cost);
  }
  // each racer gets race_share of the global stage's 70 %; the continuation gets what the
  // racers left of it (nothing is pruned here, so exactly the rest)
  // (a local racer, LN_NELDERMEAD, may converge and stop sooner)
  for (std::size_t i = 0; i < 4; ++i) {
    if (is_global_algorithm(r.global[i].algorithm))
      EXPECT_EQ(r.global[i].simulations, 4000 * 7 / 10 / 2 / 4) << r.global[i].algorithm;
    else
      EXPECT_LE(r.global[i].simulations, 4000 * 7 / 10 / 2 / 4) << r.global[i].algorithm;
  }
  EXPECT_LE(r.global[4].simulations, 4000 * 7 / 10 - 4 * (4000 * 7 / 10 / 2 / 4));
}

TEST(Portfolio, BraninWithoutResidualsPolishesWithBobyqa) {
  const Analytic f = branin();
  const PortfolioResult r = portfolio(f, 3000, race_mode());
  EXPECT_LT(distance_to_nearest(r.best_z, kBraninMinima), 1e-5) << r.brief_report();
  EXPECT_NEAR(r.best_cost, kBraninMin, 1e-9);
  EXPECT_LE(r.simulations, 3000);
  ASSERT_FALSE(r.polish.empty());
  for (const auto& run : r.polish) EXPECT_EQ(run.outcome().algorithm, "LN_BOBYQA");
}

// The cache is a speed-up that must not change what a search decides: the same search
// with and without it asks for the same points in the same order and is told the same
// values; with it, a point known before (the start) costs no simulation, so the same budget
// reaches further along that path.
TEST(ExactEvaluationCache, ASearchTakesTheSamePathWithAndWithoutIt) {
  Analytic f = branin();
  f.spe = 3;
  f.honour_prune = true;  // CRS2's and Nelder–Mead's trials are pruned (path-keeping bounds)
  const std::vector<double> start = {1.0, 1.0};
  struct Step {
    std::vector<double> z;
    double cost;
    EvaluationStatus status;
    int simulations;
  };
  for (const std::string algorithm : {"LN_NELDERMEAD", "LN_COBYLA", "GN_DIRECT_L", "GN_CRS2_LM"}) {
    SCOPED_TRACE(algorithm);
    const auto run = [&](const Objective& objective, std::vector<Step>& steps) {
      LocalBackend backend;
      NloptSearchOptions o;
      o.algorithm = algorithm;
      o.start = start;
      o.budget = 90;  // 30 evaluations: none of them converges before the budget ends
      o.pruning = true;
      o.job_seed = 7;
      o.observer = [&steps](const EvaluationRecord& r) {
        steps.push_back({std::vector<double>(r.z.begin(), r.z.end()), r.evaluation.cost,
                         r.evaluation.status, r.evaluation.simulations});
      };
      return run_nlopt_search(objective, backend, o);
    };
    std::vector<Step> plain, cached;
    const NloptSearchResult without = run(f, plain);
    ExactEvaluationCache cache(f);
    cache.remember(start, f.evaluate(start, INFINITY));
    const NloptSearchResult with = run(cache, cached);
    ASSERT_GE(cached.size(), plain.size());
    for (std::size_t k = 0; k < plain.size(); ++k) {
      ASSERT_EQ(cached[k].z, plain[k].z) << "evaluation " << k;
      // a remembered exact value where the plain search was told a pruned bound is the
      // only difference allowed, and the path above shows it changed nothing
      if (plain[k].status != EvaluationStatus::pruned) {
        ASSERT_EQ(cached[k].cost, plain[k].cost);
      }
    }
    EXPECT_LE(with.best_cost, without.best_cost);
    EXPECT_LE(with.simulations, 90);
    long free_steps = 0;
    for (const Step& s : cached) free_steps += s.simulations == 0 ? 1 : 0;
    if (algorithm != "GN_DIRECT_L") {  // DIRECT starts at the box's centre, not the start
      EXPECT_EQ(cached.front().z, start);
      EXPECT_EQ(cached.front().simulations, 0);  // answered from memory
      EXPECT_GE(free_steps, 1);
      EXPECT_GT(cached.size(), plain.size());  // the budget it saved went further
    }
  }
}

// CRS2 and Nelder–Mead with pruning ask many trials under a finite bound (the population's
// worst; the simplex's worst vertex or the reflection); with every point a search visits
// remembered exactly beforehand, each of those is answered with the exact value instead of a
// pruned bound, and its path is still the same.
TEST(ExactEvaluationCache, ExactAnswersToPrunedQueriesKeepThePath) {
  Analytic f = branin();
  f.spe = 3;
  f.honour_prune = true;
  struct Asked {
    std::vector<double> z;
    bool pruned;
  };
  for (const char* algorithm : {"GN_CRS2_LM", "LN_NELDERMEAD"}) {
    SCOPED_TRACE(algorithm);
    const auto run = [&](const Objective& objective, std::vector<Asked>& asked) {
      LocalBackend backend;
      NloptSearchOptions o;
      o.algorithm = algorithm;
      o.budget = 600;
      o.pruning = true;
      o.job_seed = 11;
      o.observer = [&](const EvaluationRecord& r) {
        asked.push_back({std::vector<double>(r.z.begin(), r.z.end()),
                         r.evaluation.status == EvaluationStatus::pruned});
      };
      return run_nlopt_search(objective, backend, o);
    };
    std::vector<Asked> plain, cached;
    run(f, plain);
    const auto pruned =
        std::count_if(plain.begin(), plain.end(), [](const Asked& a) { return a.pruned; });
    ASSERT_GT(pruned, 0);  // the bound was finite and used
    ExactEvaluationCache cache(f);
    for (const Asked& a : plain) cache.remember(a.z, f.evaluate(a.z, INFINITY));
    run(cache, cached);
    ASSERT_GE(cached.size(), plain.size());
    for (std::size_t k = 0; k < plain.size(); ++k) {
      ASSERT_EQ(cached[k].z, plain[k].z) << k;
      ASSERT_FALSE(cached[k].pruned) << k;  // answered exactly, from memory
    }
  }
}

TEST(ExactEvaluationCache, RemembersOnlyExactAnswers) {
  Analytic f = rosenbrock();
  f.spe = 2;
  f.honour_prune = true;
  const ExactEvaluationCache cache(f);
  const std::vector<double> z = {0.5, 0.5};
  const Evaluation pruned = cache.evaluate(z, 0.0);  // stopped after the first scenario
  EXPECT_EQ(pruned.status, EvaluationStatus::pruned);
  EXPECT_EQ(cache.size(), 0u);
  const Evaluation exact = cache.evaluate(z, INFINITY);
  EXPECT_EQ(exact.simulations, 2);
  EXPECT_EQ(cache.size(), 1u);
  const long calls = *f.calls;
  const Evaluation again = cache.evaluate(z, 0.0);  // any bound: the exact value, free
  EXPECT_EQ(*f.calls, calls);
  EXPECT_EQ(again.cost, exact.cost);
  EXPECT_EQ(again.status, EvaluationStatus::ok);
  EXPECT_EQ(again.simulations, 0);
}

// Chain mode (the default): each chain is its search run alone with its share, then the
// polish run alone from that search's best point with the rest, both through one cache of
// exact evaluations (the polish's start is known, so it costs nothing): bit for bit.
TEST(PortfolioChains, EachChainIsItsSearchThenItsPolishRunAlone) {
  const Analytic f = rosenbrock();
  PortfolioOptions options;      // GN_DIRECT_L and GN_CRS2_LM chains, NM polishes
  options.direct_stalls_at = 0;  // DIRECT-L at any budget (the rule: the next test)
  const PortfolioResult r = portfolio(f, 4000, options);
  options.budget = 4000;
  options.seed = 42;
  const std::vector<ChainPlan> plan = plan_chains(f, options, 0);
  ASSERT_EQ(plan.size(), 2u);
  ASSERT_EQ(r.global.size(), 2u);
  ASSERT_EQ(r.polish.size(), 2u);
  EXPECT_LE(r.simulations, 4000);
  for (std::size_t i = 0; i < 2; ++i) {
    SCOPED_TRACE(plan[i].algorithm);
    EXPECT_EQ(plan[i].budget, 2000);
    EXPECT_EQ(plan[i].search_budget, i == 0 ? 1000 : 1500);  // global_share, population_share
    LocalBackend backend;
    const ExactEvaluationCache cache(f);
    NloptSearchOptions alone;
    alone.algorithm = plan[i].algorithm;
    alone.budget = plan[i].search_budget;
    alone.job_seed = 42;
    alone.search_index = i;
    const NloptSearchResult search = run_nlopt_search(cache, backend, alone);
    EXPECT_EQ(search.best_z, r.global[i].best_z);
    EXPECT_EQ(search.best_cost, r.global[i].best_cost);
    EXPECT_EQ(search.simulations, r.global[i].simulations);
    // the polish starts at the search's best and spends what the search left of the chain
    const PolishRun& run = r.polish[i];
    EXPECT_EQ(run.candidate.z, search.best_z);
    EXPECT_EQ(run.outcome().search_index, 2 + i);
    NloptSearchOptions polish;
    polish.algorithm = "LN_NELDERMEAD";
    polish.start = search.best_z;
    polish.budget = plan[i].budget - search.simulations;
    polish.job_seed = 42;
    polish.search_index = 2 + i;
    polish.initial_step_jitter = options.polish_step_jitter;  // its first simplex: its seed's
    const NloptSearchResult local = run_nlopt_search(cache, backend, polish);
    EXPECT_EQ(local.history.front().simulations, 0);  // its start was known
    EXPECT_EQ(local.best_z, run.outcome().best_z);
    EXPECT_EQ(local.best_cost, run.outcome().best_cost);
    EXPECT_LE(run.outcome().best_cost, search.best_cost);
  }
  EXPECT_EQ(r.best_cost,
            std::min(r.polish[0].outcome().best_cost, r.polish[1].outcome().best_cost));
  EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), 1e-4) << r.brief_report();
}

// Where a chain affords direct_stalls_at · p evaluations, DIRECT-L's chain is another seed of
// the population search: its own search index, so another seed, and so another path.
TEST(PortfolioChains, WhereDirectWouldStallAnotherPopulationSeedRuns) {
  Analytic f = rosenbrock();  // p = 2: the default 80 evaluations per dimension is 160
  f.spe = 2;
  PortfolioOptions options;          // GN_DIRECT_L, GN_CRS2_LM
  options.budget = 2 * 160 * 2 - 1;  // chains of 319 simulations: 159 evaluations
  std::vector<ChainPlan> plan = plan_chains(f, options, 0);
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0].algorithm, "GN_DIRECT_L");
  options.budget = 2 * 160 * 2;  // 160 evaluations each
  plan = plan_chains(f, options, 0);
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0].algorithm, "GN_CRS2_LM");
  EXPECT_EQ(plan[1].algorithm, "GN_CRS2_LM");
  EXPECT_EQ(plan[0].search_budget, plan[1].search_budget);  // population_share, both
  const PortfolioResult r = portfolio(f, options.budget, options);
  ASSERT_EQ(r.global.size(), 2u);
  EXPECT_NE(r.global[0].seed, r.global[1].seed);
  EXPECT_NE(r.global[0].best_z, r.global[1].best_z);
  // 0: never; and without a population search in the list there is nothing to replace it
  options.direct_stalls_at = 0;
  EXPECT_EQ(plan_chains(f, options, 0)[0].algorithm, "GN_DIRECT_L");
  options.direct_stalls_at = 80;
  options.global_algorithms = {"GN_DIRECT_L", "LN_SBPLX"};
  EXPECT_EQ(plan_chains(f, options, 0)[0].algorithm, "GN_DIRECT_L");
  // MLSL's Sobol points ignore the seed: a second MLSL chain would repeat the first
  options.global_algorithms = {"GN_DIRECT_L", "G_MLSL_LDS"};
  EXPECT_EQ(plan_chains(f, options, 0)[0].algorithm, "GN_DIRECT_L");
  // a replacement that cannot pay for its minimum does not replace a DIRECT-L that can
  options.global_algorithms = {"GN_DIRECT_L", "GN_CRS2_LM"};
  options.population_share = 0.1;  // 32 simulations < 6(p + 1) evaluations × 2
  plan = plan_chains(f, options, 0);
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0].algorithm, "GN_DIRECT_L");
  EXPECT_EQ(plan[1].algorithm, kStandIn);
  options.population_share = 0.75;
  options.direct_stalls_at = -1;
  EXPECT_THROW(options.validate(f), std::invalid_argument);
}

// Above direct_max_parameters a DIRECT-L chain that would run is the local search from the
// start (kStandIn) with DIRECT-L's share; at or below, and with 0 (no limit), DIRECT-L runs.
// The other chains do not change: each is a pure function of its plan and seed.
TEST(PortfolioChains, AboveDirectMaxParametersDirectIsALocalSearchFromTheStart) {
  const auto sphere = [](std::size_t p) {
    return Analytic(Box{std::vector<double>(p, -1.0), std::vector<double>(p, 1.0)}, [](Point z) {
      double s = 0.0;
      for (const double v : z) s += sq(v - 0.3);
      return s;
    });
  };
  PortfolioOptions options;     // GN_DIRECT_L, GN_CRS2_LM; direct_max_parameters 6
  options.budget = 2 * 40 * 7;  // 40 evaluations per parameter a chain at p = 7: both pay
  const Analytic seven = sphere(7), six = sphere(6);
  std::vector<ChainPlan> plan = plan_chains(seven, options, 0);
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0].algorithm, kStandIn);
  EXPECT_EQ(plan[0].search_budget, plan[0].budget / 2);  // global_share, then the polish
  EXPECT_TRUE(plan[0].polishes);
  EXPECT_EQ(plan[1].algorithm, "GN_CRS2_LM");
  EXPECT_EQ(plan_chains(six, options, 0)[0].algorithm, "GN_DIRECT_L");
  // the CRS2 chain is the same with either first chain
  const PortfolioResult replaced = portfolio(seven, options.budget, options);
  options.direct_max_parameters = 0;  // no limit
  EXPECT_EQ(plan_chains(seven, options, 0)[0].algorithm, "GN_DIRECT_L");
  const PortfolioResult direct = portfolio(seven, options.budget, options);
  ASSERT_EQ(replaced.global.size(), 2u);
  ASSERT_EQ(direct.global.size(), 2u);
  EXPECT_EQ(replaced.global[1].best_z, direct.global[1].best_z);
  EXPECT_EQ(replaced.global[1].simulations, direct.global[1].simulations);
  EXPECT_EQ(replaced.global[0].algorithm, kStandIn);
  // two DIRECT-L entries: one local search from the start (a second would repeat it); the
  // other runs what a stalling DIRECT-L runs, another CRS2 seed, so the count of chains stays
  options.direct_max_parameters = 6;
  options.global_algorithms = {"GN_DIRECT_L", "GN_DIRECT_L", "GN_CRS2_LM"};
  options.budget = 3 * 40 * 7;
  plan = plan_chains(seven, options, 0);
  ASSERT_EQ(plan.size(), 3u);
  EXPECT_EQ(plan[0].algorithm, kStandIn);
  EXPECT_EQ(plan[1].algorithm, "GN_CRS2_LM");
  EXPECT_EQ(plan[2].algorithm, "GN_CRS2_LM");
  for (const ChainPlan& c : plan) EXPECT_EQ(c.budget, options.budget / 3);
  // the same with two seeds of each: four chains up to where DIRECT-L would stall (a chain
  // of 80 p evaluations), then four CRS2 chains; never fewer chains in between
  options.global_algorithms = {"GN_DIRECT_L", "GN_CRS2_LM"};
  options.seeds_per_algorithm = 2;
  for (const std::int64_t budget : {4 * 80 * 7 - 4, 4 * 80 * 7}) {
    options.budget = budget;
    plan = plan_chains(seven, options, 0);
    ASSERT_EQ(plan.size(), 4u) << budget;
    EXPECT_EQ(plan[0].algorithm, budget < 4 * 80 * 7 ? kStandIn : "GN_CRS2_LM") << budget;
    for (std::size_t k = 1; k < 4; ++k) EXPECT_EQ(plan[k].algorithm, "GN_CRS2_LM") << budget;
  }
  // without a population search to run instead, the second DIRECT-L is dropped and its
  // share goes to the first; alone, it is the stand-in: the whole budget, no planned polish
  options.global_algorithms = {"GN_DIRECT_L"};
  options.budget = 2 * 40 * 7;
  plan = plan_chains(seven, options, 0);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].algorithm, kStandIn);
  EXPECT_EQ(plan[0].budget, options.budget);
  EXPECT_EQ(plan[0].search_budget, options.budget);
  EXPECT_FALSE(plan[0].polishes);
  options.seeds_per_algorithm = 1;
  // two chains where neither DIRECT-L (2(2p + 1) = 30) nor CRS2 (6(p + 1) = 48) pays for its
  // share; one chain where DIRECT-L's does but CRS2's is not needed: the local search from
  // the start runs alone, so it is the local search alone with the whole budget, bit for bit
  options.global_algorithms = {"GN_DIRECT_L", "GN_CRS2_LM"};
  options.budget = 2 * 55;  // chains of 55: 27 < 30; alone 55 ≥ 30, and 0.75 × 110 ≥ 48
  plan = plan_chains(seven, options, 0);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].algorithm, kStandIn);
  EXPECT_EQ(plan[0].search_budget, options.budget);
  EXPECT_FALSE(plan[0].polishes);
  {
    options.seed = 42;
    const PortfolioResult lone = portfolio(seven, options.budget, options);
    LocalBackend backend;
    const NloptSearchResult alone = run_single_algorithm(seven, backend, kStandIn, options);
    EXPECT_EQ(lone.best_z, alone.best_z);
    EXPECT_EQ(lone.best_cost, alone.best_cost);
    options.seed = 0;
  }
  // where DIRECT-L cannot pay, the usual stand-in takes its place, once
  options.global_algorithms = {"GN_DIRECT_L", "GN_CRS2_LM"};
  options.budget = 2 * 20;  // chains of 20 < 2(2p + 1) = 30
  plan = plan_chains(seven, options, 0);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].algorithm, kStandIn);
  EXPECT_EQ(plan[0].budget, 40);
  options.direct_max_parameters = -1;
  EXPECT_THROW(options.validate(seven), std::invalid_argument);
}

TEST(PortfolioChains, ASearchTheBudgetCannotPayForIsALocalSearchFromTheStart) {
  Analytic f = rosenbrock();  // p = 2: DIRECT needs 2(2p + 1) = 10, CRS2 6(p + 1) = 18
  PortfolioOptions options;
  options.budget = 40;  // chains of 20: DIRECT's 10 pays, CRS2's 15 does not
  std::vector<ChainPlan> plan = plan_chains(f, options, 0);
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0].algorithm, "GN_DIRECT_L");
  EXPECT_TRUE(plan[0].polishes);
  EXPECT_EQ(plan[1].algorithm, kStandIn);  // the stand-in, with the whole chain
  EXPECT_EQ(plan[1].search_budget, 20);
  EXPECT_FALSE(plan[1].polishes);
  // the list's order does not decide who runs: the searches that can pay come first
  options.global_algorithms = {"GN_CRS2_LM", "GN_DIRECT_L"};
  plan = plan_chains(f, options, 0);
  ASSERT_EQ(plan.size(), 2u);
  EXPECT_EQ(plan[0].algorithm, "GN_DIRECT_L");
  EXPECT_EQ(plan[1].algorithm, kStandIn);
  // three population chains that cannot pay, even alone (0.75 × 20 < 18): one
  // local search (COBYLA) from the start with the whole budget; the others are dropped
  options.global_algorithms = {"GN_CRS2_LM", "GN_ISRES", "GN_ESCH"};
  options.budget = 20;
  plan = plan_chains(f, options, 0);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].algorithm, kStandIn);
  EXPECT_EQ(plan[0].budget, 20);
  const PortfolioResult r = portfolio(f, 20, options);
  ASSERT_EQ(r.global.size(), 1u);
  EXPECT_LE(r.simulations, 20);
  // a dropped chain's budget goes to the others: alone, CRS2 can pay at 30 (0.75 × 30 ≥ 18)
  options.budget = 30;
  plan = plan_chains(f, options, 0);
  ASSERT_EQ(plan.size(), 1u);
  EXPECT_EQ(plan[0].algorithm, "GN_CRS2_LM");
  EXPECT_EQ(plan[0].search_budget, 22);
  EXPECT_TRUE(plan[0].polishes);
  options.budget = 20;
  // ... and that is COBYLA alone with the whole budget, bit for bit
  options.seed = 42;
  LocalBackend backend;
  const NloptSearchResult alone = run_single_algorithm(f, backend, kStandIn, options);
  EXPECT_EQ(alone.best_z, r.best_z);
  EXPECT_EQ(alone.best_cost, r.best_cost);
  // a spe of 3 counts in simulations
  f.spe = 3;
  options.budget = 900;
  plan = plan_chains(f, options, 3);
  for (const ChainPlan& c : plan) EXPECT_LE(c.budget * 2, 897);
}

// Where the stand-in runs, the portfolio is that local search alone with the whole budget:
// the warm start it evaluates first is the search's start, known to the chain's cache.
TEST(PortfolioChains, TheStandInAfterTheWarmStartIsTheLocalSearchAloneBitForBit) {
  const Analytic f = rosenbrock();
  PortfolioOptions options;
  options.global_algorithms = {"GN_CRS2_LM", "GN_ISRES"};  // neither pays at 20
  options.start = std::vector<double>{-1.2, 1.0};
  const PortfolioResult r = portfolio(f, 20, options);
  ASSERT_TRUE(r.warm_start);
  ASSERT_EQ(r.global.size(), 1u);
  EXPECT_EQ(r.global[0].algorithm, kStandIn);
  EXPECT_EQ(r.simulations, 20);
  options.budget = 20;
  options.seed = 42;
  LocalBackend backend;
  const NloptSearchResult alone = run_single_algorithm(f, backend, kStandIn, options);
  EXPECT_EQ(alone.simulations, 20);
  EXPECT_EQ(r.global[0].evaluations, alone.evaluations);
  EXPECT_EQ(r.global[0].best_z, alone.best_z);
  EXPECT_EQ(r.best_cost, alone.best_cost);
  // below p + 1 evaluations no simplex can be built: the start, then Sobol points
  const PortfolioResult few = portfolio(f, 3, options);
  ASSERT_EQ(few.global.size(), 1u);
  EXPECT_EQ(few.global[0].algorithm, kSamplingStandIn);
  options.budget = 3;
  const NloptSearchResult sampled = run_single_algorithm(f, backend, kSamplingStandIn, options);
  EXPECT_EQ(few.simulations, 3);
  EXPECT_EQ(few.global[0].best_z, sampled.best_z);
  EXPECT_EQ(few.best_cost, sampled.best_cost);
  EXPECT_EQ(few.global[0].evaluations, 3);  // the start (known, free), then two Sobol points
}

// A local search that converges with budget left hands the rest to the chain's polish.
TEST(PortfolioChains, AStandInThatConvergesEarlyIsPolishedWithWhatItLeft) {
  const Analytic f({{-1.0}, {1.0}}, [](Point z) { return sq(z[0] - 0.3); });
  PortfolioOptions options;
  options.global_algorithms = {"GN_CRS2_LM"};
  options.population_share = 0.1;  // 10 < 6(p + 1) = 12: CRS2 cannot pay
  options.xtol_rel = 1e-3;         // COBYLA converges long before 100
  const PortfolioResult r = portfolio(f, 100, options);
  ASSERT_EQ(r.global.size(), 1u);
  EXPECT_EQ(r.global[0].algorithm, kStandIn);
  EXPECT_LT(r.global[0].simulations, 100 - 2 * 2);  // left at least the polish's minimum
  ASSERT_EQ(r.polish.size(), 1u);
  EXPECT_EQ(r.polish[0].candidate.z, r.global[0].best_z);
  EXPECT_EQ(r.polish[0].outcome().history.front().simulations, 0);  // its start was known
  EXPECT_LE(r.simulations, 100);
  EXPECT_LE(r.best_cost, r.global[0].best_cost);
}

TEST(PortfolioChains, ADifferentSeedExploresDifferently) {
  const Analytic f = branin();
  PortfolioOptions options;
  options.budget = 400;
  LocalBackend backend;
  std::vector<std::vector<double>> population_bests;
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    options.seed = seed;
    const PortfolioResult r = run_portfolio(f, backend, options);
    population_bests.push_back(r.global[1].best_z);  // the GN_CRS2_LM chain
    const PortfolioResult again = run_portfolio(f, backend, options);
    EXPECT_EQ(again.global[1].best_z, r.global[1].best_z);  // a seed is a seed
    EXPECT_EQ(again.best_z, r.best_z);
  }
  EXPECT_NE(population_bests[0], population_bests[1]);
  EXPECT_NE(population_bests[1], population_bests[2]);
}

TEST(Portfolio, OrderedQuadratic) {
  const Analytic f = ordered_quadratic();
  const PortfolioResult r = portfolio(f, 2000);
  EXPECT_LT(distance(r.best_z, kOrderedMin), 1e-6) << r.brief_report();
  EXPECT_NEAR(r.best_cost, kOrderedMinCost, 1e-9);
}

TEST(Portfolio, BudgetHoldsWithSeveralSimulationsPerEvaluation) {
  Analytic f = rosenbrock();
  f.spe = 3;
  f.honour_prune = true;
  CountingBackend backend;
  PortfolioOptions options;
  options.budget = 3001;
  options.seeds_per_algorithm = 2;
  const PortfolioResult r = run_portfolio(f, backend, options);
  EXPECT_LE(r.simulations, 3001);
  EXPECT_EQ(backend.points(), r.evaluations);
  std::int64_t sum = 0;
  for (const auto& g : r.global) sum += g.simulations;
  for (const auto& p : r.polish) sum += p.outcome().simulations;
  EXPECT_EQ(sum, r.simulations);
  // four CRS2 chains (80 evaluations per dimension pay): the valley's floor, not its end
  EXPECT_LT(r.best_cost, 1e-7) << r.brief_report();
  EXPECT_LT(distance(r.best_z, std::vector<double>{1.0, 1.0}), 1e-3) << r.brief_report();
}

TEST(Portfolio, FailedRegionIsSurvived) {
  Analytic f = branin();
  f.fails = [](Point z) { return z[0] > 5.0; };  // one of the three minima is lost
  const PortfolioResult r = portfolio(f, 3000);
  std::int64_t failed = 0;
  for (const auto& g : r.global) failed += g.status_counts.failed;
  EXPECT_GT(failed, 0);
  EXPECT_NEAR(r.best_cost, kBraninMin, 1e-9) << r.brief_report();
  EXPECT_EQ(r.best_status, EvaluationStatus::ok);
  EXPECT_LE(r.best_z[0], 5.0);
}

TEST(Portfolio, WarmStartAtTheMinimumWinsTies) {
  const Analytic f = rosenbrock();
  PortfolioOptions options;
  options.start = std::vector<double>{1.0, 1.0};
  const PortfolioResult r = portfolio(f, 2000, options);
  ASSERT_TRUE(r.warm_start.has_value());
  EXPECT_EQ(r.best_cost, 0.0);
  EXPECT_EQ(r.best_stage, 0);
  EXPECT_EQ(r.best_search, Candidate::warm_start);
  ASSERT_FALSE(r.candidates.empty());
  EXPECT_EQ(r.candidates[0].search_index, Candidate::warm_start);
}

TEST(Portfolio, AWarmStartDuringWhichTheStopFiredIsNoResult) {
  Analytic f = branin();
  std::atomic<bool> stop{false};
  f.while_evaluating = [&] { return stop = true; };
  PortfolioOptions o;
  o.start = {1.0, 1.0};
  o.stop = &stop;
  long seen = 0;
  o.observer = [&](const EvaluationRecord&) { ++seen; };
  const PortfolioResult r = portfolio(f, 400, o);
  EXPECT_FALSE(r.warm_start.has_value());
  EXPECT_EQ(seen, 0);
  EXPECT_EQ(r.evaluations, 0);
  EXPECT_TRUE(r.interrupted);
  EXPECT_EQ(r.best_z, *o.start);  // nothing evaluated: the start, at no known cost
  // and the report says so, rather than "best inf"
  EXPECT_EQ(r.brief_report().find("inf"), std::string::npos) << r.brief_report();
  EXPECT_NE(r.brief_report().find("best none"), std::string::npos) << r.brief_report();
}

TEST(Portfolio, StopFlagInterrupts) {
  const Analytic f = branin();
  std::atomic<bool> stop{false};
  std::atomic<int> count{0};
  PortfolioOptions options;
  options.stop = &stop;
  options.observer = [&](const EvaluationRecord&) {
    if (++count == 100) stop = true;
  };
  const PortfolioResult r = portfolio(f, 20000, options);
  EXPECT_TRUE(r.interrupted);
  EXPECT_LT(r.evaluations, 100 + 4 * 2);  // each search stops at its next evaluation
  EXPECT_TRUE(r.polish.empty());
  EXPECT_TRUE(std::isfinite(r.best_cost));
}

TEST(Portfolio, SameBitsOnOneAndTwoThreads) {
  Analytic rosen = rosenbrock();
  rosen.spe = 4;
  rosen.honour_prune = true;
  rosen.nested_parallel = true;
  Analytic bran = branin();
  bran.honour_prune = true;
  bran.spe = 4;
  bran.nested_parallel = true;
  bran.fails = [](Point z) { return z[0] > 8.0 && z[1] < 5.0; };
  for (const Analytic* f : {&rosen, &bran}) {
    for (const double race_share : {1.0, 0.5}) {  // chain mode, race mode
      for (const char* polish : {"LN_NELDERMEAD", kGradientPolish}) {
        SCOPED_TRACE(std::to_string(race_share) + " " + polish);
        PortfolioOptions options;
        options.polish_algorithm = polish;
        options.global_algorithms = {"GN_DIRECT_L", "GN_CRS2_LM", "GN_ISRES", "GN_ESCH",
                                     "G_MLSL_LDS"};
        options.seeds_per_algorithm = 2;
        options.polish_count = 3;
        options.race_share = race_share;
        options.start = std::vector<double>(f->box().size(), 0.5);
        std::vector<PortfolioResult> runs;
        for (int threads : {1, 2, 1, 2}) {
          tbb::global_control control(tbb::global_control::max_allowed_parallelism,
                                      static_cast<std::size_t>(threads));
          runs.push_back(portfolio(*f, 6000, options));
        }
        for (std::size_t k = 1; k < runs.size(); ++k) {
          SCOPED_TRACE("run " + std::to_string(k));
          const PortfolioResult& a = runs[0];
          const PortfolioResult& b = runs[k];
          EXPECT_EQ(a.best_z, b.best_z);
          EXPECT_EQ(a.best_cost, b.best_cost);
          EXPECT_EQ(a.best_stage, b.best_stage);
          EXPECT_EQ(a.best_search, b.best_search);
          EXPECT_EQ(a.simulations, b.simulations);
          EXPECT_EQ(a.evaluations, b.evaluations);
          ASSERT_EQ(a.global.size(), b.global.size());
          for (std::size_t i = 0; i < a.global.size(); ++i)
            expect_same(a.global[i], b.global[i], "global " + std::to_string(i));
          ASSERT_EQ(a.candidates.size(), b.candidates.size());
          for (std::size_t j = 0; j < a.candidates.size(); ++j) {
            EXPECT_EQ(a.candidates[j].z, b.candidates[j].z);
            EXPECT_EQ(a.candidates[j].search_index, b.candidates[j].search_index);
          }
          ASSERT_EQ(a.polish.size(), b.polish.size());
          for (std::size_t j = 0; j < a.polish.size(); ++j)
            expect_same(a.polish[j].outcome(), b.polish[j].outcome(),
                        "polish " + std::to_string(j));
        }
      }
    }
  }
}

TEST(Portfolio, SingleAlgorithmAloneGetsTheWholeBudget) {
  const Analytic f = branin();
  PortfolioOptions options;
  options.budget = 2500;
  LocalBackend backend;
  const NloptSearchResult r = run_single_algorithm(f, backend, "GN_DIRECT_L", options);
  EXPECT_EQ(r.simulations, 2500);
  EXPECT_NEAR(r.best_cost, kBraninMin, 1e-8);
  EXPECT_THROW(run_single_algorithm(f, backend, "LN_NOPE", options), std::invalid_argument);
}

TEST(Portfolio, InvalidOptionsNameTheKey) {
  const Analytic f = branin();
  PortfolioOptions options;
  options.global_algorithms = {"GN_DIRECT_L", "GN_BAD"};
  try {
    portfolio(f, 100, options);
    FAIL() << "no exception";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("global_algorithms[1]"), std::string::npos) << e.what();
  }
  options = {};
  options.global_share = 1.5;
  EXPECT_THROW(portfolio(f, 100, options), std::invalid_argument);
}

// ---- the local backend

TEST(LocalBackend, ResultsStayWithTheirPoints) {
  const Analytic f = rosenbrock();
  std::vector<std::vector<double>> points;
  for (int i = 0; i < 64; ++i) points.push_back({-2.0 + 0.06 * i, 1.0 - 0.03 * i});
  LocalBackend backend;
  std::vector<Evaluation> out(points.size());
  backend.evaluate(f, points, INFINITY, out);
  std::vector<std::vector<double>> residuals;
  std::vector<Evaluation> rout(points.size());
  backend.residuals(f, points, residuals, rout);
  ASSERT_EQ(residuals.size(), points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    EXPECT_EQ(out[i].cost, f.exact(points[i]));
    ASSERT_EQ(residuals[i].size(), 2u);
    EXPECT_EQ(residuals[i][1], 1.0 - points[i][0]);
  }
  std::vector<Evaluation> wrong(3);
  EXPECT_THROW(backend.evaluate(f, points, INFINITY, wrong), std::invalid_argument);
}
