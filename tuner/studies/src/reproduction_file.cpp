// The reproduction files (experiments/paper/*.json): finding them and loading one into a
// ReproductionSpec, every key checked (reproduction.hpp).
#include <algorithm>
#include <map>

#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/studies/reproduction.hpp"

namespace syntune::studies {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The metrics a reproduction file may name.
const std::vector<std::string>& metric_names() {
  static const std::vector<std::string> names{
      "rmse_e", "rmse_de",         "rmse_dde",       "nmse_percent", "iae",
      "effort", "total_variation", "hf_power_share", "max_abs_u",    "convergence_time"};
  return names;
}

// Whether `m` is one of metric_names().
bool known_metric(const std::string& m) {
  return std::find(metric_names().begin(), metric_names().end(), m) != metric_names().end();
}

// The string at `key`, which the file must give.
std::string required_string(JsonObject& o, const std::string& key) {
  const json& v = o.require(key);
  if (!v.is_string()) {
    throw InputError(o.where(key), std::string("expected a string, got ") + json_type_name(v));
  }
  return v.get<std::string>();
}

// The string at `key`, which the file must give, one of `allowed`.
std::string required_choice(JsonObject& o, const std::string& key,
                            const std::vector<std::string>& allowed) {
  (void)required_string(o, key);
  return o.choice(key, "", allowed);
}

// The array of strings at `key`; empty when absent.
std::vector<std::string> strings_at(JsonObject& o, const std::string& key) {
  std::vector<std::string> out;
  const json* a = o.get(key);
  if (!a) return out;
  if (!a->is_array()) throw InputError(o.where(key), "expected an array of strings");
  for (std::size_t i = 0; i < a->size(); ++i) {
    if (!(*a)[i].is_string()) throw InputError(o.where(key).index(i), "expected a string");
    out.push_back((*a)[i].get<std::string>());
  }
  return out;
}

// The entries of the array at `key` (empty when absent and not `required`), as objects.
std::vector<JsonObject> entries_at(JsonObject& o, const std::string& key, bool required) {
  std::vector<JsonObject> out;
  const json* a = required ? &o.require(key) : o.get(key);
  if (!a) return out;
  if (!a->is_array() || (required && a->empty())) {
    throw InputError(o.where(key), required ? "expected a non-empty array" : "expected an array");
  }
  for (std::size_t i = 0; i < a->size(); ++i) {
    out.push_back(o.child((*a)[i], o.child_path(key) + "[" + std::to_string(i) + "]", nullptr));
  }
  return out;
}

// Whether a name can name files: 1 to 64 characters from [A-Za-z0-9_-].
bool safe_name(const std::string& s) {
  return !s.empty() && s.size() <= 64 && std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

// The row labels of a file, for plots and checks that name rows.
class RowLabels {
 public:
  explicit RowLabels(const std::map<std::string, std::size_t>& index) : index_(index) {}

  /// The index of the row labelled by the string at `key` of `o` (required).
  std::size_t index_at(JsonObject& o, const std::string& key) const {
    return index_of(o.require(key), o.where(key));
  }

  /// The indices of the row labels listed at `key` of `o`; empty when absent.
  std::vector<std::size_t> list(JsonObject& o, const std::string& key) const {
    std::vector<std::size_t> out;
    const json* a = o.get(key);
    if (!a) return out;
    if (!a->is_array()) throw InputError(o.where(key), "expected an array of row labels");
    for (std::size_t i = 0; i < a->size(); ++i) {
      out.push_back(index_of((*a)[i], o.where(key).index(i)));
    }
    return out;
  }

 private:
  std::size_t index_of(const json& label, const Location& at) const {
    if (!label.is_string() || !index_.count(label.get<std::string>())) {
      throw InputError(at,
                       (label.is_string() ? "'" + excerpt(label.get<std::string>()) + "'"
                                          : excerpt(label.dump())) +
                           " is not a row label",
                       InputError::Form::equals);
    }
    return index_.at(label.get<std::string>());
  }

  const std::map<std::string, std::size_t>& index_;
};

// The file's own fields: name, title, paper reference, description and choices.
ReproductionSpec load_header(JsonObject& root) {
  ReproductionSpec spec;
  spec.source = root.source();
  spec.name = root.string("name", fs::path(root.source()).stem().string());
  if (!safe_name(spec.name)) {
    throw InputError(
        root.where("name"),
        "'" + excerpt(spec.name) + "': 1 to 64 characters from [A-Za-z0-9_-] (it names files)",
        InputError::Form::equals);
  }
  spec.title = root.string("title", spec.name);
  spec.paper_ref = required_string(root, "paper");
  spec.description = root.string("description", "");
  spec.choices = strings_at(root, "choices");
  return spec;
}

// A row's "patch": one merge patch or an array of them, appended to row.patches.
void load_row_patches(JsonObject& r, ReproductionRowSpec& row) {
  const json* p = r.get("patch");
  if (!p) return;
  if (p->is_object()) {
    row.patches.push_back(*p);
  } else if (p->is_array()) {
    for (std::size_t i = 0; i < p->size(); ++i) {
      if (!(*p)[i].is_object()) {
        throw InputError(r.where("patch").index(i), "expected a merge patch (an object)");
      }
      row.patches.push_back((*p)[i]);
    }
  } else {
    throw InputError(r.where("patch"), "expected a merge patch (object) or an array of them");
  }
}

// A row's "paper": {metric: {channel: number}}, the values printed in the paper.
json load_row_paper(JsonObject& r) {
  const json* p = r.get("paper");
  if (!p) return json::object();
  const Location at = r.where("paper");
  if (!p->is_object()) throw InputError(at, "expected an object {metric: {channel: value}}");
  for (const auto& [metric, by_channel] : p->items()) {
    if (!known_metric(metric)) throw InputError(at.key(metric), "unknown metric");
    if (!by_channel.is_object()) throw InputError(at.key(metric), "expected {channel: value}");
    for (const auto& [ch, v] : by_channel.items()) {
      if (!v.is_number()) throw InputError(at.key(metric).key(ch), "expected a number");
    }
  }
  return *p;
}

// Row i of the file; its label is added to `index` (an error if used twice).
ReproductionRowSpec load_row(JsonObject r, std::size_t i, const fs::path& dir,
                             const json& file_patch, std::map<std::string, std::size_t>& index) {
  ReproductionRowSpec row;
  row.label = required_string(r, "label");
  if (row.label.empty() || !index.emplace(row.label, i).second) {
    throw InputError(r.where("label"), "'" + excerpt(row.label) + "' is empty or used twice",
                     InputError::Form::equals);
  }
  row.experiment = dir / required_string(r, "experiment");
  try {
    row.experiment_document = read_json_file(row.experiment);
    record_input_file(row.experiment);
  } catch (const InputError& e) {
    throw e.within(r.where("experiment"));
  }
  if (!file_patch.empty()) row.patches.push_back(file_patch);
  load_row_patches(r, row);
  // the experiment as the row runs it, checked now: a bad patch is an input error of this
  // file, not a failed run inside the report
  json patched = row.experiment_document;
  for (const json& p : row.patches) patched.merge_patch(p);
  try {
    (void)load_experiment(patched, row.experiment.filename().string() + " with its patches");
  } catch (const InputError& e) {
    const bool own_patch = r.has("patch");
    throw e.within(own_patch            ? r.where("patch")
                   : file_patch.empty() ? r.where("experiment")
                                        : Location(r.source(), "patch"));
  }
  if (r.has("gains")) {
    row.gains = dir / required_string(r, "gains");
    if (!fs::is_regular_file(*row.gains)) {
      throw InputError(r.where("gains"), row.gains->string() +
                                             ": no such file (made by syntune tune " +
                                             tuning_file_for(*row.gains).string() + ")");
    }
  }
  row.paper = load_row_paper(r);
  r.finish();
  return row;
}

// The file's "metrics": known metric names, rmse_e when absent.
std::vector<std::string> load_metrics(JsonObject& root) {
  std::vector<std::string> metrics = strings_at(root, "metrics");
  for (std::size_t i = 0; i < metrics.size(); ++i) {
    if (!known_metric(metrics[i])) {
      throw InputError(root.where("metrics").index(i),
                       "'" + excerpt(metrics[i]) + "' is not a metric", InputError::Form::equals);
    }
  }
  if (metrics.empty()) metrics = {"rmse_e"};
  return metrics;
}

// One entry of "plots"; a plot that names no rows shows all `row_count` of them.
ReproductionPlotSpec load_plot(JsonObject p, const RowLabels& labels, std::size_t row_count) {
  ReproductionPlotSpec plot;
  plot.kind = required_choice(p, "kind", {"tracking", "control", "mu"});
  plot.rows = labels.list(p, "rows");
  if (plot.rows.empty()) {
    for (std::size_t k = 0; k < row_count; ++k) plot.rows.push_back(k);
  }
  if (const json* w = p.get("window")) {
    if (!w->is_array() || w->size() != 2 || !(*w)[0].is_number() || !(*w)[1].is_number() ||
        !((*w)[0].get<double>() >= 0) || !((*w)[0].get<double>() < (*w)[1].get<double>())) {
      throw InputError(p.where("window"),
                       excerpt(w->dump()) + ": expected [t0, t1] with 0 <= t0 < t1",
                       InputError::Form::equals);
    }
    plot.window = std::make_pair((*w)[0].get<double>(), (*w)[1].get<double>());
  }
  plot.title = p.string("title", plot.kind);
  p.finish();
  return plot;
}

// The rows a check compares, by its kind (row/than, row/among, rows/than, among or rows).
void load_check_rows(JsonObject& c, const RowLabels& labels, ReproductionCheckSpec& check) {
  if (check.kind == "lower") {
    check.rows = {labels.index_at(c, "row")};
    check.than = {labels.index_at(c, "than")};
  } else if (check.kind == "lowest") {
    check.rows = {labels.index_at(c, "row")};
    check.than = labels.list(c, "among");
    if (check.than.empty()) throw InputError(c.where("among"), "required, row labels");
  } else if (check.kind == "growth_lower") {
    check.rows = labels.list(c, "rows");
    check.than = labels.list(c, "than");
    if (check.rows.size() != 2 || check.than.size() != 2) {
      throw InputError(c.where(), "rows and than: [first, last] each");
    }
  } else if (check.kind == "spread") {
    check.rows = labels.list(c, "among");
    if (check.rows.size() < 2) throw InputError(c.where("among"), "two or more row labels");
  } else {  // converges, completes
    check.rows = labels.list(c, "rows");
    if (check.rows.empty()) throw InputError(c.where("rows"), "required, row labels");
  }
}

// One entry of "checks": its claim, kind, metric, gains, ratio and rows.
ReproductionCheckSpec load_check(JsonObject c, const RowLabels& labels) {
  ReproductionCheckSpec check;
  std::vector<std::string> claims;
  for (const ClaimText& t : claim_texts()) claims.push_back(t.id);
  check.claim = required_choice(c, "claim", claims);
  check.kind = required_choice(
      c, "kind", {"lower", "lowest", "growth_lower", "spread", "converges", "completes"});
  check.metric = c.choice("metric", "rmse_e", metric_names());
  check.gains = c.choice("gains", "both", {"paper", "tuned", "both"});
  check.sweep = c.string("sweep", "");
  if (const auto ratio = c.optional_number("ratio")) {
    if (!(*ratio > 1.0)) {
      throw InputError(c.where("ratio"),
                       excerpt(c.raw()["ratio"].dump()) + ": expected a number > 1",
                       InputError::Form::equals);
    }
    check.ratio = *ratio;
  }
  load_check_rows(c, labels, check);
  for (const char* key : {"row", "than", "rows", "among"}) (void)c.get(key);  // by kind
  c.finish();
  return check;
}

}  // namespace

fs::path tuning_file_for(const fs::path& gains_file) {
  std::string stem = gains_file.filename().string();
  const std::string suffix = ".gains.json";
  if (stem.size() > suffix.size() &&
      stem.compare(stem.size() - suffix.size(), suffix.size(), suffix) == 0) {
    stem = stem.substr(0, stem.size() - suffix.size());
  } else {
    stem = gains_file.stem().string();
  }
  return gains_file.parent_path() / ("tune_" + stem + ".json");
}

std::vector<fs::path> reproduction_files(const fs::path& folder) {
  std::vector<fs::path> files;
  if (!fs::is_directory(folder)) return files;
  for (const auto& entry : fs::directory_iterator(folder)) {
    if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
    try {
      const json doc = read_json_file(entry.path());
      if (doc.is_object() && doc.contains("syntune_reproduce")) files.push_back(entry.path());
    } catch (const InputError&) {
      files.push_back(entry.path());  // load_reproduction_file reports it
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

ReproductionSpec load_reproduction(const json& doc, const std::string& source,
                                   const fs::path& dir) {
  JsonObject root(doc, source, "");
  const json& version = root.require("syntune_reproduce");
  if (version != kReproduceFormat) {
    throw InputError(root.where("syntune_reproduce"),
                     excerpt(version.dump()) + ": this syntune reads reproduction format " +
                         std::to_string(kReproduceFormat),
                     InputError::Form::equals);
  }
  ReproductionSpec spec = load_header(root);
  const json* file_patch = root.get("patch");
  if (file_patch && !file_patch->is_object()) {
    throw InputError(root.where("patch"), "expected a merge patch (an object)");
  }
  std::map<std::string, std::size_t> index;
  const std::vector<JsonObject> rows = entries_at(root, "rows", true);
  for (std::size_t i = 0; i < rows.size(); ++i) {
    spec.rows.push_back(
        load_row(rows[i], i, dir, file_patch ? *file_patch : json::object(), index));
  }
  const RowLabels labels(index);
  spec.metrics = load_metrics(root);
  for (const JsonObject& p : entries_at(root, "plots", false)) {
    spec.plots.push_back(load_plot(p, labels, spec.rows.size()));
  }
  for (const JsonObject& c : entries_at(root, "checks", false)) {
    spec.checks.push_back(load_check(c, labels));
  }
  if (auto smoke = root.object("smoke")) {
    spec.smoke_horizon = smoke->number("horizon", 1.0);
    require_in(spec.smoke_horizon, Range::positive(), smoke->where(), "horizon");
    smoke->finish();
  }
  root.finish();
  return spec;
}

ReproductionSpec load_reproduction_file(const fs::path& path) {
  const json doc = read_json_file(path);
  record_input_file(path);
  return load_reproduction(doc, path.filename().string(), path.parent_path());
}

}  // namespace syntune::studies
