#include "syntune/tuner/checkpoint.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <sstream>
#include <string>
#include <unordered_map>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"

#include "checkpoint_input.hpp"

namespace syntune::tuner {

using namespace syntune::optimisers;

namespace fs = std::filesystem;
using nlohmann::json;

ReplayingObjective::ReplayingObjective(const Objective& inner, const std::vector<Trial>& cached)
    : ForwardingObjective(inner) {
  for (const Trial& t : cached) cache_.emplace(evaluation_key(t.z, t.prune_above), t.evaluation);
}

Evaluation ReplayingObjective::evaluate(std::span<const double> z, double prune_above) const {
  const auto it = cache_.find(evaluation_key(z, prune_above));
  if (it != cache_.end()) {
    replayed_.fetch_add(1);
    return it->second;
  }
  return inner_.evaluate(z, prune_above);
}

json checkpoint_json(const json& job, const std::vector<Trial>& trials) {
  json list = json::array();
  for (const Trial& e : trials) {
    list.push_back({e.z, std::isfinite(e.prune_above) ? json(e.prune_above) : json(nullptr),
                    e.evaluation.cost, to_string(e.evaluation.status), e.evaluation.simulations});
  }
  return {{"syntune_checkpoint", 1}, {"job", job}, {"evaluations", list}};
}

namespace {

// One entry [z, prune_above | null, cost, status, simulations], every field checked:
// z a point of the box, a prune bound finite or null, a cost finite and ≥ 0 (and, when
// pruned, at least the bound), a known status, simulations in [0, per evaluation].
Trial read_entry(const json& e, const std::string& at, const Box& box,
                 int simulations_per_evaluation) {
  const auto bad = [&](const std::string& why) { return InputError(at + ": " + why); };
  if (!e.is_array() || e.size() != 5) {
    throw bad("expected [z, prune_above, cost, status, simulations], got " + excerpt(e.dump(), 80));
  }
  Trial entry;
  entry.z = detail::read_checkpoint_point(e[0], box, at);
  if (!e[1].is_null() && !(e[1].is_number() && std::isfinite(e[1].get<double>())))
    throw bad("prune_above = " + excerpt(e[1].dump(), 40) + ": expected a finite number or null");
  entry.prune_above = e[1].is_null() ? INFINITY : e[1].get<double>();
  if (!e[2].is_number() || !std::isfinite(e[2].get<double>()) || e[2].get<double>() < 0.0)
    throw bad("cost = " + excerpt(e[2].dump(), 40) + ": expected a finite cost >= 0");
  if (!e[3].is_string()) throw bad("status: expected ok, diverged, pruned or failed");
  const std::string status = e[3].get<std::string>();
  EvaluationStatus st = EvaluationStatus::ok;
  if (status == "diverged") {
    st = EvaluationStatus::diverged;
  } else if (status == "pruned") {
    st = EvaluationStatus::pruned;
  } else if (status == "failed") {
    st = EvaluationStatus::failed;
  } else if (status != "ok") {
    throw bad("status = '" + excerpt(status) + "': expected ok, diverged, pruned or failed");
  }
  if (st == EvaluationStatus::pruned && !(e[2].get<double>() >= entry.prune_above))
    throw bad("a pruned cost must be a bound at least prune_above");
  if (!e[4].is_number_integer() || e[4].get<std::int64_t>() < 0 ||
      e[4].get<std::int64_t>() > simulations_per_evaluation) {
    throw bad("simulations = " + excerpt(e[4].dump(), 40) + ": expected an integer in [0, " +
              std::to_string(simulations_per_evaluation) + "]");
  }
  entry.evaluation = {e[2].get<double>(), st, static_cast<int>(e[4].get<std::int64_t>())};
  return entry;
}

// A JSON pointer ("/tuning/parameters/0/min") as the other errors name a path
// ("tuning.parameters[0].min"; "-", an entry added at the end, as "[+]").
std::string dotted(const std::string& pointer) {
  std::string out;
  std::size_t i = 1;
  while (i <= pointer.size()) {
    const std::size_t end = std::min(pointer.find('/', i), pointer.size());
    std::string token = pointer.substr(i, end - i);
    for (std::size_t k; (k = token.find("~1")) != std::string::npos;) token.replace(k, 2, "/");
    for (std::size_t k; (k = token.find("~0")) != std::string::npos;) token.replace(k, 2, "~");
    const bool index = !token.empty() && std::all_of(token.begin(), token.end(),
                                                     [](char c) { return c >= '0' && c <= '9'; });
    if (token == "-") {
      out += "[+]";
    } else if (index) {
      out += "[" + token + "]";
    } else {
      out += (out.empty() ? "" : ".") + token;
    }
    i = end + 1;
  }
  return out;
}

// The settings in which the checkpoint's job and this one differ, the first three named
// with both values ("budget: 800 in the checkpoint, 900 now"); the problem's hash only
// where nothing else differs (it follows from the others). The values come from the diff
// itself: "add" has none in the checkpoint, "remove" none now.
std::string job_difference(const json& written, const json& now) {
  if (!written.is_object()) return "its 'job' is not an object";
  std::vector<std::string> parts;
  std::vector<std::string> keys;
  bool hash_differs = false;
  for (const json& op : json::diff(written, now)) {
    const std::string path = op.value("path", std::string());
    const std::string kind = op.value("op", std::string());
    const std::string key = path.substr(1, path.find('/', 1) - 1);
    if (key == "problem_fnv1a64") {
      hash_differs = true;
      continue;
    }
    if (std::find(keys.begin(), keys.end(), key) != keys.end()) continue;
    keys.push_back(key);
    if (parts.size() == 3) continue;
    const std::string before =
        kind == "add" ? "absent" : excerpt(written.at(json::json_pointer(path)).dump(), 40);
    const std::string after = kind == "remove" ? "absent" : excerpt(op["value"].dump(), 40);
    parts.push_back(excerpt(dotted(path), 80) + ": " + before + " in the checkpoint, " + after +
                    " now");
  }
  if (parts.empty())
    return hash_differs ? "the problem it tunes differs (problem_fnv1a64)" : "its settings differ";
  if (keys.size() > parts.size())
    parts.push_back("and " + std::to_string(keys.size() - parts.size()) + " more");
  std::string out;
  for (const std::string& p : parts) out += (out.empty() ? "" : "; ") + p;
  return out;
}

}  // namespace

namespace detail {

void require_resume_folder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::exists(dir, ec)) throw InputError("--resume " + dir.string() + ": no such folder");
  if (!fs::is_directory(dir, ec)) throw InputError("--resume " + dir.string() + ": not a folder");
}

