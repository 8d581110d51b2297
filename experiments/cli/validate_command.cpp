// `syntune validate` (validate_command.hpp): every problem of a file, found by its loader.
#include "validate_command.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <functional>
#include <iostream>
#include <map>
#include <optional>
#include <ostream>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/studies/reproduction.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

bool starts_with(std::string_view s, std::string_view prefix) {
  return s.substr(0, prefix.size()) == prefix;
}

// ---------------------------------------------------------------- paths into a document

using Segment = std::variant<std::string, std::size_t>;  // a key or an index
using Path = std::vector<Segment>;

std::string to_text(const Path& path) {
  std::string s;
  for (const Segment& seg : path) {
    if (const auto* key = std::get_if<std::string>(&seg)) {
      s += (s.empty() ? "" : ".") + *key;
    } else {
      s += "[" + std::to_string(std::get<std::size_t>(seg)) + "]";
    }
  }
  return s;
}

std::string join(const std::string& prefix, const std::string& path) {
  if (path.empty()) return prefix;
  return prefix.empty() || path.front() == '[' ? prefix + path : prefix + "." + path;
}

bool is_key(const Segment& seg, std::string_view key) {
  const auto* k = std::get_if<std::string>(&seg);
  return k && *k == key;
}

/// `a` is `b` or above it.
bool is_prefix(const Path& a, const Path& b) {
  return a.size() <= b.size() && std::equal(a.begin(), a.end(), b.begin());
}

template <class J>
J* find_in(J& document, const Path& path) {
  J* node = &document;
  for (const Segment& seg : path) {
    if (const auto* key = std::get_if<std::string>(&seg)) {
      if (!node->is_object()) return nullptr;
      auto it = node->find(*key);
      if (it == node->end()) return nullptr;
      node = &*it;
    } else {
      const std::size_t i = std::get<std::size_t>(seg);
      if (!node->is_array() || i >= node->size()) return nullptr;
      node = &(*node)[i];
    }
  }
  return node;
}

/// The path that `s` starts with (key(.key|[i])*, as the loaders write them) and its
/// length in characters; nothing when `s` does not start with a key.
std::optional<std::pair<Path, std::size_t>> leading_path(std::string_view s) {
  const auto key_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
  };
  Path path;
  std::size_t i = 0;
  const auto key = [&] {
    const std::size_t begin = i;
    while (i < s.size() && key_char(s[i])) ++i;
    path.emplace_back(std::string(s.substr(begin, i - begin)));
  };
  if (s.empty() || !key_char(s[0])) return std::nullopt;
  key();
  while (i < s.size()) {
    if (s[i] == '[') {
      std::size_t j = i + 1, value = 0;
      while (j < s.size() && j - i <= 7 && std::isdigit(static_cast<unsigned char>(s[j]))) {
        value = value * 10 + static_cast<std::size_t>(s[j] - '0');
        ++j;
      }
      if (j == i + 1 || j >= s.size() || s[j] != ']') break;
      path.emplace_back(value);
      i = j + 1;
    } else if (s[i] == '.' && i + 1 < s.size() && key_char(s[i + 1])) {
      ++i;
      key();
    } else {
      break;
    }
  }
  return std::make_pair(std::move(path), i);
}

Path path_of(std::string_view text) {
  return leading_path(text).value().first;
}

// ---------------------------------------------------------------- reading the loaders' messages

/// A problem: where in the document, and what is wrong there.
struct Located {
  Path path;            ///< empty: the message names no path
  std::string message;  ///< the loader's message without the file and the path
};

