// Golden tests: the figures README.md shows, pinned so that README and the code cannot
// drift apart.
//
// Each tests/golden/*.json holds one figure: what it is, the README section and the
// command that produce it, the text README shows (quoted verbatim), the value as README
// prints it, and a tolerance with a note on why (usually half a unit of the last printed
// digit). The test checks that README.md still contains the quoted text and that the text
// shows the value, then runs the figure's command through the CLI (SYNTUNE_BINARY) once
// per group of figures and reads each figure from the machine-readable output the command
// writes (metrics.json, summary.json, gains.json: a JSON pointer; summary.csv: a row
// picked by its key columns), never from the printed table.
//
// Golden file keys: description, source {readme_section, command}, readme_text, value,
// tolerance {absolute | relative}, tolerance_note, check {group, run [args; {out} is the
// output folder, {source} the source tree], output {file, json_pointer | csv_row +
// csv_column}}.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kSource = SYNTUNE_SOURCE_DIR;

struct Golden {
  std::string name;  ///< the file's stem
  json doc;
};

std::vector<Golden> golden_files() {
  std::vector<Golden> out;
  const fs::path dir = kSource / "tests" / "golden";
  if (!fs::is_directory(dir)) return out;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    out.push_back({entry.path().stem().string(), json::parse(in)});
  }
  std::sort(out.begin(), out.end(),
            [](const Golden& a, const Golden& b) { return a.name < b.name; });
  return out;
}

// The groups of figures that one run of one command produces, in name order.
std::vector<std::string> golden_groups() {
  std::set<std::string> groups;
  for (const Golden& g : golden_files()) {
    groups.insert(g.doc.at("check").at("group").get<std::string>());
  }
  return {groups.begin(), groups.end()};
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size())) {
    s.replace(at, from.size(), to);
  }
  return s;
}

// The command line of a check: every argument single-quoted, {out} and {source} filled in.
std::string command_args(const json& run, const fs::path& out) {
  std::string args;
  for (const json& a : run) {
    std::string arg = replace_all(a.get<std::string>(), "{out}", out.string());
    arg = replace_all(arg, "{source}", kSource.string());
    args += (args.empty() ? "'" : " '") + arg + "'";
  }
  return args;
}

// The fields of one CSV line (RFC 4180 quotes).
std::vector<std::string> csv_fields(const std::string& line) {
  std::vector<std::string> fields(1);
  bool quoted = false;
  for (std::size_t i = 0; i < line.size(); ++i) {
    const char c = line[i];
    if (quoted) {
      if (c == '"' && i + 1 < line.size() && line[i + 1] == '"') {
        fields.back() += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        fields.back() += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields.emplace_back();
    } else if (c != '\r') {
      fields.back() += c;
    }
  }
  return fields;
}

// The cell `column` of the one row of a CSV file whose cells match `row`.
std::optional<std::string> csv_cell(const fs::path& file, const json& row,
                                    const std::string& column, std::string& error) {
  std::istringstream in(syntune::testing::read_text(file));
  std::string line;
  if (!std::getline(in, line)) {
    error = file.string() + ": empty";
    return std::nullopt;
  }
  const std::vector<std::string> header = csv_fields(line);
  const auto index = [&](const std::string& name) -> std::size_t {
    return static_cast<std::size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  std::optional<std::string> found;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = csv_fields(line);
    bool match = true;
    for (const auto& [key, value] : row.items()) {
      const std::size_t k = index(key);
      match = match && k < cells.size() && cells[k] == value.get<std::string>();
    }
    if (!match) continue;
    if (found) {
      error = file.string() + ": more than one row matches " + row.dump();
      return std::nullopt;
    }
    const std::size_t k = index(column);
    if (k >= cells.size()) {
      error = file.string() + ": no column " + column;
      return std::nullopt;
    }
    found = cells[k];
  }
  if (!found) error = file.string() + ": no row matches " + row.dump();
  return found;
}

// The figure a check names, read from the command's output folder.
std::optional<double> read_figure(const json& output, const fs::path& out, std::string& error) {
  const fs::path file = out / output.at("file").get<std::string>();
  if (!fs::is_regular_file(file)) {
    error = file.string() + " was not written";
    return std::nullopt;
  }
  if (output.contains("json_pointer")) {
    std::ifstream in(file);
    const json doc = json::parse(in);
    const json::json_pointer pointer(output["json_pointer"].get<std::string>());
    if (!doc.contains(pointer) || !doc.at(pointer).is_number()) {
      error = file.string() + ": no number at " + pointer.to_string();
      return std::nullopt;
    }
    return doc.at(pointer).get<double>();
  }
  const std::optional<std::string> cell =
      csv_cell(file, output.at("csv_row"), output.at("csv_column").get<std::string>(), error);
  if (!cell) return std::nullopt;
  return std::strtod(cell->c_str(), nullptr);
}

// The largest difference a figure's tolerance allows from its README value.
double allowed(const json& doc) {
  const double value = doc.at("value").get<double>();
  const json& t = doc.at("tolerance");
  if (t.contains("absolute")) return t["absolute"].get<double>();
  return t.at("relative").get<double>() * std::abs(value);
}

// Whether `text` shows `value`: one of its numbers, as printed, equals it.
bool shows_value(const std::string& text, double value) {
  static const std::regex number(R"([-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?)");
  for (std::sregex_iterator it(text.begin(), text.end(), number), end; it != end; ++it) {
    if (std::strtod(it->str().c_str(), nullptr) == value) return true;
  }
  return false;
}

}  // namespace

