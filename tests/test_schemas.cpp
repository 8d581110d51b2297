// The JSON Schemas of experiments/schema/ against the loaders. An independent validator
// (python3-jsonschema, through tests/validate_schemas.py) checks every shipped file, the
// resolved form of every shipped experiment and a gains file that `syntune tune` wrote;
// bad files must be refused by both the schema and `syntune validate`, which must report
// every independent problem of a file, with the file, the JSON path and the range.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kSource = SYNTUNE_SOURCE_DIR;

using syntune::testing::Outcome;
using syntune::testing::run_cli;

Outcome run(const std::string& command) {
  static int count = 0;
  const fs::path log =
      fs::temp_directory_path() / ("syntune_test_schemas_" + std::to_string(::getpid()) + "_" +
                                   std::to_string(count++) + ".log");
  Outcome r = syntune::testing::run_command(command, log);
  fs::remove(log);
  return r;
}

std::string quoted(const fs::path& p) {
  return "'" + p.string() + "'";
}

/// A python3 with jsonschema 4 (draft 2020-12): Debian's first (.ci/install-deps installs
/// python3-jsonschema there), then the one on PATH. Empty when there is none.
const std::string& python() {
  static const std::string found = [] {
    for (const char* candidate : {"/usr/bin/python3", "python3"}) {
      if (run(std::string(candidate) + " -c 'from jsonschema import Draft202012Validator'")
              .status == 0)
        return candidate;
    }
    return "";
  }();
  return found;
}

#define SKIP_WITHOUT_JSONSCHEMA()                                                           \
  if (python().empty())                                                                     \
  GTEST_SKIP() << "python3 with jsonschema not found: install Debian's python3-jsonschema " \
                  "(bash .ci/install-deps)"

/// tests/validate_schemas.py on `files`: status 0 all valid, 1 some invalid.
Outcome schema_check(const std::vector<fs::path>& files) {
  std::string command = python() + " " + quoted(kSource / "tests" / "validate_schemas.py") + " " +
                        quoted(kSource / "experiments" / "schema");
  for (const fs::path& f : files) command += " " + quoted(f);
  return run(command);
}

/// The lines of `output` about `file` ("FILE: ..."), without the "FILE: ".
std::vector<std::string> lines_about(const std::string& output, const fs::path& file) {
  const std::string lead = file.string() + ": ";
  std::vector<std::string> out;
  std::istringstream in(output);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind(lead, 0) == 0) out.push_back(line.substr(lead.size()));
  }
  return out;
}

bool any_line_has(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.find(text) != std::string::npos; });
}