/// Reads the path that a loader's message names after the file, "FILE: " (by now cut
/// off): "controller.alpha1 = 2.5 is outside ...", "plant: give initial_state or ...",
/// "unknown key 'controller.alpah1' (...)", "missing required key 'experiment'", and
/// chains of these from nested sources ("experiment: controller.c1 = ..."). A path is
/// taken when ": " or " = " follows it and it is one key or starts with a key that the
/// document has there, or when a space follows it and the document has its first key.
Located locate_in(std::string_view rest, const json& document, Path at) {
  static constexpr std::string_view kUnknown = "unknown key '", kMissing = "missing required key '";
  for (;;) {
    const bool unknown = starts_with(rest, kUnknown);
    if (unknown || starts_with(rest, kMissing)) {
      const std::string_view inner = rest.substr(unknown ? kUnknown.size() : kMissing.size());
      const std::size_t close = inner.find('\'');
      const auto named = leading_path(inner.substr(0, close));
      if (close != std::string_view::npos && named && named->second == close) {
        at.insert(at.end(), named->first.begin(), named->first.end());
        return {at, std::string(unknown ? "unknown key" : "missing required key") +
                        std::string(inner.substr(close + 1))};
      }
      return {at, std::string(rest)};
    }
    const auto lead = leading_path(rest);
    if (!lead) return {at, std::string(rest)};
    const std::string_view after = rest.substr(lead->second);
    const json* node = find_in(document, at);
    const bool has_first =
        node && node->is_object() && node->contains(std::get<std::string>(lead->first.front()));
    const bool strong = starts_with(after, ": ") || starts_with(after, " = ");
    const bool taken =
        strong ? (has_first || lead->first.size() == 1) : (has_first && starts_with(after, " "));
    if (!taken) return {at, std::string(rest)};
    at.insert(at.end(), lead->first.begin(), lead->first.end());
    if (starts_with(after, ": ")) {
      rest = after.substr(2);
      continue;
    }
    return {at, std::string(after.substr(starts_with(after, " = ") ? 3 : 1))};
  }
}

/// The problem a message of `source` names, or nothing when the message does not start
/// with "source: " (or "source.", as the parameter space writes).
std::optional<Located> locate(const std::string& message, const std::string& source,
                              const json& document) {
  for (const std::string& lead : {source + ": ", source + "."}) {
    if (starts_with(message, lead)) {
      return locate_in(std::string_view(message).substr(lead.size()), document, {});
    }
  }
  return std::nullopt;
}

// ---------------------------------------------------------------- one problem per loader run

/// One loader over a document, and how to read and repair what it refuses.
struct Pass {
  std::string source;                     ///< what the loader's messages start with
  std::function<void(const json&)> load;  ///< @throws InputError
  /// Locates a message the generic rules cannot (nothing: use them).
  std::function<std::optional<Located>(const std::string&, const json&)> locate;
  /// Writes a valid stand-in at `path` (where the loader requires a value); false when the
  /// format has none there.
  std::function<bool(json&, const Path&)> substitute;
  /// An error that follows from edits elsewhere (where they started): repaired, not reported.
  std::function<bool(const Path&, const std::vector<Path>&)> follows;
};

struct PassResult {
  std::vector<Located> problems;  ///< in the document's own list indices
  std::vector<Path> edited;       ///< where each repair started
  bool passed = false;            ///< the loader accepted the repaired document
  bool failed = false;            ///< an error that is not bad input
};

/// The list entries removed so far: per list (its path), their indices in the file.
using Removed = std::map<std::string, std::vector<std::size_t>>;

/// `path` (in the repaired document) with the list indices of the file.
Path file_indices(const Path& path, const Removed& removed) {
  Path out, here;
  for (const Segment& seg : path) {
    if (const auto* i = std::get_if<std::size_t>(&seg)) {
      std::size_t index = *i;
      if (auto it = removed.find(to_text(here)); it != removed.end()) {
        for (std::size_t r : it->second) index += r <= index ? 1 : 0;  // sorted
      }
      out.emplace_back(index);
    } else {
      out.push_back(seg);
    }
    here.push_back(seg);
  }
  return out;
}

/// A repair in progress: what is replaced next, and how.
struct Repair {
  Path level;
  int step = 0;  ///< 0: a stand-in, or {} for a list entry; 1: remove it; 2: go up
  /// `level` is a list an entry was removed from: the entries below it are others.
  bool removed_entry = false;

  bool relates_to(const Path& error) const {
    return is_prefix(error, level) || (!removed_entry && is_prefix(level, error));
  }
};

