#include "syntune/tuner/pareto_checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>

#include <tbb/parallel_for.h>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/optimisers/pareto_front.hpp"

#include "checkpoint_input.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// "(v1, v2, …)" to the last bit
std::string values_text(const ObjectiveVector& values) {
  std::ostringstream os;
  os << std::setprecision(17) << "(";
  for (std::size_t m = 0; m < values.size(); ++m) os << (m ? ", " : "") << values[m];
  os << ")";
  return os.str();
}

std::string key_of(std::span<const double> z) {
  return evaluation_key(z, INFINITY);
}

}  // namespace

ReplayingVectorObjective::ReplayingVectorObjective(const VectorObjective& inner,
                                                   const std::vector<ParetoEvaluation>& cached)
    : inner_(inner) {
  for (const ParetoEvaluation& e : cached) cache_.emplace(key_of(e.z), e);
}

VectorEvaluation ReplayingVectorObjective::evaluate(std::span<const double> z) const {
  std::string key = key_of(z);
  if (const auto it = cache_.find(key); it != cache_.end()) {
    replayed_.fetch_add(1);
    return it->second.evaluation;
  }
  const VectorEvaluation e = inner_.evaluate(z);
  if (e.interrupted) return e;  // no result: never kept
  ParetoEvaluation entry;
  entry.z.assign(z.begin(), z.end());
  entry.evaluation = e;
  const std::lock_guard lock(mutex_);
  recorded_.emplace(std::move(key), std::move(entry));
  return e;
}

std::vector<ParetoEvaluation> ReplayingVectorObjective::known() const {
  std::vector<ParetoEvaluation> out;
  for (const auto& [key, e] : cache_) out.push_back(e);
  {
    const std::lock_guard lock(mutex_);
    for (const auto& [key, e] : recorded_) out.push_back(e);  // never one of cache_'s points
  }
  std::sort(out.begin(), out.end(),
            [](const ParetoEvaluation& a, const ParetoEvaluation& b) { return a.z < b.z; });
  return out;
}

json pareto_checkpoint_json(const json& job, const std::vector<ParetoEvaluation>& evaluations) {
  json list = json::array();
  for (const ParetoEvaluation& e : evaluations) {
    const VectorEvaluation& v = e.evaluation;
    list.push_back({e.z, v.feasible, v.feasible ? json(v.values) : json::array(), v.rank,
                    to_string(v.status), v.simulations});
  }
  return {{"syntune_pareto_checkpoint", 1}, {"job", job}, {"evaluations", list}};
}

