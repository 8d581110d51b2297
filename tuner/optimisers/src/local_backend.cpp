#include "syntune/optimisers/local_backend.hpp"

#include <stdexcept>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/partitioner.h>
#include <tbb/task_arena.h>

namespace syntune::optimisers {

namespace {

// Runs body(i) for every i < n, one task per index, isolated from unrelated work.
template <typename Body>
void for_each_point(std::size_t n, const Body& body) {
  if (n == 0) return;
  tbb::this_task_arena::isolate([&] {
    // isolated even for one point: the objective may itself run parallel work (e.g. one
    // task per scenario), and its waiting thread must not pick up another search
    if (n == 1) {
      body(std::size_t{0});
      return;
    }
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, n, 1),
        [&](const tbb::blocked_range<std::size_t>& range) {
          for (std::size_t i = range.begin(); i != range.end(); ++i) body(i);
        },
        tbb::simple_partitioner());
  });
}

void check_sizes(std::size_t points, std::size_t out, const char* what) {
  if (points != out)
    throw std::invalid_argument(std::string("LocalBackend::") + what + ": " +
                                std::to_string(points) + " points but " + std::to_string(out) +
                                " result slots");
}

}  // namespace

void LocalBackend::evaluate(const Objective& objective, std::span<const std::vector<double>> points,
                            double prune_above, std::span<Evaluation> out) {
  check_sizes(points.size(), out.size(), "evaluate");
  for_each_point(points.size(), [&](std::size_t i) {
    out[i] = objective.evaluate(std::span<const double>(points[i]), prune_above);
  });
}

void LocalBackend::residuals(const Objective& objective,
                             std::span<const std::vector<double>> points,
                             std::vector<std::vector<double>>& residuals,
                             std::span<Evaluation> out) {
  check_sizes(points.size(), out.size(), "residuals");
  const std::size_t m = objective.residual_count();
  residuals.resize(points.size());
  for (auto& r : residuals) r.assign(m, 0.0);
  for_each_point(points.size(), [&](std::size_t i) {
    out[i] =
        objective.residuals(std::span<const double>(points[i]), std::span<double>(residuals[i]));
  });
}

}  // namespace syntune::optimisers