/// Lists whose entries stand alone: an entry can be dropped without changing what the
/// others mean. (In the other lists, per channel or per fuzzy set, the count matters.)
bool entries_stand_alone(const Path& list) {
  static const std::vector<std::string> keys = {"parameters", "scenarios", "holdout",
                                                "sines",      "steps",     "terms"};
  return !list.empty() && std::any_of(keys.begin(), keys.end(),
                                      [&](const std::string& k) { return is_key(list.back(), k); });
}

/// Applies the next edit of `repair`, moving up a level when one is used up; false when
/// nothing is left to edit (the document itself).
bool advance(json& doc, Repair& repair, Removed& removed, const Pass& pass) {
  while (!repair.level.empty()) {
    json* node = find_in(doc, repair.level);
    Path parent(repair.level.begin(), repair.level.end() - 1);
    const auto* index = std::get_if<std::size_t>(&repair.level.back());
    if (repair.step == 0) {  // a stand-in where the format has one; a list entry's defaults
      repair.step = 1;
      if (pass.substitute && pass.substitute(doc, repair.level)) return true;
      if (index && node && node->is_object() && !node->empty()) {
        *node = json::object();
        return true;
      }
      continue;
    }
    if (repair.step == 1) {  // without it
      repair.step = 2;
      if (index && node && node->is_object() && entries_stand_alone(parent)) {
        const Path in_file = file_indices(repair.level, removed);
        std::vector<std::size_t>& entries = removed[to_text(parent)];
        entries.push_back(std::get<std::size_t>(in_file.back()));
        std::sort(entries.begin(), entries.end());
        find_in(doc, parent)->erase(*index);
        repair = Repair{parent, 0, true};
        return true;
      }
      if (!index && node) {
        find_in(doc, parent)->erase(std::get<std::string>(repair.level.back()));
        return true;
      }
      continue;
    }
    repair = Repair{parent};
  }
  return false;
}

/// Where a repair of a problem at `path` starts: the deepest part of it the document
/// has; a whole section or list entry for a problem with its `type` (or a set's
/// `shape`), which decides its other keys.
Repair start_repair(const json& doc, Path path) {
  while (path.size() > 1 && !find_in(doc, path)) path.pop_back();
  if (path.size() > 1 && (is_key(path.back(), "type") || is_key(path.back(), "shape"))) {
    path.pop_back();
  }
  return Repair{path};
}

/// Runs `pass` on `doc` until it passes, collecting one problem per run (see the header).
/// `doc` is left repaired.
PassResult run_pass(json& doc, const Pass& pass) {
  PassResult result;
  std::vector<Repair> repairs;
  Removed removed;
  const auto add = [&](Located problem) {
    for (const Located& p : result.problems) {
      if (p.path == problem.path && p.message == problem.message) return;
    }
    result.problems.push_back(std::move(problem));
  };
  for (int run = 0; run < kMaxLoaderRuns; ++run) {
    std::string message;
    try {
      pass.load(doc);
      result.passed = true;
      return result;
    } catch (const InputError& e) {
      message = e.what();
    } catch (const std::exception& e) {
      result.failed = true;
      add({{}, std::string("the check itself failed: ") + e.what()});
      return result;
    }
    std::optional<Located> at = pass.locate ? pass.locate(message, doc) : std::nullopt;
    if (!at) at = locate(message, pass.source, doc);
    if (!at) at = Located{{}, message};
    if (at->path.empty()) {  // nothing to repair: report it and stop
      add({{}, at->message});
      return result;
    }
    Repair* earlier = nullptr;
    for (auto it = repairs.rbegin(); it != repairs.rend() && !earlier; ++it) {
      if (it->relates_to(at->path)) earlier = &*it;
    }
    if (earlier) {  // caused by that repair: take it further
      if (!advance(doc, *earlier, removed, pass)) return result;
      continue;
    }
    if (!pass.follows || !pass.follows(at->path, result.edited)) {
      add({file_indices(at->path, removed), at->message});
    }
    Repair repair = start_repair(doc, at->path);
    result.edited.push_back(repair.level);
    if (!advance(doc, repair, removed, pass)) return result;
    repairs.push_back(std::move(repair));
  }
  add({{}, "stopped after " + std::to_string(kMaxLoaderRuns) + " loader runs"});
  return result;
}