namespace {

// One entry [z, feasible, values, rank, status, simulations], every field checked.
ParetoEvaluation read_entry(const json& e, const std::string& at, const VectorObjective& f) {
  const auto bad = [&](const std::string& why) { return InputError(at + ": " + why); };
  const Box& box = f.box();
  if (!e.is_array() || e.size() != 6) {
    throw bad("expected [z, feasible, values, rank, status, simulations], got " +
              excerpt(e.dump(), 80));
  }
  ParetoEvaluation entry;
  entry.z = detail::read_checkpoint_point(e[0], box, at);
  VectorEvaluation& out = entry.evaluation;
  if (!e[1].is_boolean()) throw bad("feasible: expected true or false");
  out.feasible = e[1].get<bool>();
  const std::size_t m = out.feasible ? f.objective_count() : 0;
  if (!e[2].is_array() || e[2].size() != m) {
    throw bad("values: expected " + std::to_string(m) + " numbers (" +
              (out.feasible ? "one per objective" : "none: the entry is infeasible") + ")");
  }
  for (const json& v : e[2]) {
    if (!v.is_number() || !std::isfinite(v.get<double>()) || std::abs(v.get<double>()) > 1e100)
      throw bad("values: " + excerpt(v.dump(), 40) + " is not a finite objective value");
    out.values.push_back(v.get<double>());
  }
  if (!e[3].is_number() || !std::isfinite(e[3].get<double>()) || e[3].get<double>() < 0.0)
    throw bad("rank = " + excerpt(e[3].dump(), 40) + ": expected a finite number >= 0");
  out.rank = e[3].get<double>();
  if (!e[4].is_string()) throw bad("status: expected ok, diverged or failed");
  const std::string status = e[4].get<std::string>();
  if (status == "diverged") {
    out.status = EvaluationStatus::diverged;
  } else if (status == "failed") {
    out.status = EvaluationStatus::failed;
  } else if (status != "ok") {
    throw bad("status = '" + excerpt(status) + "': expected ok, diverged or failed");
  }
  if (!e[5].is_number_integer() || e[5].get<std::int64_t>() < 0 ||
      e[5].get<std::int64_t>() > f.simulations_per_evaluation()) {
    throw bad("simulations = " + excerpt(e[5].dump(), 40) + ": expected an integer in [0, " +
              std::to_string(f.simulations_per_evaluation()) + "]");
  }
  out.simulations = static_cast<int>(e[5].get<std::int64_t>());
  // what ParetoObjective answers: a feasible point completed every scenario (status ok);
  // only a failed one may have run none
  if (out.feasible && out.status != EvaluationStatus::ok)
    throw bad("a feasible entry has status ok, not " + status);
  if (out.status != EvaluationStatus::failed && out.simulations != f.simulations_per_evaluation())
    throw bad("simulations = " + std::to_string(out.simulations) +
              ": an entry that is not failed ran " +
              std::to_string(f.simulations_per_evaluation()) + " (one per scenario)");
  return entry;
}

}  // namespace

std::vector<ParetoEvaluation> read_pareto_checkpoint(const fs::path& dir, const json& job,
                                                     const VectorObjective& objective) {
  const json doc = detail::read_checkpoint_document(dir, "syntune_pareto_checkpoint",
                                                    "syntune Pareto checkpoint", job);
  const std::string where = (dir / "checkpoint.json").string();
  const auto at = [&](std::size_t k) { return where + ": evaluations[" + std::to_string(k) + "]"; };
  std::vector<ParetoEvaluation> out;
  const json& list = doc["evaluations"];
  std::unordered_map<std::string, std::size_t> seen;
  std::vector<std::size_t> feasible;
  std::vector<ObjectiveVector> values;
  for (std::size_t k = 0; k < list.size(); ++k) {
    out.push_back(read_entry(list[k], at(k), objective));
    const ParetoEvaluation& e = out.back();
    // one entry per point: a second one would stand for the first in the replay
    if (const auto [it, added] = seen.emplace(key_of(e.z), k); !added)
      throw InputError(at(k) + ": the same z as evaluations[" + std::to_string(it->second) + "]");
    if (e.evaluation.feasible) {
      feasible.push_back(k);
      values.push_back(e.evaluation.values);
    }
  }
  // every point of the front the checkpoint claims is evaluated again before any of it is
  // trusted (side by side; the first that differs, in entry order, is named: `feasible` and
  // non_dominated's indices both ascend)
  const std::vector<std::size_t> front = non_dominated(values);
  std::vector<VectorEvaluation> again(front.size());
  tbb::parallel_for(std::size_t{0}, front.size(), [&](std::size_t i) {
    again[i] = objective.evaluate(out[feasible[front[i]]].z);
  });
  for (std::size_t i = 0; i < front.size(); ++i) {  // in entry order: both lists ascend
    const std::size_t k = feasible[front[i]];
    const VectorEvaluation& claim = out[k].evaluation;
    const VectorEvaluation& now = again[i];
    if (now.feasible == claim.feasible && now.values == claim.values &&
        now.status == claim.status && now.simulations == claim.simulations)
      continue;
    throw InputError(at(k) + " claims the objectives " + values_text(claim.values) +
                     ", but that point evaluates to " +
                     (now.feasible ? values_text(now.values) : "an infeasible point") +
                     ": the checkpoint was edited, or written by another build; resume is "
                     "refused");
  }
  return out;
}

}  // namespace syntune::tuner