bool any_line_starts(const std::vector<std::string>& lines, const std::string& text) {
  return std::any_of(lines.begin(), lines.end(),
                     [&](const std::string& l) { return l.rfind(text, 0) == 0; });
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

/// Every shipped JSON file under experiments/ but the schemas themselves.
std::vector<fs::path> shipped_files() {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(kSource / "experiments")) {
    if (!entry.is_regular_file() || entry.path().extension() != ".json") continue;
    if (entry.path().parent_path().filename() == "schema") continue;
    files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

json read(const fs::path& p) {
  std::ifstream in(p);
  return json::parse(in);
}

void write(const fs::path& p, const json& doc) {
  std::ofstream(p) << doc.dump(2) << "\n";
}

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("test_schemas", name);
}

/// `doc` written to `file` and validated: refused (exit 2), with each of `expected` on a line
/// about the file. Returns those lines.
std::vector<std::string> expect_problems(const fs::path& file, const json& doc,
                                         const std::vector<std::string>& expected) {
  write(file, doc);
  const Outcome r = run_cli("validate " + quoted(file));
  EXPECT_EQ(r.status, 2) << r.output;
  const std::vector<std::string> lines = lines_about(r.output, file);
  for (const std::string& key : expected)
    EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
  return lines;
}

json shipped(const std::string& relative) {
  return read(kSource / "experiments" / relative);
}

/// A gains file as `syntune tune` writes it (the keys validate_gains and the schema know),
/// for the arm under FINTSC with the gains of fintsc.json.
json arm_gains() {
  const json ex = shipped("robot2dof/fintsc.json");
  return {{"syntune_gains", 1},
          {"syntune_version", "0.1.0"},
          {"plant_type", "robot2dof"},
          {"controller_type", "fintsc"},
          {"channels", 2},
          {"controller", ex["controller"]},
          {"base_experiment", {{"source", "fintsc.json"}, {"document", ex}}}};
}

/// A comparison of two variants of tune.json (in the same folder), one inline.
json comparison() {
  json inline_tuning = shipped("robot2dof/tune_fintsc.json");
  inline_tuning["experiment"] = shipped("robot2dof/fintsc.json");
  inline_tuning["optimiser"] = {{"pipeline", "single"}, {"algorithm", "LN_BOBYQA"}};
  return {{"syntune_compare", 1},
          {"name", "portfolio-vs-bobyqa"},
          {"description", "the default portfolio against BOBYQA alone"},
          {"variants",
           {{{"name", "portfolio"}, {"tuning", "tune.json"}},
            {{"name", "bobyqa"}, {"tuning", inline_tuning}}}},
          {"holdout",
           {{{"name", "zeta5"}, {"disturbance", {{"type", "switched_sine"}, {"zeta", 5.0}}}}}},
          {"budget", 100},
          {"seeds", 3},
          {"threads", 0}};
}

/// A folder with the files the bad cases edit: fintsc.json, tune.json (its tuning job).
fs::path folder_with_bases(const std::string& name) {
  const fs::path dir = fresh_dir(name);
  write(dir / "fintsc.json", shipped("robot2dof/fintsc.json"));
  write(dir / "tune.json", shipped("robot2dof/tune_fintsc.json"));
  return dir;
}

struct BadFile {
  const char* name;  ///< file name, also what the case is
  std::function<json()> make;
  const char* key;  ///< both the schema's and syntune validate's report must name it
};

std::vector<BadFile> bad_files() {
  const auto experiment = [](std::function<void(json&)> edit) {
    return [edit] {
      json d = shipped("robot2dof/fintsc.json");
      edit(d);
      return d;
    };
  };
  const auto tuning = [](std::function<void(json&)> edit) {
    return [edit] {
      json d = shipped("robot2dof/tune_fintsc.json");  // "experiment": "fintsc.json"
      edit(d);
      return d;
    };
  };
  const auto gains = [](std::function<void(json&)> edit) {
    return [edit] {
      json d = arm_gains();
      edit(d);
      return d;
    };
  };
  return {
      {"unknown_key.json", experiment([](json& d) { d["controller"]["alpah1"] = 1.1; }), "alpah1"},
      {"wrong_type.json", experiment([](json& d) { d["controller"]["c1"] = "eleven"; }), "c1"},
      {"out_of_range.json", experiment([](json& d) { d["controller"]["alpha1"] = 2.5; }), "alpha1"},
      {"wrong_version.json", experiment([](json& d) { d["syntune_experiment"] = 2; }),
       "syntune_experiment"},
      {"unknown_choice.json",
       experiment([](json& d) { d["scenario"]["integrator"]["type"] = "euler"; }),
       "integrator.type"},
      {"plant_parameter.json", experiment([](json& d) { d["plant"]["parameters"]["m1"] = -1.0; }),
       "m1"},
      {"fuzzy_sigma.json",
       [] {
         json d = shipped("robot2dof/afintsc.json");
         d["controller"]["mu"]["inputs"]["e"]["sets"][1]["sigma"] = {0.0, 0.25};
         return d;
       },
       "sigma"},
      {"tuning_log_bound.json", tuning([](json& d) { d["parameters"][4]["min"] = 0; }),
       "parameters[4]"},
      {"tuning_missing_bound.json", tuning([](json& d) { d["parameters"][0].erase("max"); }),
       "parameters[0]"},
      {"tuning_scenario_key.json", tuning([](json& d) { d["scenarios"][0]["zeta"] = 5; }), "zeta"},
      {"tuning_budget.json", tuning([](json& d) { d["optimiser"]["budget"] = 0; }), "budget"},
      {"tuning_algorithm.json", tuning([](json& d) { d["optimiser"]["algorithm"] = "GN_FOO"; }),
       "algorithm"},
      {"tuning_no_experiment.json", tuning([](json& d) { d.erase("experiment"); }), "experiment"},
      {"gains_version.json", gains([](json& d) { d["syntune_gains"] = 2; }), "syntune_gains"},
      {"gains_no_controller.json", gains([](json& d) { d.erase("controller"); }), "controller"},
      {"gains_type_differs.json", gains([](json& d) { d["controller_type"] = "ntsmc"; }),
       "controller.type"},
      {"compare_no_variants.json",
       [] {
         json d = comparison();
         d.erase("variants");
         return d;
       },
       "variants"},
      {"compare_budget.json",
       [] {
         json d = comparison();
         d["budget"] = 0;
         return d;
       },
       "budget"},
  };
}

}  // namespace

