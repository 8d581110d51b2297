#pragma once
// What ends a search's simulations in flight: a stop flag (Ctrl-C, SIGTERM) and a deadline
// (the job's time limit), the same ones the search polls between its evaluations. Given to
// the objectives a search evaluates (ExperimentObjective::interrupt_with,
// ParetoObjective::interrupt_with) and to a remote evaluator (TuningJobOptions::evaluator_for,
// an MPI job's MpiObjective), which then end their simulations once it fires and report the
// cut evaluation as Evaluation::interrupted.
#include <atomic>
#include <chrono>
#include <optional>

#include "syntune/optimisers/stop_reason.hpp"

namespace syntune::tuner {

struct SimulationInterrupt {
  const std::atomic<bool>* stop = nullptr;
  std::optional<std::chrono::steady_clock::time_point> deadline;
  bool armed() const { return stop != nullptr || deadline.has_value(); }
  bool fired() const {
    return optimisers::outside_stop(stop, deadline) != optimisers::OwnStop::none;
  }
};

}  // namespace syntune::tuner