// ---------------------------------------------------------------- the formats

struct Problem {
  std::string path;  ///< empty: the whole document
  std::string message;
};

struct Report {
  std::vector<Problem> problems;
  bool failed = false;

  void add(std::string path, std::string message) {
    for (const Problem& p : problems) {
      if (p.path == path && p.message == message) return;
    }
    problems.push_back({std::move(path), std::move(message)});
  }
  /// The problems of another document, at `key` of this one, under that document's name.
  void add_nested(const std::string& key, const std::string& name, const Report& other) {
    for (const Problem& p : other.problems) {
      add(key, name + ": " + (p.path.empty() ? "" : p.path + ": ") + p.message);
    }
    failed |= other.failed;
  }
};

/// A JSON number with an integral value (as the loaders accept integers).
std::optional<long long> integral(const json& v) {
  if (v.is_number_integer()) return v.get<long long>();
  if (v.is_number_float()) {
    const double d = v.get<double>();
    if (std::isfinite(d) && std::floor(d) == d && std::abs(d) < 9e15) {
      return static_cast<long long>(d);
    }
  }
  return std::nullopt;
}

std::string allowed_list(const std::vector<std::string>& keys) {
  std::string s;
  for (const std::string& k : keys) s += (s.empty() ? "" : ", ") + k;
  return s;
}

Pass experiment_pass(const std::string& source) {
  Pass pass;
  pass.source = source;
  pass.load = [source](const json& doc) { (void)load_experiment(doc, source); };
  pass.locate = [](const std::string& message, const json& doc) -> std::optional<Located> {
    // the plant registry names neither the file nor the key
    const Path type = path_of("plant.type");
    if (starts_with(message, "unknown plant type") && find_in(doc, type)) {
      return Located{type, message};
    }
    return std::nullopt;
  };
  pass.substitute = [](json& doc, const Path& path) {
    // a fuzzy consequent's interval is required: [1, 1] (x gamma) keeps the rules' names
    const std::size_t n = path.size();
    if (n < 3 || !is_key(path[n - 1], "interval") || !is_key(path[n - 3], "consequents")) {
      return false;
    }
    json* entry = find_in(doc, Path(path.begin(), path.end() - 1));
    if (!entry || !entry->is_object() || entry->value("interval", json()) == json{1.0, 1.0}) {
      return false;
    }
    (*entry)["interval"] = {1.0, 1.0};
    return true;
  };
  pass.follows = [](const Path& error, const std::vector<Path>& edited) {
    // the whole plant replaced by the default one: other channels, states and parameters
    const bool plant_replaced =
        std::find(edited.begin(), edited.end(), path_of("plant")) != edited.end();
    return plant_replaced &&
           (is_key(error.front(), "scenario") || is_key(error.front(), "controller"));
  };
  return pass;
}

void check_experiment(json doc, const std::string& source, Report& report) {
  const PassResult r = run_pass(doc, experiment_pass(source));
  for (const Located& p : r.problems) report.add(to_text(p.path), p.message);
  report.failed |= r.failed;
}

const std::vector<std::string>& scenario_keys() {
  static const std::vector<std::string> keys = {
      "disturbance", "fuzzy_input_noise", "horizon", "integrator", "measurement_noise", "mismatch",
      "mode",        "reference",         "seed",    "Ts"};
  return keys;
}

void check_tuning(const json& document, const std::string& source, const fs::path& dir,
                  Report& report);

/// A tuning file named by `file` (relative to `dir`): its problems go to `key`.
void check_tuning_file(const std::string& file, const fs::path& dir, const std::string& key,
                       Report& report) {
  Report nested;
  const fs::path p = dir / file;
  try {
    check_tuning(read_json_file(p), file, p.parent_path(), nested);
  } catch (const InputError& e) {
    report.add(key, e.what());
    return;
  }
  report.add_nested(key, file, nested);
}

