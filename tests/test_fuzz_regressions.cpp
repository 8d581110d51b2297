// Regression tests for what the fuzz targets (tests/fuzz, run by .ci/fuzz) and the stress
// test (test_stress.cpp) found. Each test restates one input that once escaped the
// loaders' contract (bad input is an InputError naming the file and the key) and checks
// the fixed behaviour. The fuzz targets' oracle is that contract: another exception type,
// a crash, a sanitizer report, a hang, or an InputError that does not name the input.
// When .ci/fuzz fails, the input it keeps in build/fuzz/findings/<target>/ becomes a test
// here once its cause is fixed.
#include <gtest/gtest.h>

#include <fstream>
#include <limits>
#include <string>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/tuner/checkpoint.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"
#include "test_support.hpp"

using namespace syntune;
using nlohmann::json;

namespace {

// The InputError's message, or "" when the document loads.
std::string refusal(const json& doc) {
  try {
    (void)load_experiment(doc, "regression.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

json hydraulic(const json& controller) {
  return {{"plant", {{"type", "servo_hydraulic"}, {"initial_outputs", {0.3, 0.78, 0.0}}}},
          {"controller", controller}};
}

}  // namespace

// Stress: FINTSC's c1..cn given as keys were checked as FintscNGains::c, so the message
// named "controller.c[0]", a key the file does not have.
TEST(FuzzRegressions, FintscCoefficientKeysAreNamedAsWritten) {
  json doc = syntune::testing::default_document();
  doc["controller"]["c1"] = -1.0;
  std::string msg = refusal(doc);
  EXPECT_NE(msg.find("regression.json: controller.c1 = -1"), std::string::npos) << msg;
  doc = hydraulic({{"type", "fintsc"}, {"c3", 0.0}});
  msg = refusal(doc);
  EXPECT_NE(msg.find("controller.c3 = 0"), std::string::npos) << msg;
  // as an array, the index is the right name
  doc = hydraulic({{"type", "fintsc"}, {"c", {2.72, -0.24, 0.10}}});
  msg = refusal(doc);
  EXPECT_NE(msg.find("controller.c[1] = -0.24"), std::string::npos) << msg;
}

// Stress: third-order NTSMC's beta2 and p2_over_q2 fill NtsmcGains' beta and p_over_q,
// and their errors named those keys instead.
TEST(FuzzRegressions, ThirdOrderNtsmcKeysAreNamedAsWritten) {
  std::string msg = refusal(hydraulic({{"type", "ntsmc"}, {"beta2", 0.0}}));
  EXPECT_NE(msg.find("controller.beta2 = 0"), std::string::npos) << msg;
  msg = refusal(hydraulic({{"type", "ntsmc"}, {"p2_over_q2", 2.0}}));
  EXPECT_NE(msg.find("controller.p2_over_q2 = 2"), std::string::npos) << msg;
}

// Stress: a fuzzy µ with the smallest positive gamma (allowed: > 0) was refused as
// "controller.mu.fallback = 0", a key the file did not set: gamma·fallback underflowed.
TEST(FuzzRegressions, UnderflowingGammaIsNamedNotFallback) {
  json doc = syntune::testing::default_document();
  doc["controller"]["mu"] = {{"type", "it2"}, {"gamma", std::numeric_limits<double>::denorm_min()}};
  std::string msg = refusal(doc);
  EXPECT_NE(msg.find("controller.mu.gamma = "), std::string::npos) << msg;
  EXPECT_NE(msg.find("gamma * fallback"), std::string::npos) << msg;
  doc["controller"]["mu"] = {{"type", "type1"}, {"fallback", -1.0}};
  msg = refusal(doc);
  EXPECT_NE(msg.find("controller.mu.fallback = -1"), std::string::npos) << msg;
}

// The plant registry and the built-in plants' constructors throw without the file or the
// key ("servo_hydraulic: valve_order must be 0, 1 or 2"); the loader now adds both.
TEST(FuzzRegressions, PlantErrorsNameTheFileAndTheKey) {
  std::string msg = refusal({{"plant", {{"type", "robot3dof"}}}});
  EXPECT_NE(msg.find("regression.json: plant.type: unknown plant type 'robot3dof'"),
            std::string::npos)
      << msg;
  msg = refusal({{"plant", {{"type", "servo_hydraulic"}, {"parameters", {{"valve_order", 1.5}}}}},
                 {"controller", {{"type", "synergetic"}}}});
  EXPECT_NE(msg.find("regression.json: plant.parameters: servo_hydraulic: valve_order"),
            std::string::npos)
      << msg;
  msg = refusal({{"plant", {{"type", "integrator_chain"}, {"parameters", {{"b", 0.0}}}}},
                 {"controller", {{"type", "synergetic"}}}});
  EXPECT_NE(msg.find("regression.json: plant.parameters: integrator_chain: b"), std::string::npos)
      << msg;
  // a mismatch factor that makes the true plant invalid names the mismatch
  msg = refusal({{"plant", {{"type", "integrator_chain"}}},
                 {"controller", {{"type", "synergetic"}}},
                 {"scenario", {{"mismatch", {{"n", 1.5}}}}}});
  EXPECT_NE(msg.find("regression.json: scenario.mismatch: integrator_chain: n"), std::string::npos)
      << msg;
  EXPECT_NE(msg.find("(the true plant)"), std::string::npos) << msg;
}

// An expression plant with a parameter or output name muParser cannot define was refused
// as an error in channels[0].f ("Invalid function-, variable- or constant name"); a
// parameter named t (the time) was accepted.
TEST(FuzzRegressions, ExpressionPlantNamesAreCheckedWhereTheyAreGiven) {
  const auto plant = [](const json& parameters, const json& channel) {
    return json{
        {"plant", {{"type", "expression"}, {"parameters", parameters}, {"channels", {channel}}}},
        {"controller", {{"type", "synergetic"}}}};
  };
  const json ok = {{"f", "-y"}, {"b", "1"}};
  std::string msg = refusal(plant({{"a b", 1.0}}, ok));
  EXPECT_NE(msg.find("regression.json: plant.parameters: 'a b' is not a valid name"),
            std::string::npos)
      << msg;
  msg = refusal(plant({{"t", 1.0}}, ok));
  EXPECT_NE(msg.find("plant.parameters: 't' is the time"), std::string::npos) << msg;
  msg = refusal(plant(json::object(), {{"output", ""}, {"f", "0"}, {"b", "1"}}));
  EXPECT_NE(msg.find("plant.channels[0].output: '' is not a valid name"), std::string::npos) << msg;
  msg = refusal(plant(json::object(), {{"states", {"x", "2x"}}, {"f", "0"}, {"b", "1"}}));
  EXPECT_NE(msg.find("plant.channels[0].states: '2x' is not a valid name"), std::string::npos)
      << msg;
  EXPECT_EQ(refusal(plant({{"k_2", 1.0}}, {{"states", {"x", "_v"}}, {"f", "-k_2*x"}, {"b", "1"}})),
            "");
}

// fuzz_tuning: a warm start that cannot be read or applied was reported by the gains file's
// name alone ("…/nope.json: cannot open the file"), without the tuning file or its key.
TEST(FuzzRegressions, WarmStartErrorsNameTheTuningFile) {
  json doc = {{"syntune_tuning", 1},
              {"experiment", syntune::testing::default_document()},
              {"parameters", {{{"path", "controller.c1"}, {"min", 0}, {"max", 50}}}},
              {"warm_start", "nope.json"}};
  const auto refusal_of = [](const json& d) -> std::string {
    try {
      (void)tuner::load_tuning(d, "tune.json", SYNTUNE_SOURCE_DIR "/experiments/robot2dof");
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  std::string msg = refusal_of(doc);
  EXPECT_NE(msg.find("tune.json: warm_start: "), std::string::npos) << msg;
  EXPECT_NE(msg.find("nope.json: cannot open the file"), std::string::npos) << msg;
  doc["warm_start"] = "fintsc.json";  // an experiment, not a gains file
  msg = refusal_of(doc);
  EXPECT_NE(msg.find("tune.json: warm_start: fintsc.json: not a gains file"), std::string::npos)
      << msg;
}

// fuzz_checkpoint: a checkpoint without its 'job' key ({"syntune_checkpoint": 1, "jo`": {},
// "evaluations": []}) reached nlohmann's const operator[] on a missing key, an assertion
// (undefined behaviour in a release build). Each of the three top-level keys, taken away
// from a checkpoint that is otherwise right, must be refused naming checkpoint.json.
TEST(FuzzRegressions, ACheckpointMissingATopLevelKeyIsRefused) {
  const std::filesystem::path robot = SYNTUNE_SOURCE_DIR "/experiments/robot2dof";
  json tuning = read_json_file(robot / "tune_fintsc.json");
  tuning["experiment_patch"]["scenario"]["horizon"] = 0.2;
  const tuner::TuningSpec spec = tuner::load_tuning(tuning, "tune_fintsc.json", robot);
  const tuner::ExperimentObjective objective(spec, spec.scenarios);
  const json identity = tuner::tuning_job_identity(spec);
  const std::filesystem::path dir =
      syntune::testing::fresh_dir("fuzz_regressions", "checkpoint_keys");
  const json whole = {{"syntune_checkpoint", 1}, {"job", identity}, {"evaluations", json::array()}};
  const auto write = [&](const json& doc) {
    std::ofstream(dir / "checkpoint.json", std::ios::binary | std::ios::trunc) << doc.dump();
  };
  write(whole);
  EXPECT_TRUE(tuner::read_checkpoint(dir, identity, objective).empty());
  for (const char* key : {"syntune_checkpoint", "job", "evaluations"}) {
    json doc = whole;
    doc.erase(key);
    write(doc);
    try {
      (void)tuner::read_checkpoint(dir, identity, objective);
      ADD_FAILURE() << "a checkpoint without '" << key << "' was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("checkpoint.json"), std::string::npos) << e.what();
    }
  }

  // fuzz_checkpoint: {"syntune_checkpoint": 7777777777777777777777777} reached nlohmann's
  // get<int> with a double far outside int's range (undefined behaviour). A format marker that
  // is not the integer 1 (too large, fractional, a string, null) is refused as not a checkpoint.
  for (const json& marker : {json(7777777777777777777777777.0), json(1.5), json(-1), json("1"),
                             json(nullptr), json(18446744073709551615ULL)}) {
    json doc = whole;
    doc["syntune_checkpoint"] = marker;
    write(doc);
    try {
      (void)tuner::read_checkpoint(dir, identity, objective);
      ADD_FAILURE() << "a checkpoint with marker " << marker.dump() << " was accepted";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("not a syntune checkpoint"), std::string::npos)
          << e.what();
    }
  }
  std::filesystem::remove_all(dir);
}