TEST(Schemas, EveryShippedFileMatchesItsSchema) {
  SKIP_WITHOUT_JSONSCHEMA();
  const std::vector<fs::path> files = shipped_files();
  std::size_t tuning_files = 0;
  for (const fs::path& f : files) tuning_files += f.filename().string().rfind("tune_", 0) == 0;
  ASSERT_GE(files.size(), 14u);
  ASSERT_GE(tuning_files, 1u);
  for (const char* folder : {"robot2dof", "hydraulic", "user_plants"}) {
    EXPECT_TRUE(std::any_of(files.begin(), files.end(), [&](const fs::path& f) {
      return f.parent_path().filename() == folder;
    })) << folder;
  }
  const Outcome r = schema_check(files);  // also checks the schemas against the meta-schema
  EXPECT_EQ(r.status, 0) << r.output;
  for (const fs::path& f : files) {
    const json doc = read(f);
    const char* expected = doc.contains("syntune_tuning")      ? "valid tuning file"
                           : doc.contains("syntune_compare")   ? "valid comparison file"
                           : doc.contains("syntune_reproduce") ? "valid reproduction file"
                           : doc.contains("syntune_gains")     ? "valid gains file"
                                                               : "valid experiment file";
    EXPECT_TRUE(any_line_starts(lines_about(r.output, f), expected)) << f << "\n" << r.output;
  }
}

TEST(Schemas, ResolvedExperimentsMatchTheSchema) {
  // `syntune resolve` writes every key the loader reads: the schema must know them all
  SKIP_WITHOUT_JSONSCHEMA();
  const fs::path dir = fresh_dir("resolved");
  std::vector<fs::path> resolved;
  for (const fs::path& f : shipped_files()) {
    if (!read(f).contains("syntune_experiment")) continue;  // tuning, comparison files
    const fs::path out = dir / f.filename();
    const Outcome r = run_cli("resolve " + quoted(f));
    ASSERT_EQ(r.status, 0) << f << ": " << r.output;
    std::ofstream(out) << r.output;  // stderr is empty when it succeeds
    resolved.push_back(out);
  }
  const Outcome r = schema_check(resolved);
  EXPECT_EQ(r.status, 0) << r.output;
  fs::remove_all(dir);
}

TEST(Schemas, EveryShippedFilePassesSyntuneValidate) {
  for (const fs::path& f : shipped_files()) {
    const Outcome r = run_cli("validate " + quoted(f));
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_TRUE(any_line_starts(lines_about(r.output, f), "valid ")) << r.output;
  }
}

TEST(Schemas, WrittenGainsAndAComparisonMatchTheirSchemas) {
  SKIP_WITHOUT_JSONSCHEMA();
  const fs::path dir = folder_with_bases("written");
  // a gains file as `syntune tune` writes it: a short job on the arm
  json job = read(dir / "tune.json");
  job["experiment_patch"]["scenario"] = {{"horizon", 0.5}};
  job["holdout"] = {{{"name", "zeta5"},
                     {"disturbance", {{"type", "switched_sine"}, {"zeta", 5.0}, {"t_on", 0.1}}}}};
  write(dir / "short_tune.json", job);
  const Outcome tune = run_cli("tune " + quoted(dir / "short_tune.json") + " -o " +
                               quoted(dir / "out") + " --budget 12 --threads 1 --no-plot");
  ASSERT_EQ(tune.status, 0) << tune.output;
  write(dir / "arm_gains.json", arm_gains());
  write(dir / "compare.json", comparison());
  const std::vector<fs::path> files = {
      dir / "out" / "gains.json", dir / "out" / "tuned_experiment.json",
      dir / "out" / "base_experiment.json", dir / "arm_gains.json", dir / "compare.json"};
  const Outcome r = schema_check(files);
  EXPECT_EQ(r.status, 0) << r.output;
  for (const fs::path& f : files) {
    const Outcome v = run_cli("validate " + quoted(f));
    EXPECT_EQ(v.status, 0) << v.output;
  }
  EXPECT_TRUE(
      any_line_starts(lines_about(r.output, dir / "out" / "gains.json"), "valid gains file"));
  EXPECT_TRUE(
      any_line_starts(lines_about(r.output, dir / "compare.json"), "valid comparison file"));
  fs::remove_all(dir);
}