void check_tuning(const json& document, const std::string& source, const fs::path& dir,
                  Report& report) {
  json doc = document;
  // ---- the base experiment first, as an experiment; the tuning loader then gets it
  // repaired and inline
  bool base_reshaped = false;
  const json* ex = doc.is_object() && doc.contains("experiment") ? &doc["experiment"] : nullptr;
  if (ex && (ex->is_string() || ex->is_object())) {
    const bool inline_base = ex->is_object();
    json base;
    std::string base_source;
    if (inline_base) {
      base = *ex;
      base_source = source + ": experiment";
    } else {
      base_source = ex->get<std::string>();
      try {
        base = read_json_file(dir / base_source);
      } catch (const InputError& e) {
        report.add("experiment", e.what());
        return;  // the tuning loader needs its base
      }
    }
    const json* patch = doc.contains("experiment_patch") && doc["experiment_patch"].is_object()
                            ? &doc["experiment_patch"]
                            : nullptr;
    if (patch) base.merge_patch(*patch);
    PassResult r = run_pass(base, experiment_pass(base_source));
    for (const Located& p : r.problems) {
      const std::string path = to_text(p.path);
      if (patch && !p.path.empty() && find_in(*patch, p.path)) {
        report.add(join("experiment_patch", path), p.message);
      } else if (inline_base) {
        report.add(join("experiment", path), p.message);
      } else {
        report.add("experiment",
                   base_source + ": " + (path.empty() ? "" : path + ": ") + p.message);
      }
    }
    report.failed |= r.failed;
    if (!r.passed) return;
    for (const Path& e : r.edited) {
      base_reshaped |= e == path_of("plant") || e == path_of("controller");
    }
    doc["experiment"] = base;
    if (patch) doc.erase("experiment_patch");
  }

  Pass pass;
  pass.source = source;
  pass.load = [&](const json& d) { (void)tuner::load_tuning(d, source, dir); };
  pass.locate = [&](const std::string& message, const json& d) -> std::optional<Located> {
    // "SOURCE: scenario 'NAME': scenario.KEY ... (a scenario patch of SOURCE)": the entry
    const std::string lead = source + ": scenario '";
    const std::size_t close = message.find("': ", lead.size());
    if (starts_with(message, lead) && close != std::string::npos) {
      const std::string name = message.substr(lead.size(), close - lead.size());
      std::string rest = message.substr(close + 3);
      const std::string tail = " (a scenario patch of " + source + ")";
      if (rest.size() > tail.size() &&
          rest.compare(rest.size() - tail.size(), tail.size(), tail) == 0) {
        rest.resize(rest.size() - tail.size());
      }
      for (const char* list : {"scenarios", "holdout"}) {
        const json* entries = find_in(d, Path{std::string(list)});
        if (!entries || !entries->is_array()) continue;
        for (std::size_t i = 0; i < entries->size(); ++i) {
          const json& e = (*entries)[i];
          const std::string n = e.is_object() && e.contains("name") && e["name"].is_string()
                                    ? e["name"].get<std::string>()
                                    : list + std::to_string(i + 1);
          if (n != name) continue;
          const Located in = locate_in(rest, json{{"scenario", e}}, {});
          Path path{std::string(list), i};
          if (!in.path.empty()) path.insert(path.end(), in.path.begin() + 1, in.path.end());
          return Located{path, in.message};
        }
      }
    }
    // the warm start's gains file names itself
    if (d.is_object() && d.contains("warm_start") && d["warm_start"].is_string()) {
      const std::string w = d["warm_start"].get<std::string>();
      for (const std::string& name : {(dir / w).string(), fs::path(w).filename().string()}) {
        if (starts_with(message, name + ": ")) return Located{path_of("warm_start"), message};
      }
    }
    return std::nullopt;
  };
  pass.substitute = [](json& d, const Path& path) {
    // "parameters" is required: its stand-in is the law's default space
    if (path != path_of("parameters") || !d.is_object() ||
        d.value("parameters", json()) == "default") {
      return false;
    }
    d["parameters"] = "default";
    return true;
  };
  pass.follows = [base_reshaped](const Path& error, const std::vector<Path>&) {
    // paths into a base whose plant or controller was replaced by the default
    return base_reshaped && (is_key(error.front(), "parameters") ||
                             is_key(error.front(), "warm_start") || is_key(error.front(), "cost"));
  };
  const PassResult r = run_pass(doc, pass);
  for (const Located& p : r.problems) report.add(to_text(p.path), p.message);
  report.failed |= r.failed;
}

