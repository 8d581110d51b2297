#include "syntune/optimisers/least_squares_polish.hpp"

#include "syntune/optimisers/stop_reason.hpp"

#include "ceres_stop_reason.hpp"
#include "finite_difference.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <stdexcept>

namespace syntune::optimisers {

namespace {

using detail::Stencil;
using detail::stencil;

bool all_finite(const std::vector<double>& r) {
  return std::all_of(r.begin(), r.end(), [](double v) { return std::isfinite(v); });
}

bool usable(const Evaluation& e, const std::vector<double>& r) {
  return e.status != EvaluationStatus::failed && all_finite(r);
}

// Everything the cost function and the callback share; lives on the polish's stack.
class PolishState {
 public:
  PolishState(const Objective& objective, EvaluationBackend& backend,
              const LeastSquaresPolishOptions& options, LeastSquaresPolishResult& result,
              std::int64_t ceres_budget)
      : objective_(objective),
        backend_(backend),
        options_(options),
        result_(result),
        p_(objective.dimension()),
        m_(objective.residual_count()),
        spe_(objective.simulations_per_evaluation()),
        ceres_budget_(ceres_budget) {}

  std::size_t dimension() const { return p_; }
  std::size_t residual_count() const { return m_; }
  OwnStop stop() const { return stop_; }
  const std::string& error() const { return error_; }
  void set_stop(OwnStop why) {
    if (stop_ == OwnStop::none) stop_ = why;
  }
  void fail(const char* what) {
    error_ = what;
    set_stop(OwnStop::error);
  }

  /// Simulations one more iteration may cost: a trial point and 2p probes.
  std::int64_t iteration_cost() const {
    return static_cast<std::int64_t>(2 * p_ + 1) * static_cast<std::int64_t>(spe_);
  }
  std::int64_t remaining() const { return ceres_budget_ - result_.simulations; }

  /// The stop flag and the deadline.
  void poll() {
    if (stop_ == OwnStop::none) stop_ = options_.fired();
  }

  ceres::CallbackReturnType after_iteration() {
    poll();
    if (stop_ == OwnStop::none && remaining() < iteration_cost()) set_stop(OwnStop::budget);
    return stop_ == OwnStop::none ? ceres::SOLVER_CONTINUE : ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }

  /// Ceres' answer once the polish has stopped, at z: for a trial point (not `cached`) a
  /// failure, which Ceres rejects, the callback then ending the solve; for the Jacobian at
  /// the point Ceres has just accepted, rather than fail the solve (Ceres would then
  /// discard its progress), the last residuals and Jacobian, the callback ending the solve
  /// after this iteration.
  bool stopped_answer(bool cached, double* r, double* jacobian) const {
    if (!cached) return false;
    std::copy(centre_r_.begin(), centre_r_.end(), r);
    if (jacobian == nullptr) return true;
    if (jacobian_valid_)
      std::copy(jacobian_.begin(), jacobian_.end(), jacobian);
    else
      std::fill(jacobian, jacobian + m_ * p_, 0.0);
    return true;
  }

