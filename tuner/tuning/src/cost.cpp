#include "syntune/tuner/cost.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace syntune::tuner {

const char* to_string(Aggregation a) {
  switch (a) {
    case Aggregation::mean:
      return "mean";
    case Aggregation::max:
      return "max";
    case Aggregation::cvar:
      return "cvar";
  }
  return "?";
}

double CostSpec::scenario_cost(const SimulationResult& r, double horizon) const {
  const double P = divergence_penalty;
  if (r.status == RunStatus::diverged) {
    const double survived = std::clamp(r.end_time / horizon, 0.0, 1.0);
    return P * (2.0 - survived);
  }
  double J = 0.0;
  for (std::size_t j = 0; j < r.channels.size() && j < channels.size(); ++j) {
    const ChannelMetrics& m = r.channels[j];
    const ChannelCostWeights& w = channels[j];
    J += w.rmse_e * m.rmse_e + w.rmse_de * m.rmse_de + w.iae * m.iae + w.itae * m.itae;
    if (w.nmse_percent != 0.0 && std::isfinite(m.nmse_percent))
      J += w.nmse_percent * m.nmse_percent;
    J += effort * m.effort + total_variation * m.total_variation;
    if (max_u_weight != 0.0) J += max_u_weight * std::max(0.0, m.max_abs_u - max_u_limit);
  }
  J += soft_requirement_cost(requirements, r, horizon);
  if (!std::isfinite(J)) return failed_cost();
  return std::min(J, P);
}

double CostSpec::lower_bound(std::span<const PartialSums> partial, long horizon_samples,
                             double Ts) const {
  const double N = static_cast<double>(std::max<long>(horizon_samples, 1));
  double B = 0.0;
  for (std::size_t j = 0; j < partial.size() && j < channels.size(); ++j) {
    const PartialSums& p = partial[j];
    const ChannelCostWeights& w = channels[j];
    B += w.rmse_e * std::sqrt(p.sum_e2 / N) + w.rmse_de * std::sqrt(p.sum_de2 / N) +
         w.iae * Ts * p.sum_abs_e + w.itae * Ts * p.sum_t_abs_e;
    B += effort * Ts * p.sum_u2 + total_variation * p.total_variation;
  }
  return B;
}

double CostSpec::aggregate(std::span<const double> costs, std::span<const double> weights) const {
  const double W = std::accumulate(weights.begin(), weights.end(), 0.0);
  if (aggregation == Aggregation::max) return *std::max_element(costs.begin(), costs.end());
  double mean = 0.0;
  for (std::size_t s = 0; s < costs.size(); ++s) mean += weights[s] * costs[s];
  mean /= W;
  if (aggregation == Aggregation::mean) return mean;
  // CVaR: walk from the worst scenario down until α·W of the weight is taken (a fixed
  // order: cost descending, then scenario index, so ties never depend on scheduling)
  std::vector<std::size_t> order(costs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return costs[a] > costs[b]; });
  const double target = cvar_alpha * W;
  double taken = 0.0, sum = 0.0;
  for (std::size_t s : order) {
    const double w = std::min(weights[s], target - taken);
    if (w <= 0.0) break;
    sum += w * costs[s];
    taken += w;
  }
  return std::max(sum / taken, mean);
}

CostSpec::ScenarioOutcome CostSpec::outcome(const SimulationResult& result, double horizon) const {
  ScenarioOutcome o;
  o.cost = scenario_cost(result, horizon);
  o.diverged = result.status == RunStatus::diverged;
  o.failed = !o.diverged && o.cost >= failed_cost();  // scenario_cost's mark of a NaN J_s
  if (!o.diverged && !o.failed) o.hard_violation = hard_violation(requirements, result, horizon);
  return o;
}

double CostSpec::candidate_cost(std::span<const ScenarioOutcome> outcomes,
                                std::span<const double> weights) const {
  std::vector<double> costs;
  for (const ScenarioOutcome& o : outcomes) {
    if (o.failed) return failed_cost();
    costs.push_back(o.cost);
  }
  const double aggregated = aggregate(costs, weights);
  if (!has_hard_requirement(requirements) || !std::isfinite(aggregated)) return aggregated;
  const double P = divergence_penalty;
  const double W = std::accumulate(weights.begin(), weights.end(), 0.0);
  double violation = 0.0, cut_short = 0.0;
  bool diverged = false;
  for (std::size_t s = 0; s < outcomes.size(); ++s) {
    const double share = weights[s] / W;
    if (outcomes[s].diverged) {
      diverged = true;
      cut_short += share * std::clamp(outcomes[s].cost / P - 1.0, 0.0, 1.0);  // 1 − t_s/T
    } else {
      violation += share * outcomes[s].hard_violation;
    }
  }
  if (!std::isfinite(violation)) return failed_cost();
  if (diverged) return P * (2.0 + std::min(cut_short, 1.0 - 1e-12));
  // capped below 1 as the diverged branch is: a huge V never ties with a diverged candidate
  if (violation > 0.0) return P * (1.0 + std::min(violation / (1.0 + violation), 1.0 - 1e-12));
  return aggregated;
}

}  // namespace syntune::tuner
