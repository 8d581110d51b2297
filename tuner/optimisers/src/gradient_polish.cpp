#include "syntune/optimisers/gradient_polish.hpp"

#include "syntune/optimisers/stop_reason.hpp"

#include "ceres_stop_reason.hpp"
#include "finite_difference.hpp"

#include <ceres/ceres.h>

#include <algorithm>
#include <cmath>
#include <exception>
#include <optional>
#include <stdexcept>

namespace syntune::optimisers {

namespace {

// z_i = l + (u − l)(1 − cos y_i)/2 and back; y0 maps to the start exactly.
class BoxMap {
 public:
  BoxMap(const Box& box, const std::vector<double>& start) : box_(box), start_(start) {
    y0_.resize(start.size());
    for (std::size_t i = 0; i < start.size(); ++i) {
      const double width = box.upper[i] - box.lower[i];
      const double t = width > 0.0 ? (start[i] - box.lower[i]) / width : 0.0;
      y0_[i] = std::acos(std::clamp(1.0 - 2.0 * t, -1.0, 1.0));
    }
  }
  const std::vector<double>& y0() const { return y0_; }

  std::vector<double> z(const double* y) const {
    if (std::equal(y0_.begin(), y0_.end(), y)) return start_;
    std::vector<double> out(y0_.size());
    for (std::size_t i = 0; i < out.size(); ++i) {
      const double width = box_.upper[i] - box_.lower[i];
      out[i] = std::clamp(box_.lower[i] + width * 0.5 * (1.0 - std::cos(y[i])), box_.lower[i],
                          box_.upper[i]);
    }
    return out;
  }
  /// dz_i/dy_i
  double slope(const double* y, std::size_t i) const {
    return (box_.upper[i] - box_.lower[i]) * 0.5 * std::sin(y[i]);
  }

 private:
  const Box& box_;
  const std::vector<double>& start_;
  std::vector<double> y0_;
};

class GradientState {
 public:
  GradientState(const Objective& objective, EvaluationBackend& backend,
                const GradientPolishOptions& options, GradientPolishResult& result,
                const BoxMap& map)
      : objective_(objective),
        backend_(backend),
        options_(options),
        result_(result),
        map_(map),
        p_(objective.dimension()),
        spe_(objective.simulations_per_evaluation()) {}

  OwnStop stop() const { return stop_; }
  const std::string& error() const { return error_; }
  void set_stop(OwnStop why) {
    if (stop_ == OwnStop::none) stop_ = why;
  }
  void fail(const char* what) {
    error_ = what;
    set_stop(OwnStop::error);
  }
  /// ok unless the start's own run failed or diverged (then there is nothing to polish).
  EvaluationStatus start_status() const { return start_status_; }
  /// The last iteration's line search found no point below the iterate.
  bool stalled() const { return stalled_; }

  std::int64_t gradient_cost() const {
    return static_cast<std::int64_t>(2 * p_ + 1) * static_cast<std::int64_t>(spe_);
  }
  std::int64_t remaining() const { return options_.budget - result_.simulations; }

  void poll() {
    if (stop_ == OwnStop::none) stop_ = options_.fired();
  }

  ceres::CallbackReturnType after_iteration(const ceres::IterationSummary& summary) {
    // the iterate Ceres accepted: the last point with a gradient and that cost; a step of 0
    // means its line search found no lower point
    stalled_ = summary.iteration > 0 && summary.step_norm == 0.0;
    current_cost_ = summary.cost;
    for (auto it = recent_.rbegin(); it != recent_.rend(); ++it)
      if (it->cost == summary.cost) {
        iterate_ = *it;
        break;
      }
    recent_.clear();
    poll();
    if (stop_ == OwnStop::none && remaining() < gradient_cost()) set_stop(OwnStop::budget);
    return stop_ == OwnStop::none ? ceres::SOLVER_CONTINUE : ceres::SOLVER_TERMINATE_SUCCESSFULLY;
  }

  void know_start(double cost) {
    centre_z_ = options_.start;
    centre_cost_ = cost;
    centre_valid_ = true;
    current_cost_ = cost;
  }