  /// Residuals at z into r (size m) and, if jacobian is not null, the row-major m × p
  /// Jacobian, all from one backend batch. False when the centre failed, or when the
  /// budget cannot pay for a new centre.
  bool evaluate(const double* z, double* r, double* jacobian) {
    const auto at = [&](const std::vector<double>& v) {
      return std::equal(v.begin(), v.end(), z, z + p_);
    };
    // Ceres asks again for the Jacobian at a point (e.g. in its bounded line search)
    if (jacobian != nullptr && jacobian_valid_ && at(jacobian_z_)) {
      std::copy(jacobian_r_.begin(), jacobian_r_.end(), r);
      std::copy(jacobian_.begin(), jacobian_.end(), jacobian);
      return true;
    }
    points_.clear();
    const bool cached = centre_valid_ && at(centre_z_);
    if (!cached) points_.emplace_back(z, z + p_);
    stencils_.assign(p_, Stencil{});
    probe_index_.assign(p_, 0);
    if (jacobian != nullptr) add_probes(z);
    const auto batch_cost =
        static_cast<std::int64_t>(points_.size()) * static_cast<std::int64_t>(spe_);
    poll();
    if (stop_ == OwnStop::none && batch_cost > remaining()) set_stop(OwnStop::budget);
    if (stop_ != OwnStop::none) return stopped_answer(cached, r, jacobian);
    if (!points_.empty()) {
      evaluations_.assign(points_.size(), Evaluation{});
      backend_.residuals(objective_, points_, residuals_, evaluations_);
      // the stop cut one short (Evaluation::interrupted): none of the batch is a result
      if (any_interrupted(evaluations_)) {
        poll();
        set_stop(OwnStop::interrupted);  // when poll() found neither the flag nor the deadline
        return stopped_answer(cached, r, jacobian);
      }
      for (std::size_t k = 0; k < points_.size(); ++k) {
        const std::int64_t sequence = result_.evaluations;
        result_.count(evaluations_[k]);
        note_true_cost(points_[k], evaluations_[k]);
        if (options_.observer)
          options_.observer({options_.search_index, sequence, points_[k], evaluations_[k]});
      }
    }
    if (!cached) {
      if (!usable(evaluations_[0], residuals_[0])) {
        centre_valid_ = false;
        return false;
      }
      centre_z_.assign(z, z + p_);
      centre_r_ = residuals_[0];
      centre_valid_ = true;
      double surrogate = 0.0;
      for (const double v : centre_r_) surrogate += v * v;
      if (surrogate < best_surrogate_) {
        best_surrogate_ = surrogate;
        best_surrogate_z_ = centre_z_;
        result_.surrogate_history.push_back({result_.simulations, surrogate});
      }
    }
    std::copy(centre_r_.begin(), centre_r_.end(), r);
    if (jacobian == nullptr) return true;
    fill_jacobian(z, jacobian);
    jacobian_z_ = centre_z_;
    jacobian_r_ = centre_r_;
    jacobian_.assign(jacobian, jacobian + m_ * p_);
    jacobian_valid_ = true;
    return true;
  }

  /// The first Jacobian, at the start, before Ceres asks for it (it then finds it
  /// cached). False if the start's run failed.
  bool prime(const std::vector<double>& z) {
    std::vector<double> r(m_), jacobian(m_ * p_);
    return evaluate(z.data(), r.data(), jacobian.data());
  }

  /// The centre with the lowest Σr² so far (empty if none): where Ceres stands.
  const std::vector<double>& best_surrogate_point() const { return best_surrogate_z_; }

  /// The lowest true cost among every residual call (centres and probes: residuals()
  /// returns the point's true cost beside its residuals), with its point and status; the
  /// first of equal costs. +inf when every call failed.
  double best_true_cost() const { return best_true_cost_; }
  const std::vector<double>& best_true_point() const { return best_true_z_; }
  EvaluationStatus best_true_status() const { return best_true_status_; }

 private:
  void note_true_cost(const std::vector<double>& z, const Evaluation& e) {
    if (e.status == EvaluationStatus::failed || e.status == EvaluationStatus::pruned) return;
    if (!(e.cost < best_true_cost_)) return;
    best_true_cost_ = e.cost;
    best_true_z_ = z;
    best_true_status_ = e.status;
  }

  void add_probes(const double* z) {
    const Box& box = objective_.box();
    for (std::size_t i = 0; i < p_; ++i) {
      stencils_[i] = stencil(z[i], box.lower[i], box.upper[i], options_.rel_step);
      if (!stencils_[i].has_probes) continue;
      probe_index_[i] = points_.size();
      for (const double offset : {stencils_[i].a, stencils_[i].b}) {
        std::vector<double> probe(z, z + p_);
        probe[i] = std::clamp(z[i] + offset, box.lower[i], box.upper[i]);
        points_.push_back(std::move(probe));
      }
      // the offsets actually taken, after rounding and clamping
      stencils_[i].a = points_[probe_index_[i]][i] - z[i];
      stencils_[i].b = points_[probe_index_[i] + 1][i] - z[i];
      if (stencils_[i].a == 0.0 || stencils_[i].b == 0.0 || stencils_[i].a == stencils_[i].b) {
        stencils_[i].has_probes = false;  // no width left to difference over
        points_.resize(probe_index_[i]);
      }
    }
  }

