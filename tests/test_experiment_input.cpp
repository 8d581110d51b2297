// Bad input: a clear error naming the file and the key, a non-zero exit, nothing written.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "syntune/core/errors.hpp"
#include "test_support.hpp"

using namespace syntune;
using syntune::testing::default_document;
namespace fs = std::filesystem;

namespace {

std::string load_error(const nlohmann::json& doc) {
  try {
    load_experiment(doc, "bad.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

struct BadCase {
  const char* what;
  std::function<void(nlohmann::json&)> edit;
  std::vector<std::string> message_has;
};

std::vector<BadCase> bad_cases() {
  return {
      {"unknown key",
       [](auto& d) { d["controller"]["alpah1"] = 1.1; },
       {"bad.json", "controller.alpah1", "unknown key", "alpha1"}},
      {"unknown top-level key",
       [](auto& d) { d["scenaro"] = nlohmann::json::object(); },
       {"bad.json", "scenaro"}},
      {"wrong type",
       [](auto& d) { d["controller"]["c1"] = "eleven"; },
       {"bad.json", "controller.c1", "expected a number", "string"}},
      {"alpha1 above 2",
       [](auto& d) { d["controller"]["alpha1"] = 2.5; },
       {"bad.json", "controller.alpha1", "2.5", "(1, 2)"}},
      {"alpha1 at 1",
       [](auto& d) { d["controller"]["alpha1"] = 1.0; },
       {"controller.alpha1", "(1, 2)"}},
      {"nu/rho below 1",
       [](auto& d) { d["controller"]["nu_over_rho"] = 0.8; },
       {"bad.json", "controller.nu_over_rho", "(1, 2)"}},
      {"mu zero",
       [](auto& d) { d["controller"]["mu"]["value"] = 0.0; },
       {"bad.json", "controller.mu.value", "> 0"}},
      {"mu negative",
       [](auto& d) { d["controller"]["mu"]["value"] = -1.0; },
       {"controller.mu.value", "> 0"}},
      {"Ts zero", [](auto& d) { d["scenario"]["Ts"] = 0.0; }, {"bad.json", "scenario.Ts", "> 0"}},
      {"Ts negative", [](auto& d) { d["scenario"]["Ts"] = -1e-3; }, {"scenario.Ts", "> 0"}},
      {"per-channel array of wrong length",
       [](auto& d) {
         d["controller"]["c1"] = {1.0, 2.0, 3.0};
       },
       {"controller.c1", "expected 2 entries"}},
      {"bad entry of a per-channel array",
       [](auto& d) {
         d["controller"]["alpha1"] = {1.1, 3.0};
       },
       {"controller.alpha1", "channel 2"}},
      {"unknown controller type",
       [](auto& d) { d["controller"]["type"] = "pid"; },
       {"controller.type", "'fintsc'"}},
      {"unknown plant", [](auto& d) { d["plant"]["type"] = "rocket"; }, {"rocket", "robot2dof"}},
      {"plant parameter out of range",
       [](auto& d) { d["plant"]["parameters"]["m1"] = -1.0; },
       {"plant.parameters.m1", "range"}},
      {"unknown plant parameter",
       [](auto& d) { d["plant"]["parameters"]["m3"] = 1.0; },
       {"plant.parameters.m3"}},
      {"initial state of wrong size",
       [](auto& d) {
         d["plant"]["initial_state"] = {0.1, 0.2};
       },
       {"plant.initial_state", "expected 4"}},
      {"integrator substeps zero",
       [](auto& d) { d["scenario"]["integrator"]["substeps"] = 0; },
       {"scenario.integrator.substeps"}},
      {"chatter cut-off above Nyquist",
       [](auto& d) { d["outputs"]["chatter_cutoff_hz"] = 900.0; },
       {"outputs.chatter_cutoff_hz", "(0, 500)"}},
  };
}

}  // namespace

TEST(ExperimentInput, DefaultExperimentLoads) {
  const Experiment ex = load_experiment(default_document(), "default");
  EXPECT_EQ(ex.controller->name, "fintsc");
  EXPECT_EQ(ex.plant->channel_count(), 2);
}

TEST(ExperimentInput, EachBadInputNamesFileAndKey) {
  for (const BadCase& c : bad_cases()) {
    nlohmann::json doc = default_document();
    c.edit(doc);
    const std::string msg = load_error(doc);
    ASSERT_FALSE(msg.empty()) << c.what << ": no error";
    for (const std::string& part : c.message_has) {
      EXPECT_NE(msg.find(part), std::string::npos)
          << c.what << ": '" << part << "' not in: " << msg;
    }
  }
}

/// "a.b[2]" as a JSON pointer "/a/b/2" (the loaders' keys are identifiers).
static nlohmann::json::json_pointer pointer(const std::string& path) {
  std::string p = "/";
  for (char ch : path) {
    if (ch == '.' || ch == '[') {
      p += '/';
    } else if (ch != ']') {
      p += ch;
    }
  }
  return nlohmann::json::json_pointer(path.empty() ? "" : p);
}

TEST(ExperimentInput, EachBadInputCarriesItsLocationAsData) {
  // the error names, as data, the file and a path at which the document holds the value
  // the edit made wrong (or added); its message starts with the file and names the path
  for (const BadCase& c : bad_cases()) {
    nlohmann::json doc = default_document();
    c.edit(doc);
    try {
      load_experiment(doc, "bad.json");
      ADD_FAILURE() << c.what << ": no error";
    } catch (const InputError& e) {
      EXPECT_EQ(e.where().source, "bad.json") << c.what << ": " << e.what();
      ASSERT_FALSE(e.where().path.empty()) << c.what << ": " << e.what();
      EXPECT_TRUE(doc.contains(pointer(e.where().path)))
          << c.what << ": the document has nothing at " << e.where().path;
      const std::string what = e.what();
      EXPECT_EQ(what.rfind("bad.json: ", 0), 0u) << c.what << ": " << what;
      EXPECT_NE(what.find(e.where().path), std::string::npos) << c.what << ": " << what;
    }
  }
}

TEST(InputErrors, LocationsComposeMoveAndKeepTheirDetail) {
  const InputError core(Location("alpha1"), "2.5 is outside the allowed range (1, 2)",
                        InputError::Form::equals);
  EXPECT_STREQ(core.what(), "alpha1 = 2.5 is outside the allowed range (1, 2)");
  // a core object's path moves into the document of the loader that built it
  const InputError in_file = core.within(Location("f.json", "controller"));
  EXPECT_EQ(in_file.where().source, "f.json");
  EXPECT_EQ(in_file.where().path, "controller.alpha1");
  EXPECT_EQ(in_file.detail(), core.detail());
  EXPECT_STREQ(in_file.what(),
               "f.json: controller.alpha1 = 2.5 is outside the allowed range (1, 2)");
  // an error of another document becomes a detail at the key that named it
  const InputError nested = in_file.within(Location("t.json", "experiment"));
  EXPECT_EQ(nested.where().path, "experiment");
  EXPECT_EQ(nested.detail(), in_file.what());
  // a patch's path mapped back to the file holding the patch
  const InputError moved = in_file.relocated(Location("t.json", "scenarios[1].alpha1"));
  EXPECT_STREQ(moved.what(),
               "t.json: scenarios[1].alpha1 = 2.5 is outside the allowed range (1, 2)");
  EXPECT_EQ(Location("f.json", "a").key("b").index(2).text(), "f.json: a.b[2]");
  EXPECT_FALSE(InputError("--budget: must be >= 1").located());
}

TEST(ExperimentInput, MismatchScalesTheTruePlantOnly) {
  nlohmann::json doc = default_document();
  doc["scenario"]["mismatch"] = {{"m2", 1.5}};
  const Experiment ex = load_experiment(doc, "test");
  EXPECT_DOUBLE_EQ(ex.model->parameters().get("m2"), 0.8);
  EXPECT_DOUBLE_EQ(ex.plant->parameters().get("m2"), 1.2);
}

// ---- through the command line
namespace {

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("test", name);
}

using syntune::testing::run_cli;

}  // namespace

TEST(CommandLine, BadInputExitsNonZeroAndWritesNothing) {
  const fs::path dir = fresh_dir("bad");
  for (const BadCase& c : bad_cases()) {
    nlohmann::json doc = default_document();
    c.edit(doc);
    const fs::path file = dir / "bad.json";
    std::ofstream(file) << doc.dump(2);
    const fs::path out = dir / "out";
    EXPECT_EQ(run_cli("simulate " + file.string() + " -o " + out.string()).status, 2) << c.what;
    EXPECT_FALSE(fs::exists(out)) << c.what << ": output folder was created";
  }
  // malformed JSON and a missing file
  std::ofstream(dir / "broken.json") << "{\"plant\": ";
  EXPECT_EQ(
      run_cli("simulate " + (dir / "broken.json").string() + " -o " + (dir / "o2").string()).status,
      2);
  EXPECT_EQ(run_cli("simulate " + (dir / "missing.json").string() + " -o " + (dir / "o3").string())
                .status,
            2);
  EXPECT_FALSE(fs::exists(dir / "o2"));
  EXPECT_FALSE(fs::exists(dir / "o3"));
  fs::remove_all(dir);
}

// Messages that say what to fix: the option or key that is wrong, in a bounded form.
TEST(CommandLine, MessagesSayWhatToFix) {
  const fs::path dir = fresh_dir("messages");
  const auto write = [&](const std::string& name, const nlohmann::json& doc) {
    std::ofstream(dir / name) << doc.dump(2);
    return (dir / name).string();
  };
  const auto expect = [](const syntune::testing::Outcome& r, const std::string& text) {
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find(text), std::string::npos) << "'" << text << "' not in: " << r.output;
  };
  // an empty -o names the option
  expect(run_cli("simulate --default -o ''"), "--out");
  // Ts above the horizon blames Ts, not the chatter cut-off that depends on it
  nlohmann::json doc = default_document();
  doc["scenario"]["Ts"] = 30.0;
  expect(run_cli("simulate " + write("ts.json", doc) + " -o " + (dir / "o").string()),
         "scenario.Ts = 30 must not exceed the horizon 20");
  // a huge value is shown in 6 digits, not 309
  doc = default_document();
  doc["scenario"]["horizon"] = -1e308;
  const syntune::testing::Outcome huge =
      run_cli("simulate " + write("huge.json", doc) + " -o " + (dir / "o").string());
  expect(huge, "-1e+308");
  EXPECT_LT(huge.output.size(), 400u) << huge.output;
  // an unknown symbol in an expression: the symbols there are
  doc = {{"plant",
          {{"type", "expression"},
           {"parameters", {{"a", 1.0}}},
           {"channels", {{{"order", 2}, {"f", "-a*y - K*y_d1"}, {"b", "1"}}}}}},
         {"controller", {{"type", "synergetic"}}}};
  expect(run_cli("simulate " + write("expr.json", doc) + " -o " + (dir / "o").string()),
         "the symbols are t, y, y_d1, a");
  // a law that cannot serve the plant's relative degree names the file and controller.type
  doc = {{"plant", {{"type", "integrator_chain"}, {"parameters", {{"n", 4}}}}},
         {"controller", {{"type", "ntsmc"}}}};
  expect(run_cli("simulate " + write("n4.json", doc) + " -o " + (dir / "o").string()),
         "n4.json: controller.type: ntsmc is defined for channels of relative degree 2 or 3");
  // a 2 MB expression with an unknown symbol at its end: the message quotes an excerpt
  std::string huge_f;
  for (int k = 0; k < 1000000; ++k) huge_f += "y+";
  doc = {
      {"plant",
       {{"type", "expression"}, {"channels", {{{"order", 2}, {"f", huge_f + "K"}, {"b", "1"}}}}}},
      {"controller", {{"type", "synergetic"}}}};
  const syntune::testing::Outcome long_expr =
      run_cli("simulate " + write("long.json", doc) + " -o " + (dir / "o").string());
  expect(long_expr, "long.json: plant.channels[0].f");
  EXPECT_LT(long_expr.output.size(), 2000u) << long_expr.output.substr(0, 300);
  // resolve on a tuning file says what the file is
  expect(run_cli("resolve " + write("tune.json", {{"syntune_tuning", 1}, {"cost", {}}})),
         "syntune_tuning: this is not an experiment file");
  EXPECT_FALSE(fs::exists(dir / "o"));
  fs::remove_all(dir);
}

TEST(CommandLine, ExistingResultsSurviveABadRun) {
  const fs::path dir = fresh_dir("keep");
  std::ofstream(dir / "metrics.json") << "user's file";
  nlohmann::json doc = default_document();
  doc["controller"]["alpha1"] = 7.0;
  std::ofstream(dir / "bad.json") << doc.dump();
  EXPECT_EQ(run_cli("simulate " + (dir / "bad.json").string() + " -o " + dir.string()).status, 2);
  std::ifstream in(dir / "metrics.json");
  std::string content((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(content, "user's file");
  fs::remove_all(dir);
}

TEST(CommandLine, DivergedRunExitsThreeWithResults) {
  const fs::path dir = fresh_dir("diverge");
  nlohmann::json doc = default_document();
  doc["controller"]["mu"]["value"] = 0.05;
  doc["scenario"]["horizon"] = 2.0;
  std::ofstream(dir / "x.json") << doc.dump();
  EXPECT_EQ(
      run_cli("simulate " + (dir / "x.json").string() + " -o " + (dir / "out").string()).status, 3);
  std::ifstream in(dir / "out" / "metrics.json");
  const nlohmann::json metrics = nlohmann::json::parse(in);
  EXPECT_EQ(metrics["status"], "diverged");
  EXPECT_LT(metrics["end_time"].get<double>(), 2.0);
  fs::remove_all(dir);
}

TEST(CommandLine, DefaultExperimentWritesTraceMetricsAndPlots) {
  const fs::path dir = fresh_dir("default");
  ASSERT_EQ(run_cli("simulate --default --plot -o " + dir.string()).status, 0);
  for (const char* f :
       {"trace.csv", "metrics.json", "tracking_theta1.png", "tracking_theta2.png", "control.png"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
    EXPECT_GT(fs::file_size(dir / f), 100u) << f;
  }
  // no temporary files left behind
  for (const auto& entry : fs::directory_iterator(dir)) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos);
  }
  fs::remove_all(dir);
}

TEST(CommandLine, FuzzyEvalAndSurface) {
  const fs::path dir = fresh_dir("fuzzy");
  const std::string file = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/afintsc.json";
  EXPECT_EQ(run_cli("fuzzy eval " + file + " --e 0.1 --de 0.2").status, 0);
  EXPECT_EQ(run_cli("fuzzy surface " + file + " --plot -o " + dir.string()).status, 0);
  for (const char* f : {"surface.csv", "surface_it2.png", "surface_type1.png", "membership_e.png",
                        "membership_de.png"}) {
    EXPECT_TRUE(fs::exists(dir / f)) << f;
  }
  // a manual-µ experiment has no fuzzy system: a clear error, exit 2
  EXPECT_EQ(run_cli("fuzzy eval " + std::string(SYNTUNE_SOURCE_DIR) +
                    "/experiments/robot2dof/fintsc.json --e 0.1 --de 0.2")
                .status,
            2);
  EXPECT_EQ(run_cli("fuzzy eval " + file + " --e -1").status, 2);
  // a channel the arm (2 channels, one mu for both) has, and ones it has not
  EXPECT_EQ(run_cli("fuzzy eval " + file + " --channel 2").status, 0);
  for (const char* channel : {"0", "3", "-2147483648"}) {
    const syntune::testing::Outcome r = run_cli("fuzzy eval " + file + " --channel " + channel);
    EXPECT_EQ(r.status, 2) << channel << "\n" << r.output;
    EXPECT_NE(r.output.find(std::string("--channel ") + channel + ": "), std::string::npos)
        << r.output;
  }
  fs::remove_all(dir);
}

TEST(CommandLine, InformationCommandsSucceed) {
  const syntune::testing::Outcome plants = run_cli("plants");
  EXPECT_EQ(plants.status, 0);
  EXPECT_NE(plants.output.find("expression:"), std::string::npos) << plants.output;
  EXPECT_EQ(run_cli("default-experiment").status, 0);
  EXPECT_EQ(run_cli("--help").status, 0);
  EXPECT_NE(run_cli("simulate").status, 0);  // neither a file nor --default
  EXPECT_NE(run_cli("frobnicate").status, 0);
}

TEST(CommandLine, EveryShippedExperimentRuns) {
  // each experiment file in the repository loads and completes (exit 0); tuning,
  // gains, comparison files and schemas are other formats, tested elsewhere
  const fs::path dir = fresh_dir("shipped");
  int count = 0;
  for (const auto& entry :
       fs::recursive_directory_iterator(std::string(SYNTUNE_SOURCE_DIR) + "/experiments")) {
    if (entry.path().extension() != ".json") continue;
    std::ifstream in(entry.path());
    if (!nlohmann::json::parse(in, nullptr, false).contains("syntune_experiment")) continue;
    ++count;
    EXPECT_EQ(
        run_cli("simulate " + entry.path().string() + " --no-trace -q -o " + dir.string()).status,
        0)
        << entry.path();
  }
  EXPECT_GE(count, 12);
  fs::remove_all(dir);
}

TEST(CommandLine, OversizedTraceIsRefusedUpFront) {
  const fs::path dir = fresh_dir("huge");
  nlohmann::json doc = default_document();
  doc["scenario"]["horizon"] = 1e6;  // 1e9 samples of 27 columns
  std::ofstream(dir / "huge.json") << doc.dump();
  const syntune::testing::Outcome r =
      run_cli("simulate " + (dir / "huge.json").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  // named by the file and the key, at load (validate sees it too)
  EXPECT_NE(r.output.find("huge.json: outputs.trace_every = 1: the trace would hold"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  doc["outputs"]["trace"] = false;  // without a trace the same horizon is not refused
  EXPECT_NO_THROW((void)syntune::load_experiment(doc, "huge.json"));
  fs::remove_all(dir);
}

// A plot is drawn from the trace in memory, so a plot's trace is judged as a trace file's,
// at load, naming the file; --no-trace records none, so it lifts the refusal, and a plot
// beside it (the file's or --plot) is refused before the run.
TEST(CommandLine, NoTraceLiftsTheTraceSizeRefusalAndAPlotStillNeedsATrace) {
  const fs::path dir = fresh_dir("huge_plot");
  nlohmann::json doc = default_document();
  doc["scenario"]["horizon"] = 1e6;  // 1e9 samples
  doc["outputs"]["trace"] = false;
  doc["outputs"]["plot"] = true;
  EXPECT_THROW((void)syntune::load_experiment(doc, "huge.json"), syntune::InputError);
  std::ofstream(dir / "huge.json") << doc.dump();
  syntune::testing::Outcome r =
      run_cli("simulate " + (dir / "huge.json").string() + " -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("huge.json: outputs.trace_every = 1: the trace would hold"),
            std::string::npos)
      << r.output;
  r = run_cli("simulate " + (dir / "huge.json").string() + " --no-trace -o " +
              (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("huge.json: outputs.plot = true: a plot is drawn from the trace"),
            std::string::npos)
      << r.output;
  r = run_cli("simulate --default --no-trace --plot -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("--no-trace and --plot"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // a trace only --plot asks for: the refusal names --plot, not keys that are false already
  doc["outputs"] = {{"trace", false}};
  std::ofstream(dir / "huge.json") << doc.dump();
  r = run_cli("simulate " + (dir / "huge.json").string() + " --plot -o " + (dir / "out").string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("huge.json: outputs.trace_every = 1: the trace --plot draws from"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("drop --plot"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  // under --no-trace metrics.json echoes the file as it is, not as loaded without its trace
  nlohmann::json small = default_document();
  small.erase("outputs");
  std::ofstream(dir / "small.json") << small.dump();
  r = run_cli("simulate " + (dir / "small.json").string() + " --no-trace -q -o " +
              (dir / "small").string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::ifstream metrics(dir / "small" / "metrics.json");
  EXPECT_EQ(nlohmann::json::parse(metrics).at("input"), small);
  EXPECT_FALSE(fs::exists(dir / "small" / "trace.csv"));
  // a file that asks for its trace, run with --no-trace: the run starts (and is stopped by
  // Ctrl-C after a second: exit 4), where before the file was refused for its trace's size
  doc["outputs"] = {{"trace", true}};
  std::ofstream(dir / "huge.json") << doc.dump();
  r = syntune::testing::run_command(
      "timeout --preserve-status -s INT 1 '" + std::string(SYNTUNE_BINARY) + "' simulate " +
          (dir / "huge.json").string() + " --no-trace -q -o " + (dir / "out").string(),
      dir / "cli.log");
  EXPECT_EQ(r.status, 4) << r.output;
  EXPECT_EQ(r.output.find("the trace would hold"), std::string::npos) << r.output;
  fs::remove_all(dir);
}