  bool evaluate(const double* y, double* cost, double* gradient) {
    const std::vector<double> z = map_.z(y);
    const bool is_start = z == options_.start;
    // a point whose gradient is known: the iterate (Ceres asks for it again when its line
    // search ends where it began), or one of this iteration's trials
    for (const GradientAt* known : known_gradients()) {
      if (known->z != z) continue;
      *cost = known->cost;
      if (gradient != nullptr) chain_rule(y, known->dz, gradient);
      return true;
    }
    if (!(centre_valid_ && z == centre_z_)) {
      poll();
      if (stop_ == OwnStop::none && remaining() < spe_) set_stop(OwnStop::budget);
      if (stop_ != OwnStop::none) return false;
      std::vector<std::vector<double>> one{z};
      std::vector<Evaluation> e(1);
      if (!run(one, e)) return false;
      centre_z_ = z;
      centre_cost_ = e[0].cost;
      centre_status_ = e[0].status;
      centre_valid_ = true;
      if (is_start) result_.start_cost = e[0].cost;
    }
    const bool failed_run = centre_status_ != EvaluationStatus::ok;
    if (is_start && failed_run) {
      start_status_ = centre_status_;
      return false;  // nothing to polish from
    }
    if (!is_start && (failed_run || !(centre_cost_ < current_cost_))) {
      ++result_.refused_trials;
      return false;  // fails sufficient decrease whatever its gradient: Ceres steps back
    }
    *cost = centre_cost_;
    if (gradient == nullptr) return true;
    // the probes, one batch
    std::vector<detail::Stencil> stencils(p_);
    std::vector<std::size_t> first(p_, 0);
    std::vector<std::vector<double>> probes;
    const Box& box = objective_.box();
    for (std::size_t i = 0; i < p_; ++i) {
      stencils[i] = detail::stencil(z[i], box.lower[i], box.upper[i], options_.rel_step);
      if (!stencils[i].has_probes) continue;
      first[i] = probes.size();
      for (const double offset : {stencils[i].a, stencils[i].b}) {
        std::vector<double> probe = z;
        probe[i] = std::clamp(z[i] + offset, box.lower[i], box.upper[i]);
        probes.push_back(std::move(probe));
      }
      stencils[i].a = probes[first[i]][i] - z[i];
      stencils[i].b = probes[first[i] + 1][i] - z[i];
      if (stencils[i].a == 0.0 || stencils[i].b == 0.0 || stencils[i].a == stencils[i].b) {
        stencils[i].has_probes = false;
        probes.resize(first[i]);
      }
    }
    poll();
    const auto batch = static_cast<std::int64_t>(probes.size()) * spe_;
    if (stop_ == OwnStop::none && batch > remaining()) set_stop(OwnStop::budget);
    if (stop_ != OwnStop::none) return false;
    std::vector<Evaluation> e(probes.size());
    if (!run(probes, e)) return false;
    ++result_.gradients;
    GradientAt at{z, centre_cost_, std::vector<double>(p_, 0.0)};
    for (std::size_t i = 0; i < p_; ++i) {
      if (!stencils[i].has_probes) continue;
      const std::size_t k = first[i];
      const bool a_ok = e[k].status == EvaluationStatus::ok;
      const bool b_ok = e[k + 1].status == EvaluationStatus::ok;
      const detail::DerivativeWeights w = detail::derivative_weights(stencils[i], a_ok, b_ok);
      double d = w.c0 * centre_cost_;
      if (w.uses_a) d += w.ca * e[k].cost;
      if (w.uses_b) d += w.cb * e[k + 1].cost;
      // a cliff is held like a bound: where the cost falls towards a probe that failed or
      // diverged, the coordinate does not move (the step goes along the cliff)
      const bool towards_a = -d * stencils[i].a > 0.0;
      const bool towards_b = -d * stencils[i].b > 0.0;
      if ((!a_ok && towards_a) || (!b_ok && towards_b)) d = 0.0;
      at.dz[i] = d;
    }
    chain_rule(y, at.dz, gradient);
    recent_.push_back(std::move(at));
    return true;
  }

 private:
  // A point with its cost and its gradient in z.
  struct GradientAt {
    std::vector<double> z;
    double cost = INFINITY;
    std::vector<double> dz;
  };

  std::vector<const GradientAt*> known_gradients() const {
    std::vector<const GradientAt*> out;
    if (iterate_) out.push_back(&*iterate_);
    for (const GradientAt& g : recent_) out.push_back(&g);
    return out;
  }

  void chain_rule(const double* y, const std::vector<double>& dz, double* gradient) const {
    for (std::size_t i = 0; i < p_; ++i) gradient[i] = dz[i] * map_.slope(y, i);
  }

  // False when the stop cut an evaluation of the batch short (Evaluation::interrupted): the
  // polish stops, and none of the batch is counted or seen.
  bool run(const std::vector<std::vector<double>>& points, std::vector<Evaluation>& out) {
    backend_.evaluate(objective_, points, INFINITY, out);
    if (any_interrupted(out)) {
      poll();
      set_stop(OwnStop::interrupted);  // when poll() found neither the flag nor the deadline
      return false;
    }
    for (std::size_t k = 0; k < points.size(); ++k) {
      const std::int64_t sequence = result_.evaluations;
      result_.count(out[k]);
      if (is_exact(out[k])) result_.offer(points[k], out[k]);
      if (options_.observer)
        options_.observer({options_.search_index, sequence, points[k], out[k]});
    }
    return true;
  }