  void fill_jacobian(const double* z, double* jacobian) const {
    const Box& box = objective_.box();
    const std::vector<double>& r0 = centre_r_;
    std::vector<double> column(m_);
    for (std::size_t i = 0; i < p_; ++i) {
      const Stencil& s = stencils_[i];
      detail::DerivativeWeights w;  // d/dz_i r ≈ c0·r0 + ca·r(a) + cb·r(b)
      const std::size_t k = probe_index_[i];
      if (s.has_probes)
        w = detail::derivative_weights(s, usable(evaluations_[k], residuals_[k]),
                                       usable(evaluations_[k + 1], residuals_[k + 1]));
      double gradient = 0.0;  // ∂(½Σr²)/∂z_i
      for (std::size_t row = 0; row < m_; ++row) {
        double d = 0.0;
        if (w.uses_a || w.uses_b) {
          d = w.c0 * r0[row];
          if (w.uses_a) d += w.ca * residuals_[k][row];
          if (w.uses_b) d += w.cb * residuals_[k + 1][row];
        }
        column[row] = d;
        gradient += d * r0[row];
      }
      // active set: on a bound, with the cost falling outwards, the coordinate is held
      const bool held =
          (z[i] <= box.lower[i] && gradient > 0.0) || (z[i] >= box.upper[i] && gradient < 0.0);
      for (std::size_t row = 0; row < m_; ++row) jacobian[row * p_ + i] = held ? 0.0 : column[row];
    }
  }

  const Objective& objective_;
  EvaluationBackend& backend_;
  const LeastSquaresPolishOptions& options_;
  LeastSquaresPolishResult& result_;
  std::size_t p_;
  std::size_t m_;
  int spe_;
  std::int64_t ceres_budget_;
  OwnStop stop_ = OwnStop::none;
  std::string error_;
  // the last centre evaluated, reused when Ceres then asks for the Jacobian there
  bool centre_valid_ = false;
  std::vector<double> centre_z_;
  std::vector<double> centre_r_;
  // the last Jacobian, with its point and residuals
  bool jacobian_valid_ = false;
  std::vector<double> jacobian_z_;
  std::vector<double> jacobian_r_;
  std::vector<double> jacobian_;
  double best_surrogate_ = INFINITY;
  std::vector<double> best_surrogate_z_;
  double best_true_cost_ = INFINITY;
  std::vector<double> best_true_z_;
  EvaluationStatus best_true_status_ = EvaluationStatus::ok;
  // scratch
  std::vector<std::vector<double>> points_;
  std::vector<std::vector<double>> residuals_;
  std::vector<Evaluation> evaluations_;
  std::vector<Stencil> stencils_;
  std::vector<std::size_t> probe_index_;
};

class ProbeCostFunction final : public ceres::CostFunction {
 public:
  explicit ProbeCostFunction(PolishState& state) : state_(state) {
    set_num_residuals(static_cast<int>(state.residual_count()));
    mutable_parameter_block_sizes()->push_back(static_cast<std::int32_t>(state.dimension()));
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    try {
      return state_.evaluate(parameters[0], residuals,
                             jacobians != nullptr ? jacobians[0] : nullptr);
    } catch (const std::exception& e) {
      state_.fail(e.what());
    } catch (...) {
      state_.fail("unknown exception");
    }
    return false;
  }

 private:
  PolishState& state_;
};

class StopCallback final : public ceres::IterationCallback {
 public:
  explicit StopCallback(PolishState& state) : state_(state) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary&) override {
    return state_.after_iteration();
  }

 private:
  PolishState& state_;
};

}  // namespace

void LeastSquaresPolishOptions::validate(const Objective& objective) const {
  const std::string where = "least_squares_polish.";
  if (objective.residual_count() == 0)
    throw std::invalid_argument(where + "the objective has no residual form");
  validate_common(objective, where);
}