TEST(Golden, EveryFileNamesItsFigureSourceTextValueAndTolerance) {
  const std::vector<Golden> files = golden_files();
  ASSERT_FALSE(files.empty()) << "no tests/golden/*.json";
  for (const Golden& g : files) {
    SCOPED_TRACE(g.name);
    const json& d = g.doc;
    EXPECT_FALSE(d.value("description", "").empty());
    ASSERT_TRUE(d.contains("source"));
    EXPECT_FALSE(d["source"].value("readme_section", "").empty());
    EXPECT_EQ(d["source"].value("command", "").rfind("syntune ", 0), 0u);
    EXPECT_FALSE(d.value("readme_text", "").empty());
    ASSERT_TRUE(d.contains("value") && d["value"].is_number());
    ASSERT_TRUE(d.contains("tolerance") && d["tolerance"].is_object());
    EXPECT_EQ(d["tolerance"].size(), 1u) << "one of absolute or relative";
    EXPECT_GE(allowed(d), 0.0);
    EXPECT_FALSE(d.value("tolerance_note", "").empty());
    ASSERT_TRUE(d.contains("check"));
    EXPECT_TRUE(d["check"].contains("group") && d["check"].contains("run"));
    const json& output = d["check"].at("output");
    EXPECT_TRUE(output.contains("json_pointer") ||
                (output.contains("csv_row") && output.contains("csv_column")));
    EXPECT_TRUE(shows_value(d.value("readme_text", ""), d["value"].get<double>()))
        << "readme_text does not show the value " << d["value"];
  }
  // the figures the golden tests exist for: the tour, tune --default and the comparison
  const std::vector<std::string> groups = golden_groups();
  for (const char* group : {"simulate_default", "tune_default", "compare_arm"}) {
    EXPECT_NE(std::find(groups.begin(), groups.end(), group), groups.end()) << group;
  }
}

TEST(Golden, ReadmeShowsEveryFigureVerbatim) {
  const std::string readme = syntune::testing::read_text(kSource / "README.md");
  ASSERT_FALSE(readme.empty());
  for (const Golden& g : golden_files()) {
    const std::string text = g.doc.at("readme_text").get<std::string>();
    EXPECT_NE(readme.find(text), std::string::npos)
        << g.name << ": README.md (" << g.doc["source"]["readme_section"].get<std::string>()
        << ") no longer shows:\n"
        << text;
  }
}

class GoldenRun : public ::testing::TestWithParam<std::string> {};

// One run of the group's command; every figure of the group read from what it wrote.
TEST_P(GoldenRun, TheCodeProducesTheFiguresReadmeShows) {
  std::vector<Golden> figures;
  for (Golden& g : golden_files()) {
    if (g.doc.at("check").at("group") == GetParam()) figures.push_back(std::move(g));
  }
  ASSERT_FALSE(figures.empty());
  const json run = figures.front().doc["check"].at("run");
  for (const Golden& g : figures) EXPECT_EQ(g.doc["check"]["run"], run) << g.name;
  const fs::path out = syntune::testing::fresh_dir("golden", GetParam()) / "out";
  const syntune::testing::Outcome r = syntune::testing::run_cli(command_args(run, out));
  ASSERT_EQ(r.status, 0) << r.output;
  for (const Golden& g : figures) {
    std::string error;
    const std::optional<double> got = read_figure(g.doc["check"].at("output"), out, error);
    ASSERT_TRUE(got.has_value()) << g.name << ": " << error;
    const double readme = g.doc["value"].get<double>();
    EXPECT_LE(std::abs(*got - readme), allowed(g.doc))
        << g.name << ": README shows " << readme << ", the code gives " << std::setprecision(10)
        << *got << " (" << g.doc["source"]["command"].get<std::string>() << "; tolerance "
        << g.doc["tolerance"].dump() << ")";
  }
  fs::remove_all(out.parent_path());
}

INSTANTIATE_TEST_SUITE_P(Readme, GoldenRun, ::testing::ValuesIn(golden_groups()),
                         [](const ::testing::TestParamInfo<std::string>& param) {
                           return param.param;
                         });