TEST(Schemas, BadFilesAreRefusedByTheSchemaAndByTheLoader) {
  SKIP_WITHOUT_JSONSCHEMA();
  const fs::path dir = folder_with_bases("bad");
  const std::vector<BadFile> cases = bad_files();
  ASSERT_GE(cases.size(), 8u);
  std::vector<fs::path> files;
  for (const BadFile& c : cases) {
    files.push_back(dir / c.name);
    write(files.back(), c.make());
  }
  const Outcome schema = schema_check(files);
  EXPECT_EQ(schema.status, 1) << schema.output;
  for (std::size_t i = 0; i < cases.size(); ++i) {
    const std::vector<std::string> lines = lines_about(schema.output, files[i]);
    EXPECT_FALSE(any_line_starts(lines, "valid ")) << cases[i].name << ": the schema accepts it";
    EXPECT_TRUE(any_line_has(lines, cases[i].key))
        << cases[i].name << ": the schema's report does not name " << cases[i].key << "\n"
        << joined(lines);

    const Outcome loader = run_cli("validate " + quoted(files[i]));
    EXPECT_EQ(loader.status, 2) << cases[i].name << ": " << loader.output;
    EXPECT_TRUE(any_line_has(lines_about(loader.output, files[i]), cases[i].key))
        << cases[i].name << ": syntune validate does not name " << cases[i].key << "\n"
        << loader.output;
  }
  fs::remove_all(dir);
}

TEST(ValidateCommand, NamesTheFileThePathAndTheAllowedRange) {
  const fs::path dir = folder_with_bases("format");
  json d = read(dir / "fintsc.json");
  d["controller"]["alpha1"] = 2.5;
  write(dir / "x.json", d);
  const Outcome r = run_cli("validate " + quoted(dir / "x.json"));
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(any_line_has(lines_about(r.output, dir / "x.json"),
                           "controller.alpha1: 2.5 is outside the allowed range (1, 2)"))
      << r.output;
  EXPECT_TRUE(
      any_line_starts(lines_about(r.output, dir / "x.json"), "invalid experiment file (1 problem)"))
      << r.output;
  // unreadable and malformed files are bad input too
  std::ofstream(dir / "broken.json") << "{\"plant\": ";
  EXPECT_EQ(run_cli("validate " + quoted(dir / "broken.json")).status, 2);
  EXPECT_EQ(run_cli("validate " + quoted(dir / "missing.json")).status, 2);
  fs::remove_all(dir);
}

