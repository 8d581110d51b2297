#include "syntune/tuner/checkpoint.hpp"

#include <cmath>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"

namespace syntune::tuner {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

EvaluationStatus status_from(const std::string& s) {
  if (s == "ok") return EvaluationStatus::ok;
  if (s == "diverged") return EvaluationStatus::diverged;
  if (s == "pruned") return EvaluationStatus::pruned;
  if (s == "failed") return EvaluationStatus::failed;
  throw InputError("checkpoint: unknown status '" + excerpt(s) + "'");
}

}  // namespace

RecordingObjective::RecordingObjective(const Objective& inner, const std::vector<Entry>& cached)
    : ForwardingObjective(inner) {
  for (const Entry& e : cached) cache_.emplace(evaluation_key(e.z, e.prune_above), e.evaluation);
  entries_ = cached;
}

Evaluation RecordingObjective::evaluate(std::span<const double> z, double prune_above) const {
  const auto it = cache_.find(evaluation_key(z, prune_above));
  if (it != cache_.end()) {
    replayed_.fetch_add(1);
    return it->second;
  }
  const Evaluation e = inner_.evaluate(z, prune_above);
  std::lock_guard lock(mutex_);
  entries_.push_back({std::vector<double>(z.begin(), z.end()), prune_above, e});
  return e;
}

std::vector<RecordingObjective::Entry> RecordingObjective::snapshot() const {
  std::lock_guard lock(mutex_);
  return entries_;
}

json checkpoint_json(const json& job, const std::vector<RecordingObjective::Entry>& entries) {
  json list = json::array();
  for (const auto& e : entries) {
    list.push_back({e.z, std::isfinite(e.prune_above) ? json(e.prune_above) : json(nullptr),
                    e.evaluation.cost, to_string(e.evaluation.status), e.evaluation.simulations});
  }
  return {{"syntune_checkpoint", 1}, {"job", job}, {"evaluations", list}};
}

std::vector<RecordingObjective::Entry> read_checkpoint(const fs::path& dir, const json& job,
                                                       std::size_t dimension) {
  const fs::path path = dir / "checkpoint.json";
  if (!fs::exists(path)) {
    throw InputError("--resume " + dir.string() + ": no checkpoint.json in that folder");
  }
  const json doc = read_json_file(path);
  const std::string where = path.string();
  if (!doc.is_object() || doc.value("syntune_checkpoint", 0) != 1 || !doc.contains("evaluations") ||
      !doc["evaluations"].is_array()) {
    throw InputError(where + ": not a syntune checkpoint (format 1)");
  }
  if (doc["job"] != job) {
    throw InputError(where +
                     ": written by another job (tuning file, base experiment, budget, seed or "
                     "optimiser differ); resume with the same settings");
  }
  std::vector<RecordingObjective::Entry> out;
  for (const json& e : doc["evaluations"]) {
    if (!e.is_array() || e.size() != 5 || !e[0].is_array() || e[0].size() != dimension ||
        !e[2].is_number() || !e[3].is_string() || !e[4].is_number_integer()) {
      throw InputError(where + ": malformed evaluation entry");
    }
    RecordingObjective::Entry entry;
    for (const json& v : e[0]) {
      if (!v.is_number()) throw InputError(where + ": malformed evaluation entry");
      entry.z.push_back(v.get<double>());
    }
    entry.prune_above = e[1].is_null() ? INFINITY : e[1].get<double>();
    entry.evaluation = {e[2].get<double>(), status_from(e[3].get<std::string>()), e[4].get<int>()};
    out.push_back(std::move(entry));
  }
  return out;
}

}  // namespace syntune::tuner
