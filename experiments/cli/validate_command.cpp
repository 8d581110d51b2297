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
#include <set>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "cli_support.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/studies/comparison.hpp"
#include "syntune/studies/reproduction.hpp"
#include "syntune/tuner/document_path.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/pareto_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace syntune::cli {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------- paths into a document

using Segment = tuner::DocumentPath::Segment;  // a key or an index
using Path = std::vector<Segment>;

std::string to_text(const Path& path) {
  return tuner::DocumentPath::of(path).text();
}

std::string join(const std::string& prefix, const std::string& path) {
  if (path.empty()) return prefix;
  return prefix.empty() || path.front() == '[' ? prefix + path : prefix + "." + path;
}

bool is_key(const Segment& seg, std::string_view key) {
  const auto* k = std::get_if<std::string>(&seg);
  return k && *k == key;
}

/// The name of validate's stand-in for entry `i` of `list`: "WHAT i+1 (validate's
/// stand-in)", primed until no other entry has it as its `key`.
std::string stand_in_name(const json& list, std::size_t i, const char* key,
                          const std::string& what) {
  const auto taken = [&](const std::string& name) {
    for (std::size_t k = 0; k < list.size(); ++k) {
      const json& e = list[k];
      if (k != i && e.is_object() && e.contains(key) && e[key] == name) return true;
    }
    return false;
  };
  std::string name = what + " " + std::to_string(i + 1) + " (validate's stand-in)";
  while (taken(name)) name += "'";
  return name;
}

/// `path` is the name, metric or reference of a tuning file's objective (objectives[i].KEY).
bool objective_value(const Path& path) {
  return path.size() == 3 && is_key(path[0], "objectives") &&
         std::holds_alternative<std::size_t>(path[1]) &&
         (is_key(path[2], "name") || is_key(path[2], "metric") || is_key(path[2], "reference"));
}

/// `a` is `b` or above it.
bool is_prefix(const Path& a, const Path& b) {
  return a.size() <= b.size() && std::equal(a.begin(), a.end(), b.begin());
}

template <class J>
J* find_in(J& document, const Path& path) {
  return tuner::DocumentPath::of(path).find(document);
}

/// A path as the loaders write them (key.key[i]); nothing when a key holds characters a
/// path cannot spell (an unknown key "a b"): such a problem is reported for the document.
std::optional<Path> parsed(const std::string& text) {
  try {
    return tuner::DocumentPath::parse(text).segments();
  } catch (const std::invalid_argument&) {
    return std::nullopt;
  }
}

Path path_of(const std::string& text) {
  return parsed(text).value();
}

/// A problem: where in the document, and what is wrong there.
struct Located {
  Path path;            ///< empty: the document itself, or no path in it
  std::string message;  ///< the loader's detail (its whole message when not located here)
};

// ---------------------------------------------------------------- one problem per loader run

/// One loader over a document, and how to read and repair what it refuses.
struct Pass {
  std::string source;                     ///< what the loader's messages start with
  std::function<void(const json&)> load;  ///< @throws InputError
  /// Documents the loader reads embedded in this one (at these paths), under the names
  /// Location gives them ("FILE: PATH"): their errors are located here too.
  std::vector<Path> embedded;
  /// Writes a valid stand-in at `path` (where the loader requires a value); false when the
  /// format has none there.
  std::function<bool(json&, const Path&)> substitute;
  /// An error (where, what) that follows from edits elsewhere (where they started):
  /// repaired, not reported.
  std::function<bool(const Path&, const std::string&, const std::vector<Path>&)> follows;
  /// A stand-in `substitute` writes at this path, a value inside a list entry, keeps what
  /// the list's own rules read, as a whole entry's stand-in does: an error of the list that
  /// follows it is the file's. Unset: only whole entries' stand-ins do.
  std::function<bool(const Path&)> keeps_list_rules;
};