TEST(ValidateCommand, ComparisonsAndReproductionsAreCheckedByTheirLoaders) {
  const fs::path dir = folder_with_bases("loaders");
  {  // a comparison: a held-out scenario, an unknown key and a bad untuned entry, all found
    // by the comparison loader (no copy of its keys), each at its path in the file
    json d = comparison();
    d["holdout"][0]["zeta"] = 1;  // not a scenario key
    d["colour"] = "red";
    d["untuned"] = {"nobody"};
    write(dir / "c.json", d);
    const Outcome r = run_cli("validate " + quoted(dir / "c.json"));
    EXPECT_EQ(r.status, 2) << r.output;
    const auto lines = lines_about(r.output, dir / "c.json");
    for (const char* key :
         {"holdout[0].zeta: unknown key", "colour: unknown key",
          "untuned[0]: \"nobody\" is not the name of a variant", "(3 problems)"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
  }
  {  // a reproduction file: every independent problem, not only the first
    const fs::path paper = kSource / "experiments" / "paper";
    json d = read(paper / "arm_table3.json");
    for (json& row : d["rows"]) {  // the files the rows name, from the copy's folder
      for (const char* key : {"experiment", "gains"}) {
        if (row.contains(key)) row[key] = (paper / row[key].get<std::string>()).string();
      }
    }
    d["metrics"] = {"rmse_e", "rmse_x"};
    d["title"] = 3;
    d["smoke"] = {{"horizon", -1}};
    const fs::path f = dir / "table.json";
    write(f, d);
    const Outcome r = run_cli("validate " + quoted(f));
    EXPECT_EQ(r.status, 2) << r.output;
    const auto lines = lines_about(r.output, f);
    for (const char* key : {"metrics[1]: 'rmse_x' is not a metric", "title: expected a string",
                            "smoke.horizon: -1", "(3 problems)"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
  }
  fs::remove_all(dir);
}

TEST(ValidateCommand, ReportsEveryIndependentProblem) {
  const fs::path dir = folder_with_bases("every");
  {  // an experiment: problems in three sections and an unknown top-level key
    json d = read(dir / "fintsc.json");
    d["controller"]["alpha1"] = 2.5;
    d["scenario"]["Ts"] = -1.0;
    d["outputs"]["trace_every"] = 0;
    d["scenaro"] = json::object();
    write(dir / "e.json", d);
    const Outcome r = run_cli("validate " + quoted(dir / "e.json"));
    EXPECT_EQ(r.status, 2);
    const auto lines = lines_about(r.output, dir / "e.json");
    for (const char* key : {"controller.alpha1: 2.5", "scenario.Ts: -1", "outputs.trace_every: 0",
                            "scenaro: unknown key", "(4 problems)"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
  }
  {  // list entries: each reported at its index in the file
    json d = shipped("robot2dof/afintsc.json");
    d["scenario"]["reference"] = {
        {"sines",
         {{{"amplitude", 1.0}, {"frequency", -1.0}}, {{"amplitude", 1.0}}, {{"frequency", -2.0}}}}};
    d["controller"]["mu"]["inputs"]["de"]["sets"][2]["shape"] = "blob";
    write(dir / "lists.json", d);
    const Outcome r = run_cli("validate " + quoted(dir / "lists.json"));
    EXPECT_EQ(r.status, 2);
    const auto lines = lines_about(r.output, dir / "lists.json");
    for (const char* key :
         {"scenario.reference.sines[0].frequency: -1", "scenario.reference.sines[2].frequency: -2",
          "controller.mu.inputs.de.sets[2].shape: 'blob'", "(3 problems)"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
  }
  {  // an expression plant whose b does not parse: the parameters its text names are not
    // called unused (they were: "plant.parameters.k: no expression reads it"), one that no
    // expression names still is
    json d = shipped("user_plants/maglev_fintsc.json");
    d["plant"]["channels"][0]["b"] = "-k / (m*x^2";
    d["plant"]["parameters"]["unused"] = 1.0;
    const auto lines =
        expect_problems(dir / "expr.json", d,
                        {"plant.channels[0].b: \"-k / (m*x^2\": Missing parenthesis",
                         "plant.parameters.unused: no expression reads it", "(2 problems)"});
    EXPECT_FALSE(any_line_has(lines, "plant.parameters.k"));
    EXPECT_FALSE(any_line_has(lines, "plant.parameters.m"));
  }
  {  // a tuning file: bad parameter entries, a scenario patch, the optimiser, the cost
    json d = read(dir / "tune.json");
    d["parameters"][1]["min"] = 200;  // above max: only the loader can tell
    d["parameters"][0].erase("max");
    d["parameters"][3]["path"] = "controller.nope";
    d["scenarios"] = {{{"name", "a"}, {"horizon", -1}}, {{"name", "b"}, {"zeta", 1}}};
    d["optimiser"]["budget"] = 0;
    d["cost"]["aggregate"] = "median";
    write(dir / "t.json", d);
    const Outcome r = run_cli("validate " + quoted(dir / "t.json"));
    EXPECT_EQ(r.status, 2);
    const auto lines = lines_about(r.output, dir / "t.json");
    for (const char* key :
         {"parameters[0]: give min and max", "parameters[1].min: 200 must be below max",
          "parameters[3].path: 'controller.nope'", "scenarios[0].horizon: -1",
          "scenarios[1].zeta: unknown key", "optimiser.budget: 0", "cost.aggregate: 'median'",
          "(7 problems)"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
  }
  {  // the base experiment's problems, in its own file and in the tuning file's patch
    json base = read(dir / "fintsc.json");
    base["controller"]["nu_over_rho"] = 3.0;
    write(dir / "bad_base.json", base);
    json d = read(dir / "tune.json");
    d["experiment"] = "bad_base.json";
    d["experiment_patch"]["plant"]["limits"]["input_min"] = 60;  // above input_max = 50
    d["optimiser"]["threads"] = -1;
    write(dir / "t2.json", d);
    const Outcome r = run_cli("validate " + quoted(dir / "t2.json"));
    EXPECT_EQ(r.status, 2);
    const auto lines = lines_about(r.output, dir / "t2.json");
    for (const char* key : {"experiment: bad_base.json: controller.nu_over_rho: 3",
                            "experiment_patch.plant.limits.input_min", "optimiser.threads: -1"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
  }
  {  // a base experiment it cannot read (missing, not a path, not given): the rest of the
    // file is still read, over the default experiment (it stopped at the base)
    for (const json& base : {json("no_such_base.json"), json(5), json()}) {
      json d = read(dir / "tune.json");
      if (base.is_null())
        d.erase("experiment");
      else
        d["experiment"] = base;
      d["optimiser"]["threads"] = -1;
      d["surplus"] = 1;
      SCOPED_TRACE(base.dump());
      expect_problems(
          dir / "t3.json", d,
          {"experiment", "optimiser.threads: -1", "surplus: unknown key", "(3 problems)"});
    }
    // and nothing judged against the stand-in that is the base's to judge: the maglev file's
    // draws of its magnet constant k, its requirements (the arm has no k, and its reference
    // is no step)
    json maglev = shipped("user_plants/tune_maglev.json");
    maglev["experiment"] = "no_such_base.json";
    expect_problems(dir / "m.json", maglev, {"(1 problem)"});
  }
  {  // a gains file: its version and its controller
    json d = arm_gains();
    d["syntune_gains"] = 2;
    d["controller"]["alpha1"] = 5.0;
    write(dir / "g.json", d);
    const Outcome r = run_cli("validate " + quoted(dir / "g.json"));
    EXPECT_EQ(r.status, 2);
    const auto lines = lines_about(r.output, dir / "g.json");
    for (const char* key : {"syntune_gains: 2", "controller.alpha1: 5", "(2 problems)"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
  }
  {  // a comparison: its own keys, and a variant's tuning file
    json d = comparison();
    d["budget"] = 0;
    d["variants"][1]["name"] = "portfolio";  // used twice
    json bad_tuning = read(dir / "tune.json");
    bad_tuning["optimiser"]["budget"] = -5;
    write(dir / "bad_tune.json", bad_tuning);
    d["variants"][0]["tuning"] = "bad_tune.json";
    write(dir / "c.json", d);
    const Outcome r = run_cli("validate " + quoted(dir / "c.json"));
    EXPECT_EQ(r.status, 2);
    const auto lines = lines_about(r.output, dir / "c.json");
    for (const char* key : {"budget: 0", "variants[1].name: 'portfolio' is used twice",
                            "variants[0].tuning: bad_tune.json: optimiser.budget: -5"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
    // every name of "untuned" that is no variant's (only the first was named)
    json u = comparison();
    u["untuned"] = {"portfolio", "nope", "bobyqa", "nada"};
    expect_problems(dir / "u.json", u,
                    {"untuned[1]: \"nope\" is not the name of a variant",
                     "untuned[3]: \"nada\" is not the name of a variant", "(2 problems)"});
  }
  {  // a gains file whose controller_type alone differs from its section and base: one
    // problem, and the channels are still read against the base (they were hidden)
    json g = arm_gains();
    g["controller_type"] = "ntsmc";
    g["channels"] = 7;
    expect_problems(
        dir / "g.json", g,
        {"controller.type: differs from controller_type", "channels: 7, but", "(2 problems)"});
  }
  {  // a reproduction whose row label is another row's: the rest is still read, and the
    // names of the label the row lost follow from it (it stopped at the label)
    json d = shipped("paper/arm_table3.json");
    for (json& row : d["rows"]) {
      for (const char* key : {"experiment", "gains"})
        if (row.contains(key))
          row[key] = (kSource / "experiments" / "paper" / row[key].get<std::string>()).string();
    }
    d["rows"][1]["label"] = d["rows"][0]["label"];
    d["metrics"][0] = "bogus";
    d["checks"][0]["kind"] = "zz";
    const auto lines = expect_problems(
        dir / "r.json", d,
        {"rows[1].label: 'AFINTSC' is empty or used twice", "metrics[0]: 'bogus' is not a metric",
         "checks[0].kind: 'zz'", "(3 problems)"});
    EXPECT_FALSE(any_line_has(lines, "is not a row label")) << lines.size();
  }
  {  // every bad requirement of the list (it stopped at the first)
    json d = shipped("robot2dof/tune_requirements.json");
    d["experiment"] = "fintsc.json";
    d["requirements"][0]["metric"] = "bogus";
    d["requirements"][1]["channel"] = 3;
    d["requirements"][2]["max"] = "x";
    d["requirements"][3]["kind"] = "zz";
    expect_problems(dir / "req.json", d,
                    {"requirements[0].metric: 'bogus'", "requirements[1].channel: 3",
                     "requirements[2].max", "requirements[3].kind: 'zz'", "(4 problems)"});
  }
  {  // a Pareto file with a bad objective stays a Pareto file: its optimiser is judged as
    // NSGA-II's (before, the repair dropped the objectives and 'nsga2' was called unknown)
    json d = shipped("robot2dof/pareto_fintsc.json");
    d["objectives"][1]["metric"] = "rmse_x";
    d["optimiser"]["population"] = 7;
    write(dir / "p.json", d);
    const Outcome r = run_cli("validate " + quoted(dir / "p.json"));
    EXPECT_EQ(r.status, 2) << r.output;
    const auto lines = lines_about(r.output, dir / "p.json");
    for (const char* key : {"objectives[1].metric: 'rmse_x' is not one of",
                            "optimiser.population: expected 0", "(2 problems)"}) {
      EXPECT_TRUE(any_line_has(lines, key)) << key << "\n" << r.output;
    }
    EXPECT_FALSE(any_line_has(lines, "nsga2")) << r.output;
    d["optimiser"].erase("population");  // two bad objectives: each one is named
    d["objectives"][0]["metric"] = "rmse_y";
    expect_problems(dir / "p.json", d,
                    {"objectives[0].metric: 'rmse_y' is not one of",
                     "objectives[1].metric: 'rmse_x' is not one of", "(2 problems)"});
    // a bad objective beside the list's own problem (a reference on some objectives only):
    // both are named, and only they (the stand-in has a reference where the entry has one)
    d["objectives"] = {{{"metric", "rmse_y"}},
                       {{"metric", "ripple_rms"}, {"reference", 1.0}},
                       {{"metric", "effort"}}};
    expect_problems(
        dir / "p.json", d,
        {"objectives[0].metric: 'rmse_y' is not one of",
         "objectives: give a \"reference\" for every objective or for none", "(2 problems)"});
    d["objectives"][1].erase("reference");  // and no problem that is not in the file
    expect_problems(dir / "p.json", d, {"(1 problem)"});
    // a bad metric beside a name used twice: both are named, whichever entry has the metric
    // (before, the stand-in's own name hid the second use of the name)
    d["objectives"] = {{{"name", "a"}, {"metric", "rmse_y"}},
                       {{"name", "a"}, {"metric", "effort"}}};
    expect_problems(dir / "p.json", d,
                    {"objectives[0].metric: 'rmse_y' is not one of",
                     "objectives[1].name: 'a' names an earlier objective", "(2 problems)"});
    d["objectives"] = {{{"name", "a"}, {"metric", "effort"}},
                       {{"name", "a"}, {"metric", "rmse_y"}}};
    expect_problems(dir / "p.json", d,
                    {"objectives[1].name: 'a' names an earlier objective",
                     "objectives[1].metric: 'rmse_y' is not one of", "(2 problems)"});
    // a tuned parameter's column as the name beside a bad metric: both named (the name is
    // judged with the entry's other names, before the metric)
    d["objectives"] = {{{"name", "controller.c1"}, {"metric", "rmse_y"}},
                       {{"name", "b"}, {"metric", "ripple_rms"}}};
    expect_problems(dir / "p.json", d,
                    {"objectives[0].name: 'controller.c1' is a tuned parameter's column",
                     "objectives[0].metric: 'rmse_y' is not one of", "(2 problems)"});
    // a bad reference is the one problem: the list's rule reads a reference there (before,
    // the repair erased it and the list was said to lack one), and the entries after it are
    // still read
    d["objectives"] = {{{"name", "a"}, {"metric", "ripple_rms"}, {"reference", 1e13}},
                       {{"name", "b"}, {"metric", "rmse_e"}, {"reference", 1.0}}};
    const auto one = expect_problems(dir / "p.json", d, {"objectives[0].reference", "(1 problem)"});
    EXPECT_FALSE(any_line_has(one, "for every objective or for none"));
    d["objectives"] = {{{"name", "a"}, {"metric", "rmse_e"}, {"reference", 1e13}},
                       {{"name", "controller.c2"}, {"metric", "ripple_rms"}, {"reference", 1.0}}};
    expect_problems(
        dir / "p.json", d,
        {"objectives[0].reference",
         "objectives[1].name: 'controller.c2' is a tuned parameter's column", "(2 problems)"});
    // a bad reference beside an objective without one: both (before, the list's rule was
    // taken for a follow-on of the repair and not reported)
    d["objectives"] = {{{"name", "a"}, {"metric", "rmse_e"}, {"reference", "x"}},
                       {{"name", "b"}, {"metric", "ripple_rms"}}};
    expect_problems(
        dir / "p.json", d,
        {"objectives[0].reference: expected a number",
         "objectives: give a \"reference\" for every objective or for none", "(2 problems)"});
    // a bad name is the one problem: its stand-in is a name no entry has (before, the
    // default name, its metric's, was said to repeat the next entry's)
    d["objectives"] = {{{"name", "controller.c1"}, {"metric", "rmse_e"}},
                       {{"name", "rmse_e"}, {"metric", "ripple_rms"}}};
    const auto named = expect_problems(
        dir / "p.json", d,
        {"objectives[0].name: 'controller.c1' is a tuned parameter's column", "(1 problem)"});
    EXPECT_FALSE(any_line_has(named, "names an earlier objective"));
    // a bad metric hides none of the entry's other keys (before, the whole entry stood in)
    d["objectives"] = {
        {{"name", "a"}, {"metric", "nope"}, {"channels", {7}}, {"aggregate", "median"}, {"zz", 1}},
        {{"name", "b"}, {"metric", "rmse_e"}}};
    expect_problems(
        dir / "p.json", d,
        {"objectives[0].metric: 'nope'", "objectives[0].channels",
         "objectives[0].aggregate: 'median'", "objectives[0].zz: unknown key", "(4 problems)"});
    // a name is judged against the file's tuned parameters, not the default space that
    // stands in for a bad "parameters"
    json unparametered = d;
    unparametered["parameters"] = 5;
    unparametered["objectives"] = {{{"name", "controller.c1"}, {"metric", "rmse_e"}},
                                   {{"name", "b"}, {"metric", "ripple_rms"}}};
    const auto refused =
        expect_problems(dir / "p.json", unparametered, {"parameters", "(1 problem)"});
    EXPECT_FALSE(any_line_has(refused, "tuned parameter's column"));
    d["optimiser"]["population"] = 7;
    d["objectives"] = json::array();  // and with no objective it can read
    write(dir / "p.json", d);
    const Outcome empty = run_cli("validate " + quoted(dir / "p.json"));
    EXPECT_TRUE(any_line_has(lines_about(empty.output, dir / "p.json"), "(2 problems)"))
        << empty.output;
    EXPECT_FALSE(any_line_has(lines_about(empty.output, dir / "p.json"), "nsga2")) << empty.output;
  }
  fs::remove_all(dir);
}