json read_checkpoint_document(const fs::path& dir, const char* format_key, const char* kind,
                              const json& job) {
  const fs::path path = dir / "checkpoint.json";
  if (!fs::exists(path)) {
    throw InputError("--resume " + dir.string() + ": no checkpoint.json in that folder");
  }
  json doc = read_json_file(path);
  const std::string where = path.string();
  const std::string own = format_key;
  const std::string other =
      own == "syntune_pareto_checkpoint" ? "syntune_checkpoint" : "syntune_pareto_checkpoint";
  if (doc.is_object() && doc.contains(own) && doc.contains(other)) {
    throw InputError(where + ": not a " + kind + " (format 1): it carries both '" + own +
                     "' and '" + other + "'");
  }
  // the other kind of job's checkpoint: say which file resumes it
  if (doc.is_object() && doc.value(other, json()) == json(1)) {
    throw InputError(where +
                     (own == "syntune_pareto_checkpoint"
                          ? ": a single-objective tuning job's checkpoint; this is a "
                            "Pareto job (a tuning file with objectives)"
                          : ": a Pareto job's checkpoint; this is a single-objective "
                            "tuning job (a tuning file without objectives)") +
                     ": resume it with the file that wrote it");
  }
  if (!doc.is_object()) throw InputError(where + ": not a " + kind + " (format 1): not an object");
  if (doc.value(own, json()) != json(1)) {
    throw InputError(where + ": not a " + kind + " (format 1): '" + own + "' is " +
                     (doc.contains(own) ? excerpt(doc[own].dump(), 40) : "missing") +
                     ", expected 1");
  }
  if (!doc.contains("evaluations") || !doc["evaluations"].is_array()) {
    throw InputError(where + ": not a " + kind + " (format 1): 'evaluations' is not a list");
  }
  if (!doc.contains("job")) {
    throw InputError(where + ": no 'job' key: not a " + kind + " (format 1)");
  }
  if (doc["job"] != job) {
    throw InputError(where + ": written by another job (" + job_difference(doc["job"], job) +
                     "); resume with the same settings");
  }
  return doc;
}

