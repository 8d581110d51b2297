#include "syntune/tuner/pareto_checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"

#include "checkpoint_input.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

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
  return entry;
}

}  // namespace

std::vector<ParetoEvaluation> read_pareto_checkpoint(const fs::path& dir, const json& job,
                                                     const VectorObjective& objective) {
  const json doc = detail::read_checkpoint_document(dir, "syntune_pareto_checkpoint",
                                                    "syntune Pareto checkpoint", job);
  const std::string where = (dir / "checkpoint.json").string();
  std::vector<ParetoEvaluation> out;
  const json& list = doc["evaluations"];
  std::size_t claim = list.size();
  for (std::size_t k = 0; k < list.size(); ++k) {
    out.push_back(
        read_entry(list[k], where + ": evaluations[" + std::to_string(k) + "]", objective));
    const VectorEvaluation& e = out.back().evaluation;
    if (e.feasible &&
        (claim == list.size() || e.values.front() < out[claim].evaluation.values.front()))
      claim = k;
  }
  // the front's end the checkpoint claims (the lowest first objective) is evaluated again
  if (claim < out.size()) {
    const ParetoEvaluation& c = out[claim];
    const VectorEvaluation again = objective.evaluate(c.z);
    if (again.feasible != c.evaluation.feasible || again.values != c.evaluation.values ||
        again.status != c.evaluation.status) {
      std::ostringstream os;
      os << std::setprecision(17) << where << ": evaluations[" << claim
         << "] claims the objectives (";
      for (std::size_t i = 0; i < c.evaluation.values.size(); ++i)
        os << (i ? ", " : "") << c.evaluation.values[i];
      os << "), but that point evaluates to ";
      if (again.feasible) {
        os << "(";
        for (std::size_t i = 0; i < again.values.size(); ++i)
          os << (i ? ", " : "") << again.values[i];
        os << ")";
      } else {
        os << "an infeasible point";
      }
      os << ": the checkpoint was edited, or written by another build; resume is refused";
      throw InputError(os.str());
    }
  }
  return out;
}

}  // namespace syntune::tuner