/// The channel count of the gains' base experiment (embedded or the default plant).
std::optional<int> base_channels(const json& gains) {
  try {
    const json* base = find_in(gains, path_of("base_experiment.document"));
    json doc = base ? *base : json{{"plant", {{"type", gains.value("plant_type", json())}}}};
    doc.erase("controller");
    return load_experiment(doc, "base").plant->channel_count();
  } catch (const std::exception&) {
    return std::nullopt;
  }
}

void check_gains(json doc, const std::string& source, Report& report) {
  Pass pass;
  pass.source = source;
  pass.load = [source](const json& d) {
    tuner::validate_gains(d, source);
    const Path base_path = path_of("base_experiment.document");
    if (const json* base = find_in(d, base_path)) {
      if (!base->is_object()) {
        throw InputError(source + ": base_experiment.document: expected an experiment (an object)");
      }
      const json applied =
          tuner::apply_gains(*base, source + ": base_experiment.document", d, source);
      (void)load_experiment(applied, source);
      return;
    }
    // no embedded base: the default plant of plant_type, where its channel orders are fixed
    const std::string type = d["plant_type"].get<std::string>();
    if (type == "robot2dof" || type == "servo_hydraulic" || type == "pendulum") {
      const json minimal = {{"plant", {{"type", type}}}};
      const json applied = tuner::apply_gains(minimal, source + ": plant_type", d, source);
      (void)load_experiment(applied, source);
    }
  };
  pass.locate = [](const std::string& message, const json& d) -> std::optional<Located> {
    const Path type = path_of("base_experiment.document.plant.type");
    if (starts_with(message, "unknown plant type") && find_in(d, type)) {
      return Located{type, message};
    }
    return std::nullopt;
  };
  pass.substitute = [](json& d, const Path& path) {
    if (!d.is_object()) return false;
    static const std::vector<std::string> types = {"fintsc", "ntsmc", "synergetic"};
    const auto valid_type = [&](const json* v) {
      return v && v->is_string() &&
             std::find(types.begin(), types.end(), v->get<std::string>()) != types.end();
    };
    const json* declared = find_in(d, path_of("controller_type"));
    const json* in_section = find_in(d, path_of("controller.type"));
    const std::string key = to_text(path);
    json value;
    if (key == "syntune_gains") {
      value = tuner::kGainsFormat;
    } else if (key == "plant_type") {
      const json* base_type = find_in(d, path_of("base_experiment.document.plant.type"));
      value = base_type && base_type->is_string() ? *base_type : json("robot2dof");
    } else if (key == "controller_type") {
      value = valid_type(in_section) ? *in_section : json("fintsc");
    } else if (key == "channels") {
      value = base_channels(d).value_or(1);
    } else if (key == "controller") {
      value = {{"type", valid_type(declared) ? *declared : json("fintsc")}};
    } else if (const json* section = find_in(d, path_of("controller"));
               key == "controller.type" && section && section->is_object() &&
               valid_type(declared)) {
      value = *declared;
    } else {
      return false;
    }
    json* node = find_in(d, path);
    if (node && *node == value) return false;
    if (path.size() == 1) {
      d[key] = value;
    } else {
      d["controller"]["type"] = value;
    }
    return true;
  };
  const PassResult r = run_pass(doc, pass);
  for (const Located& p : r.problems) report.add(to_text(p.path), p.message);
  report.failed |= r.failed;
}