/// Where `e` is in the document of `pass`.
Located locate(const InputError& e, const Pass& pass) {
  const Location& where = e.where();
  const auto at = [&](Path prefix) -> Located {
    if (where.path.empty()) return {std::move(prefix), e.detail()};
    const std::optional<Path> inner = parsed(where.path);
    if (!inner) return {{}, e.what()};
    prefix.insert(prefix.end(), inner->begin(), inner->end());
    return {std::move(prefix), e.detail()};
  };
  if (where.source == pass.source) return at({});
  for (const Path& embedded : pass.embedded) {
    if (where.source == Location(pass.source, to_text(embedded)).text()) return at(embedded);
  }
  return {{}, e.what()};
}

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
  /// `level` is a list entry, or a value in one, replaced by a stand-in that keeps what the
  /// list's own rules read (see the tuning file's objectives): an error of the list is the
  /// file's.
  bool entry_stood_in = false;

  bool relates_to(const Path& error) const {
    const bool above = error.size() < level.size();
    return (is_prefix(error, level) && !(entry_stood_in && above)) ||
           (!removed_entry && is_prefix(level, error));
  }
};

/// Lists whose entries stand alone: an entry (an object, or a name of "untuned") can be
/// dropped without changing what the others mean. (In the other lists, per channel or per
/// fuzzy set, the count matters.)
bool entries_stand_alone(const Path& list) {
  static const std::vector<std::string> keys = {"parameters", "scenarios",    "holdout",  "sines",
                                                "steps",      "terms",        "variants", "plots",
                                                "checks",     "requirements", "untuned"};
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
      if (pass.substitute && pass.substitute(doc, repair.level)) {
        repair.entry_stood_in =
            index != nullptr || (pass.keeps_list_rules && pass.keeps_list_rules(repair.level));
        return true;
      }
      if (index && node && node->is_object() && !node->empty()) {
        *node = json::object();
        return true;
      }
      continue;
    }
    if (repair.step == 1) {  // without it
      repair.step = 2;
      if (index && node && entries_stand_alone(parent)) {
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
    std::optional<Located> at;
    try {
      pass.load(doc);
      result.passed = true;
      return result;
    } catch (const InputError& e) {
      at = locate(e, pass);
    } catch (const std::exception& e) {
      result.failed = true;
      add({{}, std::string("the check itself failed: ") + e.what()});
      return result;
    }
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
    if (!pass.follows || !pass.follows(at->path, at->message, result.edited)) {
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

Pass experiment_pass(const std::string& source) {
  Pass pass;
  pass.source = source;
  pass.load = [source](const json& doc) { (void)load_experiment(doc, source); };
  pass.substitute = [](json& doc, const Path& path) {
    const std::size_t n = path.size();
    // an expression plant's f or b that does not parse: a stand-in that reads the
    // parameters its text names, so that none of them is then called unused
    if (n >= 4 && is_key(path[0], "plant") &&
        (is_key(path[n - 1], "f") || is_key(path[n - 1], "b")) && is_key(path[n - 3], "channels")) {
      json* expression = find_in(doc, path);
      if (!expression) return false;
      std::set<std::string> named;  // the identifiers of its text
      if (expression->is_string()) {
        const std::string text = expression->get<std::string>();
        for (std::size_t i = 0; i < text.size();) {
          const auto letter = [&](std::size_t k) {
            return std::isalpha(static_cast<unsigned char>(text[k])) || text[k] == '_';
          };
          if (!letter(i)) {
            ++i;
            continue;
          }
          std::size_t j = i;
          while (j < text.size() &&
                 (letter(j) || std::isdigit(static_cast<unsigned char>(text[j]))))
            ++j;
          named.insert(text.substr(i, j - i));
          i = j;
        }
      }
      std::string names;
      const json* parameters = find_in(doc, Path{std::string("plant"), std::string("parameters")});
      if (parameters && parameters->is_object()) {
        for (const auto& [name, value] : parameters->items())
          if (named.contains(name)) names += (names.empty() ? "" : "+") + name;
      }
      const std::string reads = names.empty() ? "" : "+0*(" + names + ")";
      const std::string stand_in = (is_key(path[n - 1], "f") ? "0" : "1") + reads;
      if (*expression == stand_in) return false;
      *expression = stand_in;
      return true;
    }
    // a fuzzy consequent's interval is required: [1, 1] (x gamma) keeps the rules' names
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
  pass.follows = [](const Path& error, const std::string&, const std::vector<Path>& edited) {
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

/// A tuning file's base it cannot read (missing, not a file, not JSON, not given): the
/// default experiment in its place, inline, and no patch of the other base, so that the
/// rest of the file is still read (its paths into the base are then not judged).
void replace_base(json& tuning) {
  tuning["experiment"] = json::parse(default_experiment_json());
  tuning.erase("experiment_patch");
}

void check_tuning(const json& document, const std::string& source, const fs::path& dir,
                  Report& report) {
  json doc = document;
  // ---- the base experiment first, as an experiment; the tuning loader then gets it
  // repaired and inline
  bool base_reshaped = false;
  bool base_replaced = false;  // by the default experiment: a base it could not read
  const json* ex = doc.is_object() && doc.contains("experiment") ? &doc["experiment"] : nullptr;
  if (ex && (ex->is_string() || ex->is_object())) {
    const bool inline_base = ex->is_object();
    json base;
    std::string base_source;
    bool readable = true;
    if (inline_base) {
      base = *ex;
      base_source = source + ": experiment";
    } else {
      base_source = ex->get<std::string>();
      try {
        base = read_json_file(dir / base_source);
      } catch (const InputError& e) {
        report.add("experiment", e.what());
        readable = false;
      }
    }
    if (!readable) {  // the rest is read over the default experiment
      replace_base(doc);
      base_replaced = true;
    } else {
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
  }

  Pass pass;
  pass.source = source;
  pass.load = [&](const json& d) {
    const tuner::TuningSpec spec = tuner::load_tuning(d, source, dir);
    if (!spec.objectives.empty())
      tuner::check_pareto_budget(spec, Location(source, "optimiser.budget"));
  };
  pass.embedded = {path_of("experiment")};  // the base, inline by now
  pass.substitute = [&base_replaced](json& d, const Path& path) {
    if (!d.is_object()) return false;
    // "experiment" is required: the default experiment stands in, as for one that cannot
    // be read
    if (path == path_of("experiment") && !d.value("experiment", json()).is_object()) {
      replace_base(d);
      base_replaced = true;
      return true;
    }
    // "parameters" is required: its stand-in is the law's default space
    if (path == path_of("parameters") && d.value("parameters", json()) != "default") {
      d["parameters"] = "default";
      return true;
    }
    // a bad name, metric or reference of an objective: a good one in its place, so that
    // the entry's other keys and the list's rules (names used once, a reference on every
    // objective or on none) read what the file has. A stand-in metric comes with a stand-in
    // name where the entry has none: its default name is its metric's.
    if (objective_value(path)) {
      json& entry = *find_in(d, Path(path.begin(), path.end() - 1));
      json* value = find_in(d, path);
      if (!value || !entry.is_object()) return false;
      const std::size_t i = std::get<std::size_t>(path[1]);
      const json* list = find_in(d, path_of("objectives"));
      if (is_key(path[2], "reference")) {
        if (*value == 1.0) return false;
        *value = 1.0;
      } else if (is_key(path[2], "name")) {
        const std::string name = stand_in_name(*list, i, "name", "objective");
        if (*value == name) return false;
        *value = name;
      } else {  // metric
        if (*value == "rmse_e") return false;
        if (!entry.contains("name")) entry["name"] = stand_in_name(*list, i, "name", "objective");
        entry["metric"] = "rmse_e";
      }
      return true;
    }
    // a bad objective stands in for itself, so the others are still read: rmse_e under its
    // own name or one no other entry has, with a reference where the entry has one (where it is not
    // an object, where the others have one), so that the list's own rules read the same
    if (path.size() == 2 && is_key(path[0], "objectives") &&
        std::holds_alternative<std::size_t>(path[1])) {
      json* list = find_in(d, path_of("objectives"));
      const std::size_t i = std::get<std::size_t>(path[1]);
      if (!list || !list->is_array() || i >= list->size()) return false;
      const json& entry = (*list)[i];
      // the entry's own name where it has one: the loader judges a name before anything
      // else of the entry, so by an error elsewhere in it the name was found good, and a
      // later entry of the same name is still named
      const bool named = entry.is_object() && entry.contains("name") && entry["name"].is_string();
      json stand_in = {
          {"name", named ? entry["name"] : json(stand_in_name(*list, i, "name", "objective"))},
          {"metric", "rmse_e"}};
      bool reference = entry.is_object() && entry.contains("reference");
      if (!entry.is_object()) {
        reference = std::any_of(list->begin(), list->end(), [](const json& f) {
          return f.is_object() && f.contains("reference");
        });
      }
      if (reference) stand_in["reference"] = 1.0;
      if (entry == stand_in) return false;  // already the stand-in
      (*list)[i] = std::move(stand_in);
      return true;
    }
    // a Pareto file stays one: its optimiser and cost are read as a Pareto job's
    static const json two_objectives = {{{"name", "objective 1"}, {"metric", "rmse_e"}},
                                        {{"name", "objective 2"}, {"metric", "effort"}}};
    if (path == path_of("objectives") && d.value("objectives", json()) != two_objectives) {
      d["objectives"] = two_objectives;
      return true;
    }
    return false;
  };
  pass.keeps_list_rules = objective_value;
  pass.follows = [&base_reshaped, &base_replaced](const Path& error, const std::string& message,
                                                  const std::vector<Path>& edited) {
    // a name that is a tuned parameter's column, where the parameters were repaired: judged
    // against what stands in for them, not the file's
    if (message.find("is a tuned parameter's column already") != std::string::npos &&
        std::any_of(edited.begin(), edited.end(),
                    [](const Path& e) { return !e.empty() && is_key(e.front(), "parameters"); }))
      return true;
    // over the default experiment in place of a base it could not read, only what does not
    // depend on the base is judged: the optimiser, the file's own names, unknown keys
    if (base_replaced) {
      const bool own = is_key(error.front(), "optimiser") || is_key(error.front(), "name") ||
                       is_key(error.front(), "description") ||
                       is_key(error.front(), "syntune_tuning");
      const bool unknown_key = error.size() == 1 && message.rfind("unknown key", 0) == 0;
      return !(own || unknown_key);
    }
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
  pass.embedded = {path_of("base_experiment.document"), path_of("plant_type")};
  pass.substitute = [](json& d, const Path& path) {
    if (!d.is_object()) return false;
    static const std::vector<std::string> types = {"fintsc", "ntsmc", "synergetic"};
    const auto valid_type = [&](const json* v) {
      return v && v->is_string() &&
             std::find(types.begin(), types.end(), v->get<std::string>()) != types.end();
    };
    const json* declared = find_in(d, path_of("controller_type"));
    const json* in_section = find_in(d, path_of("controller.type"));
    const json* base_law = find_in(d, path_of("base_experiment.document.controller.type"));
    const std::string key = to_text(path);
    // the section and controller_type differ, and the section agrees with the base: the odd
    // one out is controller_type, which takes the base's law (so that what depends on the
    // law, the channels among it, is read against the right one)
    // (a problem at controller.type is repaired at its section: start_repair)
    if (key == "controller" && valid_type(in_section) && valid_type(base_law) &&
        *in_section == *base_law && (!declared || *declared != *base_law)) {
      d["controller_type"] = *base_law;
      return true;
    }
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

/// A comparison: each variant's tuning first, as a tuning file (a file's problems under
/// its name, an inline one's at its path); then the comparison loader, on a copy in
/// which those variants are left out (their errors follow from them).
void check_compare(const json& document, const std::string& source, const fs::path& dir,
                   Report& report) {
  json doc = document;
  std::vector<Path> with_problems;
  const json* variants = doc.is_object() ? find_in(doc, path_of("variants")) : nullptr;
  for (std::size_t i = 0; variants && variants->is_array() && i < variants->size(); ++i) {
    const json* tuning = find_in((*variants)[i], path_of("tuning"));
    if (!tuning || !(tuning->is_string() || tuning->is_object())) continue;
    const Path at = Path{std::string("variants"), i, std::string("tuning")};
    Report nested;
    if (tuning->is_string()) {
      check_tuning_file(tuning->get<std::string>(), dir, to_text(at), nested);
      for (const Problem& p : nested.problems) report.add(p.path, p.message);
    } else {
      check_tuning(*tuning, Location(source, to_text(at)).text(), dir, nested);
      for (const Problem& p : nested.problems) report.add(join(to_text(at), p.path), p.message);
    }
    report.failed |= nested.failed;
    if (!nested.problems.empty()) with_problems.push_back(at);
  }
  Pass pass;
  pass.source = source;
  pass.load = [&](const json& d) { (void)studies::load_comparison(d, source, dir); };
  pass.embedded = with_problems;
  pass.follows = [&with_problems](const Path& error, const std::string&, const std::vector<Path>&) {
    return std::any_of(with_problems.begin(), with_problems.end(), [&](const Path& v) {
      return is_prefix(Path(v.begin(), v.end() - 1), error);  // at or in that variant
    });
  };
  const PassResult r = run_pass(doc, pass);
  for (const Located& p : r.problems) report.add(to_text(p.path), p.message);
  report.failed |= r.failed;
}

/// A reproduction file, through its loader.
void check_reproduction(json doc, const std::string& source, const fs::path& dir, Report& report) {
  Pass pass;
  pass.source = source;
  pass.load = [&](const json& d) { (void)studies::load_reproduction(d, source, dir); };
  // a row's label that is empty or another row's: a label of its own stands in, so that
  // the rest is still read (removing the label, then the row, then the list hid it all);
  // plots and checks that name the label still find the row that has it
  pass.substitute = [](json& d, const Path& path) {
    if (path.size() != 3 || !is_key(path[0], "rows") ||
        !std::holds_alternative<std::size_t>(path[1]) || !is_key(path[2], "label"))
      return false;
    json* rows = find_in(d, path_of("rows"));
    const std::size_t i = std::get<std::size_t>(path[1]);
    if (!rows || !rows->is_array() || i >= rows->size() || !(*rows)[i].is_object()) return false;
    (*rows)[i]["label"] = stand_in_name(*rows, i, "label", "row");
    return true;
  };
  // once a label stood in, a name of a row that is no row's may be the label the file
  // meant: those follow from the repaired label, and are not reported
  pass.follows = [](const Path&, const std::string& message, const std::vector<Path>& edited) {
    const bool relabelled = std::any_of(edited.begin(), edited.end(), [](const Path& e) {
      return e.size() == 3 && is_key(e[0], "rows") && is_key(e[2], "label");
    });
    return relabelled && message.ends_with("is not a row label");
  };
  const PassResult r = run_pass(doc, pass);
  for (const Located& p : r.problems) report.add(to_text(p.path), p.message);
  report.failed |= r.failed;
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
      check_reproduction(doc, path, dir, report);
    } else {
      check_experiment(doc, path, report);
    }
  } catch (const InputError& e) {  // the file cannot be read or parsed (a number's key)
    const bool here = e.where().source == path;
    report.add(here ? e.where().path : "", here ? e.detail() : e.what());
  } catch (const std::exception& e) {
    report.failed = true;
    report.add("", std::string("the check itself failed: ") + e.what());
  }
  for (const Problem& p : report.problems) {
    err << terminal_safe_line(path + ": " + (p.path.empty() ? "(document)" : p.path) + ": " +
                              p.message)
        << "\n";
  }
  if (report.problems.empty()) {
    out << terminal_safe_line(path) << ": valid " << format << " file\n";
    return 0;
  }
  const std::size_t n = report.problems.size();
  out << terminal_safe_line(path) << ": invalid " << format << " file (" << n
      << (n == 1 ? " problem" : " problems") << ")\n";
  return report.failed ? 1 : 2;
}

}  // namespace syntune::cli