std::vector<double> read_checkpoint_point(const json& z, const Box& box, const std::string& at) {
  if (!z.is_array() || z.size() != box.lower.size())
    throw InputError(at + ": z: expected " + std::to_string(box.lower.size()) + " numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < z.size(); ++i) {
    const json& v = z[i];
    if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() < box.lower[i] ||
        v.get<double>() > box.upper[i]) {
      throw InputError(at + ": z[" + std::to_string(i) + "] = " + excerpt(v.dump(), 40) +
                       " is not a number in the search box [" + std::to_string(box.lower[i]) +
                       ", " + std::to_string(box.upper[i]) + "]");
    }
    out.push_back(v.get<double>());
  }
  return out;
}

}  // namespace detail

std::vector<Trial> read_checkpoint(const fs::path& dir, const json& job,
                                   const Objective& objective) {
  const json doc =
      detail::read_checkpoint_document(dir, "syntune_checkpoint", "syntune checkpoint", job);
  const std::string where = (dir / "checkpoint.json").string();
  std::vector<Trial> out;
  const json& list = doc["evaluations"];
  std::size_t best = list.size();
  // a point is one result (the objective is a pure function of it): two exact entries of
  // one point, whatever their prune bounds, or two entries of one point and bound, that
  // disagree cannot both be the objective's, and a replay would answer with the first
  // (-0.0 and 0.0 are one point)
  std::unordered_map<std::string, std::size_t> exact_of, entry_of;
  for (std::size_t k = 0; k < list.size(); ++k) {
    out.push_back(read_entry(list[k], where + ": evaluations[" + std::to_string(k) + "]",
                             objective.box(), objective.simulations_per_evaluation()));
    const Evaluation& e = out.back().evaluation;
    std::vector<double> z = out.back().z;
    for (double& v : z) v = v == 0.0 ? 0.0 : v;
    const auto agree = [&](std::unordered_map<std::string, std::size_t>& seen,
                           const std::string& key) {
      const auto [it, first] = seen.emplace(key, k);
      const Evaluation& earlier = out[it->second].evaluation;
      if (!first && (earlier.cost != e.cost || earlier.status != e.status)) {
        throw InputError(where + ": evaluations[" + std::to_string(k) + "] gives the point of " +
                         "evaluations[" + std::to_string(it->second) +
                         "] another result: the checkpoint was edited; resume is refused");
      }
    };
    agree(entry_of, evaluation_key(z, out.back().prune_above));
    if (is_exact(e)) agree(exact_of, evaluation_key(z, INFINITY));
    if (is_exact(e) && (best == list.size() || e.cost < out[best].evaluation.cost)) best = k;
  }
  // the point the checkpoint claims as best is evaluated again before its cost is trusted
  if (best < out.size()) {
    const Trial& claim = out[best];
    const Evaluation again = objective.evaluate(claim.z, claim.prune_above);
    if (again.cost != claim.evaluation.cost || again.status != claim.evaluation.status) {
      std::ostringstream os;
      os << std::setprecision(17) << where << ": evaluations[" << best << "] claims cost "
         << claim.evaluation.cost << " (" << to_string(claim.evaluation.status)
         << "), but that point evaluates to " << again.cost << " (" << to_string(again.status)
         << "): the checkpoint was edited, or written by another build; resume is refused";
      throw InputError(os.str());
    }
  }
  return out;
}

}  // namespace syntune::tuner