/// A scenario entry (tuning files' form) at `at`: name, weight and scenario keys.
void check_scenario_entry(const json& e, const std::string& at, Report& report) {
  if (!e.is_object()) {
    report.add(at, std::string("expected an object, got ") + json_type_name(e));
    return;
  }
  std::vector<std::string> allowed = scenario_keys();
  allowed.insert(allowed.begin(), {"name", "weight"});
  for (auto it = e.begin(); it != e.end(); ++it) {
    if (std::find(allowed.begin(), allowed.end(), it.key()) == allowed.end()) {
      report.add(at + "." + it.key(), "unknown key (allowed here: " + allowed_list(allowed) + ")");
    }
  }
  if (e.contains("name") && !e["name"].is_string()) {
    report.add(at + ".name", std::string("expected a string, got ") + json_type_name(e["name"]));
  }
  if (e.contains("weight") && !(e["weight"].is_number() && e["weight"].get<double>() > 0)) {
    report.add(at + ".weight", excerpt(e["weight"].dump()) + ": expected a number > 0");
  }
}

void check_compare(const json& doc, const std::string& source, const fs::path& dir,
                   Report& report) {
  (void)source;
  if (!doc.is_object()) {
    report.add("", std::string("expected an object, got ") + json_type_name(doc));
    return;
  }
  const std::vector<std::string> keys = {"budget",  "description", "holdout",         "name",
                                         "seeds",   "smoke",       "syntune_compare", "threads",
                                         "untuned", "variants"};
  for (auto it = doc.begin(); it != doc.end(); ++it) {
    if (std::find(keys.begin(), keys.end(), it.key()) == keys.end()) {
      report.add(it.key(), "unknown key (allowed here: " + allowed_list(keys) + ")");
    }
  }
  const json version = doc.value("syntune_compare", json());
  if (integral(version) != 1) {
    report.add("syntune_compare",
               excerpt(version.dump()) + ": this syntune reads comparison format 1");
  }
  for (const char* key : {"name", "description"}) {
    if (doc.contains(key) && !doc[key].is_string()) {
      report.add(key, std::string("expected a string, got ") + json_type_name(doc[key]));
    }
  }
  const auto integer = [&](const char* key, long long lo, long long hi) {
    if (!doc.contains(key)) return;
    const auto v = integral(doc[key]);
    if (!v || *v < lo || *v > hi) {
      report.add(key, excerpt(doc[key].dump()) + ": expected an integer in [" + std::to_string(lo) +
                          ", " + std::to_string(hi) + "]");
    }
  };
  integer("budget", 1, 100000000);
  integer("seeds", 1, 1000);
  integer("threads", 0, 1024);

  // ---- variants: each tuning checked as a tuning file
  if (!doc.contains("variants")) {
    report.add("variants", "missing required key");
  } else if (!doc["variants"].is_array() || doc["variants"].empty()) {
    report.add("variants", "expected a non-empty array of {\"name\", \"tuning\"}");
  } else {
    const json& variants = doc["variants"];
    std::vector<std::string> names;
    for (std::size_t i = 0; i < variants.size(); ++i) {
      const std::string at = "variants[" + std::to_string(i) + "]";
      const json& v = variants[i];
      if (!v.is_object()) {
        report.add(at, std::string("expected an object, got ") + json_type_name(v));
        continue;
      }
      for (auto it = v.begin(); it != v.end(); ++it) {
        if (it.key() != "name" && it.key() != "tuning") {
          report.add(at + "." + it.key(), "unknown key (allowed here: name, tuning)");
        }
      }
      if (!v.contains("name")) {
        report.add(at + ".name", "missing required key");
      } else if (!v["name"].is_string() || v["name"].get<std::string>().empty()) {
        report.add(at + ".name", "expected a non-empty string");
      } else {
        const std::string name = v["name"].get<std::string>();
        if (std::find(names.begin(), names.end(), name) != names.end()) {
          report.add(at + ".name", "'" + excerpt(name) + "' is used twice");
        }
        names.push_back(name);
      }
      if (!v.contains("tuning")) {
        report.add(at + ".tuning", "missing required key");
      } else if (v["tuning"].is_string()) {
        check_tuning_file(v["tuning"].get<std::string>(), dir, at + ".tuning", report);
      } else if (v["tuning"].is_object()) {
        Report nested;
        check_tuning(v["tuning"], source + ": " + at + ".tuning", dir, nested);
        for (const Problem& p : nested.problems)
          report.add(join(at + ".tuning", p.path), p.message);
        report.failed |= nested.failed;
      } else {
        report.add(at + ".tuning",
                   "expected a tuning file path (string) or an inline tuning "
                   "document (object)");
      }
    }
  }

  // ---- held-out scenarios, as in tuning files
  if (doc.contains("holdout")) {
    const json& holdout = doc["holdout"];
    if (!holdout.is_array()) {
      report.add("holdout", "expected an array of scenarios");
    } else {
      std::vector<std::string> names;
      for (std::size_t i = 0; i < holdout.size(); ++i) {
        const std::string at = "holdout[" + std::to_string(i) + "]";
        check_scenario_entry(holdout[i], at, report);
        const std::string name =
            holdout[i].is_object() && holdout[i].contains("name") && holdout[i]["name"].is_string()
                ? holdout[i]["name"].get<std::string>()
                : "holdout" + std::to_string(i + 1);
        if (std::find(names.begin(), names.end(), name) != names.end()) {
          report.add(at + ".name", "'" + excerpt(name) + "' is used twice");
        }
        names.push_back(name);
      }
    }
  }
}

