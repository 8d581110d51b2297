#include "syntune/tuner/objective_spec.hpp"

namespace syntune::tuner {

double ObjectiveSpec::on_run(const SimulationResult& run, double horizon) const {
  double g = 0.0;
  for (std::size_t c : channels) {
    Requirement figure;
    figure.metric = metric;
    figure.channel = c;
    g += figure.value(run, horizon);
  }
  return g;
}

}  // namespace syntune::tuner