LeastSquaresPolishResult run_least_squares_polish(const Objective& objective,
                                                  EvaluationBackend& backend,
                                                  const LeastSquaresPolishOptions& options) {
  options.validate(objective);
  const std::int64_t spe = objective.simulations_per_evaluation();
  const Box& box = objective.box();
  const std::size_t p = box.size();

  LeastSquaresPolishResult result;
  result.algorithm = "ceres_lm";
  result.search_index = options.search_index;
  result.start_z = options.start;

  // the final true-cost evaluation(s) are paid for first
  const std::int64_t reserved = spe * (options.start_cost ? 1 : 2);
  PolishState state(objective, backend, options, result, options.budget - reserved);

  std::vector<double> x = options.start;
  ceres::Solver::Summary summary;
  if (const OwnStop fired = options.fired(); fired != OwnStop::none) {
    result.stop_reason = StopReason::own(fired);
    result.message = "stopped before the first iteration";
  } else if (state.remaining() < state.iteration_cost()) {
    result.stop_reason = StopReason::own(OwnStop::budget);
    result.message = "the budget cannot pay for one Jacobian";
  } else if (!state.prime(x)) {
    // a start whose run fails gives Ceres nothing to work with (and Ceres would log
    // the failure to stderr)
    result.stop_reason = state.stop() != OwnStop::none
                             ? StopReason::own(state.stop(), state.error())
                             : StopReason::of(StopReason::Kind::failed, "start failed");
    result.message = "no residuals at the start";
  } else {
    ProbeCostFunction cost(state);
    StopCallback callback(state);
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    problem.AddResidualBlock(&cost, nullptr, x.data());
    for (std::size_t i = 0; i < p; ++i) {
      problem.SetParameterLowerBound(x.data(), static_cast<int>(i), box.lower[i]);
      problem.SetParameterUpperBound(x.data(), static_cast<int>(i), box.upper[i]);
    }
    ceres::Solver::Options solver;
    solver.minimizer_type = ceres::TRUST_REGION;
    solver.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
    solver.linear_solver_type = ceres::DENSE_QR;
    solver.num_threads = 1;
    solver.logging_type = ceres::SILENT;
    solver.minimizer_progress_to_stdout = false;
    solver.max_num_iterations = options.max_iterations;
    solver.function_tolerance = options.function_tolerance;
    solver.gradient_tolerance = options.gradient_tolerance;
    solver.parameter_tolerance = options.parameter_tolerance;
    solver.callbacks.push_back(&callback);
    std::string invalid;
    if (!solver.IsValid(&invalid))
      throw std::invalid_argument("least_squares_polish: Ceres options: " + invalid);
    ceres::Solve(solver, &problem, &summary);
    result.termination_type = ceres::TerminationTypeToString(summary.termination_type);
    result.message = summary.message;
    result.iterations =
        std::max(0, summary.num_successful_steps) + std::max(0, summary.num_unsuccessful_steps);
    result.stop_reason = state.stop() != OwnStop::none
                             ? StopReason::own(state.stop(), state.error())
                             : detail::ceres_stop_reason(summary);
    // after a failure Ceres hands back the start; its best point is still worth a look
    if (!summary.IsSolutionUsable() && !state.best_surrogate_point().empty())
      x = state.best_surrogate_point();
  }
  result.final_z = x;

  // true costs: the final point (unless it is the start) and the start (unless known)
  const bool moved = x != options.start;
  std::vector<std::vector<double>> points;
  if (moved) points.push_back(x);
  if (!options.start_cost) points.push_back(options.start);
  std::vector<Evaluation> evaluations(points.size());
  EvaluationStatus start_status = EvaluationStatus::ok;
  result.start_cost = options.start_cost.value_or(INFINITY);
  // not once the stop fired: the job is ending, and the batch would only delay it
  if (!points.empty() && options.fired() == OwnStop::none &&
      result.simulations + static_cast<std::int64_t>(points.size()) * spe <= options.budget) {
    backend.evaluate(objective, points, INFINITY, evaluations);
    // the stop cut one short (Evaluation::interrupted): not a cost at all
    if (any_interrupted(evaluations)) {
      points.clear();
      evaluations.clear();
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::int64_t sequence = result.evaluations;
      result.count(evaluations[k]);
      if (options.observer)
        options.observer({options.search_index, sequence, points[k], evaluations[k]});
    }
    if (!options.start_cost && !evaluations.empty()) {
      result.start_cost = evaluations.back().cost;
      start_status = evaluations.back().status;
    }
  }
  result.final_cost =
      moved ? (evaluations.empty() ? INFINITY : evaluations.front().cost) : result.start_cost;
  result.improved = moved && result.final_cost < result.start_cost;

  result.best_z = result.start_z;
  result.best_cost = result.start_cost;
  result.best_status = start_status;
  if (std::isfinite(result.start_cost)) result.history.push_back({0, result.start_cost});
  if (result.improved) {
    result.best_z = result.final_z;
    result.best_cost = result.final_cost;
    result.best_status = evaluations.front().status;
    result.history.push_back({result.simulations, result.final_cost});
  }
  // a Jacobian probe (or an earlier centre) may be better than where Ceres ended: keep it
  if (state.best_true_cost() < result.best_cost) {
    result.best_z = state.best_true_point();
    result.best_cost = state.best_true_cost();
    result.best_status = state.best_true_status();
    result.best_from_probe = true;
    result.history.push_back({result.simulations, result.best_cost});
  }
  return result;
}

}  // namespace syntune::optimisers