std::string format_of(const json& doc) {
  if (doc.is_object()) {
    if (doc.contains("syntune_tuning")) return "tuning";
    if (doc.contains("syntune_gains")) return "gains";
    if (doc.contains("syntune_compare")) return "comparison";
    if (doc.contains("syntune_reproduce")) return "reproduction";
  }
  return "experiment";
}

}  // namespace

CLI::App* add_validate_subcommand(CLI::App& app, std::string& path) {
  CLI::App* cmd = app.add_subcommand(
      "validate", "check an experiment, tuning, gains or comparison file without running it");
  cmd->add_option("file", path, "the file (JSON)")->required();
  return cmd;
}

int validate_command(const std::string& path) {
  return validate_file(path, std::cout, std::cerr);
}

int validate_file(const std::string& path, std::ostream& out, std::ostream& err) {
  Report report;
  std::string format = "JSON";
  try {
    const json doc = read_json_file(path);
    format = format_of(doc);
    const fs::path dir = fs::path(path).parent_path();
    if (format == "tuning") {
      check_tuning(doc, path, dir, report);
    } else if (format == "gains") {
      check_gains(doc, path, report);
    } else if (format == "comparison") {
      check_compare(doc, path, dir, report);
    } else if (format == "reproduction") {
      try {
        (void)tuner::load_reproduction(doc, path, dir);
      } catch (const InputError& e) {
        const std::string m = e.what();
        report.add("", starts_with(m, path + ": ") ? m.substr(path.size() + 2) : m);
      }
    } else {
      check_experiment(doc, path, report);
    }
  } catch (const InputError& e) {  // the file cannot be read or parsed
    const std::string m = e.what();
    report.add("", starts_with(m, path + ": ") ? m.substr(path.size() + 2) : m);
  } catch (const std::exception& e) {
    report.failed = true;
    report.add("", std::string("the check itself failed: ") + e.what());
  }
  for (const Problem& p : report.problems) {
    err << path << ": " << (p.path.empty() ? "(document)" : p.path) << ": " << p.message << "\n";
  }
  if (report.problems.empty()) {
    out << path << ": valid " << format << " file\n";
    return 0;
  }
  const std::size_t n = report.problems.size();
  out << path << ": invalid " << format << " file (" << n << (n == 1 ? " problem" : " problems")
      << ")\n";
  return report.failed ? 1 : 2;
}

}  // namespace syntune::cli