  const Objective& objective_;
  EvaluationBackend& backend_;
  const GradientPolishOptions& options_;
  GradientPolishResult& result_;
  const BoxMap& map_;
  std::size_t p_;
  std::int64_t spe_;
  OwnStop stop_ = OwnStop::none;
  std::string error_;
  EvaluationStatus start_status_ = EvaluationStatus::ok;
  bool stalled_ = false;
  double current_cost_ = INFINITY;
  bool centre_valid_ = false;
  std::vector<double> centre_z_;
  double centre_cost_ = INFINITY;
  EvaluationStatus centre_status_ = EvaluationStatus::ok;
  std::optional<GradientAt> iterate_;
  std::vector<GradientAt> recent_;  // since the last iteration
};

class CostFunction final : public ceres::FirstOrderFunction {
 public:
  CostFunction(GradientState& state, int p) : state_(state), p_(p) {}
  bool Evaluate(const double* y, double* cost, double* gradient) const override {
    try {
      return state_.evaluate(y, cost, gradient);
    } catch (const std::exception& e) {
      state_.fail(e.what());
    } catch (...) {
      state_.fail("unknown exception");
    }
    return false;
  }
  int NumParameters() const override { return p_; }

 private:
  GradientState& state_;
  int p_;
};

class Callback final : public ceres::IterationCallback {
 public:
  explicit Callback(GradientState& state) : state_(state) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& summary) override {
    return state_.after_iteration(summary);
  }

 private:
  GradientState& state_;
};

}  // namespace

void GradientPolishOptions::validate(const Objective& objective) const {
  const std::string where = "gradient_polish.";
  validate_common(objective, where);
}

GradientPolishResult run_gradient_polish(const Objective& objective, EvaluationBackend& backend,
                                         const GradientPolishOptions& options) {
  options.validate(objective);
  const int p = static_cast<int>(objective.dimension());

  GradientPolishResult result;
  result.algorithm = "ceres_lbfgs";
  result.search_index = options.search_index;
  result.start_z = options.start;
  if (options.start_cost) {
    result.start_cost = *options.start_cost;
    result.best_z = options.start;
    result.best_cost = *options.start_cost;
    result.history.push_back({0, result.best_cost});
  }

  const BoxMap map(objective.box(), options.start);
  GradientState state(objective, backend, options, result, map);
  if (options.start_cost) state.know_start(*options.start_cost);

  if (const OwnStop fired = options.fired(); fired != OwnStop::none) {
    result.stop_reason = StopReason::own(fired);
    result.message = "stopped before the first iteration";
  } else if (state.remaining() < state.gradient_cost()) {
    result.stop_reason = StopReason::own(OwnStop::budget);
    result.message = "the budget cannot pay for one gradient";
  } else {
    std::vector<double> y = map.y0();
    ceres::GradientProblem problem(new CostFunction(state, p));
    Callback callback(state);
    ceres::GradientProblemSolver::Options solver;
    solver.line_search_direction_type = ceres::LBFGS;
    solver.line_search_type = ceres::WOLFE;
    solver.logging_type = ceres::SILENT;
    solver.minimizer_progress_to_stdout = false;
    solver.max_num_iterations = options.max_iterations;
    solver.function_tolerance = options.function_tolerance;
    solver.gradient_tolerance = options.gradient_tolerance;
    solver.parameter_tolerance = options.parameter_tolerance;
    solver.callbacks.push_back(&callback);
    std::string invalid;
    if (!solver.IsValid(&invalid))
      throw std::invalid_argument("gradient_polish: Ceres options: " + invalid);
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(solver, problem, y.data(), &summary);
    result.termination_type = ceres::TerminationTypeToString(summary.termination_type);
    result.message = summary.message;
    result.iterations = std::max(0, static_cast<int>(summary.iterations.size()) - 1);
    if (state.start_status() != EvaluationStatus::ok)
      result.stop_reason = StopReason::of(
          StopReason::Kind::failed,
          state.start_status() == EvaluationStatus::failed ? "start failed" : "start diverged");
    else
      result.stop_reason =
          state.stop() != OwnStop::none
              ? StopReason::own(state.stop(), state.error())
              : (state.stalled()
                     ? StopReason::of(StopReason::Kind::limit, "line search found no lower point")
                     : detail::ceres_stop_reason(summary));
  }
  if (result.best_z.empty()) {  // nothing exact: the start, as it was
    result.best_z = options.start;
    result.best_cost = result.start_cost;
    result.best_status = state.start_status();
  }
  result.improved = result.best_cost < result.start_cost;
  return result;
}

}  // namespace syntune::optimisers
