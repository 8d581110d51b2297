// The reproduction files (experiments/paper/*.json): finding them and loading one into a
// ReproductionSpec, every key checked (reproduction.hpp).
#include <algorithm>
#include <map>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/studies/reproduction.hpp"

namespace syntune::tuner {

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

// @throws InputError naming the key when `obj` is not an object or has a key not allowed.
void only_keys(const json& obj, const std::vector<std::string>& allowed, const std::string& where) {
  if (!obj.is_object()) throw InputError(where + ": must be an object");
  for (const auto& [key, value] : obj.items()) {
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      throw InputError(where + "." + key + ": unknown key (allowed: " + list + ")");
    }
  }
}

// The string at obj[key]; `fallback` when absent (an error when `required`).
std::string string_at(const json& obj, const std::string& key, const std::string& where,
                      const std::string& fallback, bool required = false) {
  if (!obj.contains(key)) {
    if (required) throw InputError(where + "." + key + ": required");
    return fallback;
  }
  if (!obj[key].is_string()) throw InputError(where + "." + key + ": must be a string");
  return obj[key].get<std::string>();
}

// The array of strings at obj[key]; empty when absent.
std::vector<std::string> strings_at(const json& obj, const std::string& key,
                                    const std::string& where) {
  std::vector<std::string> out;
  if (!obj.contains(key)) return out;
  const json& a = obj[key];
  if (!a.is_array()) throw InputError(where + "." + key + ": must be an array of strings");
  for (const json& s : a) {
    if (!s.is_string()) throw InputError(where + "." + key + ": must be an array of strings");
    out.push_back(s.get<std::string>());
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

  /// The index of the row labelled `label`. @throws InputError at `at` if there is none.
  std::size_t index_of(const json& label, const std::string& at) const {
    if (!label.is_string() || !index_.count(label.get<std::string>())) {
      throw InputError(at + ": '" + (label.is_string() ? excerpt(label.get<std::string>()) : "?") +
                       "' is not a row label");
    }
    return index_.at(label.get<std::string>());
  }

  /// The indices of the row labels listed at obj[key]; empty when absent.
  std::vector<std::size_t> list(const json& obj, const std::string& key,
                                const std::string& at) const {
    std::vector<std::size_t> out;
    if (!obj.contains(key)) return out;
    if (!obj[key].is_array()) throw InputError(at + "." + key + ": an array of row labels");
    for (const json& l : obj[key]) out.push_back(index_of(l, at + "." + key));
    return out;
  }

 private:
  const std::map<std::string, std::size_t>& index_;
};

// The file's own fields: name, title, paper reference, description and choices.
ReproductionSpec load_header(const json& doc, const std::string& source) {
  ReproductionSpec spec;
  spec.source = source;
  spec.name = string_at(doc, "name", source, fs::path(source).stem().string());
  if (!safe_name(spec.name)) {
    throw InputError(source + ": name '" + excerpt(spec.name) +
                     "': 1 to 64 characters from [A-Za-z0-9_-] (it names files)");
  }
  spec.title = string_at(doc, "title", source, spec.name);
  spec.paper_ref = string_at(doc, "paper", source, "", true);
  spec.description = string_at(doc, "description", source, "");
  spec.choices = strings_at(doc, "choices", source);
  return spec;
}

// A row's "patch": one merge patch or an array of them, appended to row.patches.
void load_row_patches(const json& r, const std::string& at, ReproductionRowSpec& row) {
  if (!r.contains("patch")) return;
  const json& p = r["patch"];
  if (p.is_object()) {
    row.patches.push_back(p);
  } else if (p.is_array()) {
    for (const json& q : p) {
      if (!q.is_object()) throw InputError(at + ".patch: an array of objects (merge patches)");
      row.patches.push_back(q);
    }
  } else {
    throw InputError(at + ".patch: a merge patch (object) or an array of them");
  }
}

// A row's "paper": {metric: {channel: number}}, the values printed in the paper.
json load_row_paper(const json& p, const std::string& at) {
  if (!p.is_object()) throw InputError(at + ".paper: an object {metric: {channel: value}}");
  for (const auto& [metric, by_channel] : p.items()) {
    if (!known_metric(metric)) throw InputError(at + ".paper." + metric + ": unknown metric");
    if (!by_channel.is_object()) throw InputError(at + ".paper." + metric + ": {channel: value}");
    for (const auto& [ch, v] : by_channel.items()) {
      if (!v.is_number()) throw InputError(at + ".paper." + metric + "." + ch + ": a number");
    }
  }
  return p;
}

// Row i of the file; its label is added to `index` (an error if used twice).
ReproductionRowSpec load_row(const json& r, std::size_t i, const std::string& source,
                             const fs::path& dir, const json& file_patch,
                             std::map<std::string, std::size_t>& index) {
  const std::string at = source + ".rows[" + std::to_string(i) + "]";
  only_keys(r, {"label", "experiment", "patch", "gains", "paper"}, at);
  ReproductionRowSpec row;
  row.label = string_at(r, "label", at, "", true);
  if (row.label.empty() || !index.emplace(row.label, i).second) {
    throw InputError(at + ".label: '" + excerpt(row.label) + "' is empty or used twice");
  }
  row.experiment = dir / string_at(r, "experiment", at, "", true);
  try {
    row.experiment_document = read_json_file(row.experiment);
  } catch (const InputError& e) {
    throw InputError(at + ".experiment: " + e.what());
  }
  if (!file_patch.empty()) row.patches.push_back(file_patch);
  load_row_patches(r, at, row);
  if (r.contains("gains")) {
    row.gains = dir / string_at(r, "gains", at, "");
    if (!fs::is_regular_file(*row.gains)) {
      throw InputError(at + ".gains: " + row.gains->string() +
                       ": no such file (made by syntune tune " +
                       tuning_file_for(*row.gains).string() + ")");
    }
  }
  if (r.contains("paper")) row.paper = load_row_paper(r["paper"], at);
  return row;
}

// The file's "metrics": known metric names, rmse_e when absent.
std::vector<std::string> load_metrics(const json& doc, const std::string& source) {
  std::vector<std::string> metrics = strings_at(doc, "metrics", source);
  if (metrics.empty()) metrics = {"rmse_e"};
  for (const std::string& m : metrics) {
    if (!known_metric(m))
      throw InputError(source + ".metrics: unknown metric '" + excerpt(m) + "'");
  }
  return metrics;
}

// One entry of "plots"; a plot that names no rows shows all `row_count` of them.
ReproductionPlotSpec load_plot(const json& p, const std::string& at, const RowLabels& labels,
                               std::size_t row_count) {
  only_keys(p, {"kind", "rows", "window", "title"}, at);
  ReproductionPlotSpec plot;
  plot.kind = string_at(p, "kind", at, "", true);
  if (plot.kind != "tracking" && plot.kind != "control" && plot.kind != "mu") {
    throw InputError(at + ".kind: tracking, control or mu");
  }
  plot.rows = labels.list(p, "rows", at);
  if (plot.rows.empty()) {
    for (std::size_t k = 0; k < row_count; ++k) plot.rows.push_back(k);
  }
  if (p.contains("window")) {
    const json& w = p["window"];
    if (!w.is_array() || w.size() != 2 || !w[0].is_number() || !w[1].is_number() ||
        !(w[0].get<double>() >= 0) || !(w[0].get<double>() < w[1].get<double>())) {
      throw InputError(at + ".window: [t0, t1] with 0 <= t0 < t1");
    }
    plot.window = std::make_pair(w[0].get<double>(), w[1].get<double>());
  }
  plot.title = string_at(p, "title", at, plot.kind);
  return plot;
}

// The rows a check compares, by its kind (row/than, row/among, rows/than, among or rows).
void load_check_rows(const json& c, const std::string& at, const RowLabels& labels,
                     ReproductionCheckSpec& check) {
  if (check.kind == "lower") {
    check.rows = {labels.index_of(c.value("row", json()), at + ".row")};
    check.than = {labels.index_of(c.value("than", json()), at + ".than")};
  } else if (check.kind == "lowest") {
    check.rows = {labels.index_of(c.value("row", json()), at + ".row")};
    check.than = labels.list(c, "among", at);
    if (check.than.empty()) throw InputError(at + ".among: required, row labels");
  } else if (check.kind == "growth_lower") {
    check.rows = labels.list(c, "rows", at);
    check.than = labels.list(c, "than", at);
    if (check.rows.size() != 2 || check.than.size() != 2) {
      throw InputError(at + ": rows and than: [first, last] each");
    }
  } else if (check.kind == "spread") {
    check.rows = labels.list(c, "among", at);
    if (check.rows.size() < 2) throw InputError(at + ".among: two or more row labels");
  } else if (check.kind == "converges") {
    check.rows = labels.list(c, "rows", at);
    if (check.rows.empty()) throw InputError(at + ".rows: required, row labels");
  } else {
    throw InputError(at + ".kind: lower, lowest, growth_lower, spread or converges");
  }
}

// One entry of "checks": its claim, kind, metric, gains, ratio and rows.
ReproductionCheckSpec load_check(const json& c, const std::string& at, const RowLabels& labels) {
  only_keys(c, {"claim", "kind", "metric", "row", "than", "rows", "among", "ratio", "gains"}, at);
  ReproductionCheckSpec check;
  check.claim = string_at(c, "claim", at, "", true);
  const auto& claims = claim_texts();
  if (std::none_of(claims.begin(), claims.end(),
                   [&](const ClaimText& t) { return t.id == check.claim; })) {
    throw InputError(at + ".claim: one of smoother, robust, it2_better, mu_matters, finite_time");
  }
  check.kind = string_at(c, "kind", at, "", true);
  check.metric = string_at(c, "metric", at, "rmse_e");
  if (!known_metric(check.metric)) {
    throw InputError(at + ".metric: unknown metric '" + excerpt(check.metric) + "'");
  }
  check.gains = string_at(c, "gains", at, "both");
  if (check.gains != "paper" && check.gains != "tuned" && check.gains != "both") {
    throw InputError(at + ".gains: paper, tuned or both");
  }
  if (c.contains("ratio")) {
    if (!c["ratio"].is_number() || !(c["ratio"].get<double>() > 1.0)) {
      throw InputError(at + ".ratio: a number > 1");
    }
    check.ratio = c["ratio"].get<double>();
  }
  load_check_rows(c, at, labels, check);
  return check;
}

// The entries of the array doc[key] ("plots" or "checks"), each through `load_entry`.
template <typename Entry, typename LoadEntry>
std::vector<Entry> load_entries(const json& doc, const std::string& key, const std::string& source,
                                LoadEntry load_entry) {
  std::vector<Entry> out;
  if (!doc.contains(key)) return out;
  if (!doc[key].is_array()) throw InputError(source + "." + key + ": an array");
  for (std::size_t i = 0; i < doc[key].size(); ++i) {
    out.push_back(load_entry(doc[key][i], source + "." + key + "[" + std::to_string(i) + "]"));
  }
  return out;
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
  only_keys(doc,
            {"syntune_reproduce", "name", "title", "paper", "description", "choices", "patch",
             "rows", "metrics", "plots", "checks", "smoke"},
            source);
  if (!doc.contains("syntune_reproduce") || doc["syntune_reproduce"] != kReproduceFormat) {
    throw InputError(source + ": syntune_reproduce: must be 1 (the format version)");
  }
  ReproductionSpec spec = load_header(doc, source);
  json file_patch = doc.value("patch", json::object());
  if (!file_patch.is_object()) throw InputError(source + ".patch: must be an object");

  if (!doc.contains("rows") || !doc["rows"].is_array() || doc["rows"].empty()) {
    throw InputError(source + ".rows: required, a non-empty array");
  }
  std::map<std::string, std::size_t> index;
  for (std::size_t i = 0; i < doc["rows"].size(); ++i) {
    spec.rows.push_back(load_row(doc["rows"][i], i, source, dir, file_patch, index));
  }
  const RowLabels labels(index);
  spec.metrics = load_metrics(doc, source);
  spec.plots = load_entries<ReproductionPlotSpec>(
      doc, "plots", source, [&](const json& p, const std::string& at) {
        return load_plot(p, at, labels, spec.rows.size());
      });
  spec.checks = load_entries<ReproductionCheckSpec>(
      doc, "checks", source,
      [&](const json& c, const std::string& at) { return load_check(c, at, labels); });
  if (doc.contains("smoke")) {
    only_keys(doc["smoke"], {"horizon"}, source + ".smoke");
    const json h = doc["smoke"].value("horizon", json(1.0));
    if (!h.is_number() || !(h.get<double>() > 0)) throw InputError(source + ".smoke.horizon: > 0");
    spec.smoke_horizon = h.get<double>();
  }
  return spec;
}

ReproductionSpec load_reproduction_file(const fs::path& path) {
  const json doc = read_json_file(path);
  return load_reproduction(doc, path.filename().string(), path.parent_path());
}

}  // namespace syntune::tuner
