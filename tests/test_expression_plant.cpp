// Plants written in JSON: the same trajectory as the built-in plant they restate, clear
// errors for bad expressions, and safe use from many threads.
#include <gtest/gtest.h>

#include <thread>

#include "syntune/core/errors.hpp"
#include "test_support.hpp"

using namespace syntune;
using syntune::testing::run;

namespace {
nlohmann::json controller() {
  return {{"type", "fintsc"},
          {"c", {1.0, 5.0, 6.0}},
          {"alpha1", 1.02},
          {"surface", "nonsingular"},
          {"mu", {{"type", "manual"}, {"value", 0.1}}}};
}
nlohmann::json scenario() {
  return {{"horizon", 5.0}, {"reference", {{"sines", {{{"amplitude", 1.0}, {"frequency", 1.0}}}}}}};
}
nlohmann::json builtin_chain() {
  return {{"plant",
           {{"type", "integrator_chain"},
            {"parameters", {{"n", 3}, {"a1", 0.5}, {"a2", -0.2}, {"a3", 0.1}, {"b", 2.0}}},
            {"initial_state", {0.5, 0.0, 0.0}}}},
          {"controller", controller()},
          {"scenario", scenario()}};
}
nlohmann::json json_chain(const std::string& f = "-a1*y - a2*y_d1 - a3*y_d2",
                          const std::string& b = "b") {
  return {{"plant",
           {{"type", "expression"},
            {"parameters", {{"a1", 0.5}, {"a2", -0.2}, {"a3", 0.1}, {"b", 2.0}}},
            {"channels", {{{"output", "y"}, {"order", 3}, {"f", f}, {"b", b}}}},
            {"initial_state", {0.5, 0.0, 0.0}}}},
          {"controller", controller()},
          {"scenario", scenario()}};
}
std::string error_of(const nlohmann::json& doc) {
  try {
    load_experiment(doc, "user.json");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(ExpressionPlant, RestatedChainGivesTheBuiltInTrajectory) {
  const SimulationResult a = run(load_experiment(builtin_chain(), "builtin"));
  const SimulationResult b = run(load_experiment(json_chain(), "json"));
  ASSERT_FALSE(a.diverged()) << a.reason;
  ASSERT_EQ(a.trace.row_count(), b.trace.row_count());
  double worst = 0.0;
  for (const char* col : {"y", "y_d1", "y_d2", "u"}) {
    const auto va = a.trace.column_values(col), vb = b.trace.column_values(col);
    for (std::size_t k = 0; k < va.size(); ++k)
      worst = std::max(worst, std::abs(va[k] - vb[k]) / (1 + std::abs(va[k])));
  }
  EXPECT_LT(worst, 1e-9);
}

TEST(ExpressionPlant, ErrorsNameTheKeyAndPosition) {
  std::string msg = error_of(json_chain("-a1*y - a2*(y_d1", "b"));
  EXPECT_NE(msg.find("user.json: plant.channels[0].f"), std::string::npos) << msg;
  EXPECT_NE(msg.find("position"), std::string::npos) << msg;
  msg = error_of(json_chain("-a1*y - gamma*y_d1", "b"));
  EXPECT_NE(msg.find("plant.channels[0].f"), std::string::npos) << msg;
  EXPECT_NE(msg.find("gamma"), std::string::npos) << msg;
  msg = error_of(
      json_chain("-a1*y - a2*y_d1 - a3*y_d2", "b/(y - 0.5)"));  // division by zero at y(0) = 0.5
  EXPECT_NE(msg.find("plant.channels[0].b"), std::string::npos) << msg;
  EXPECT_NE(msg.find("initial state"), std::string::npos) << msg;
  msg = error_of(json_chain("-a1*y - a2*y_d1 - a3*y_d2", "0*b"));
  EXPECT_NE(msg.find("no effect"), std::string::npos) << msg;
  nlohmann::json bad = json_chain();
  bad["plant"]["channels"][0]["order"] = 9;
  EXPECT_NE(error_of(bad).find("plant.channels[0].order"), std::string::npos);
}

// A parameter that no expression reads has no effect; most often its name is misspelt in
// the expression or in "parameters". It is refused at its key. One read only by the true
// dynamics has an effect, and is accepted.
TEST(ExpressionPlant, AParameterNoExpressionReadsIsRefusedAtItsKey) {
  std::string msg = error_of(json_chain("-a1*y - a2*y_d1", "b"));
  EXPECT_NE(msg.find("user.json: plant.parameters.a3: no expression reads it"), std::string::npos)
      << msg;
  nlohmann::json doc = json_chain("-a1*y - a2*y_d1", "b");
  doc["plant"]["true_dynamics"] = {{"channels", {{{"f", "-a1*y - a2*y_d1 - a3*y_d2"}}}}};
  EXPECT_EQ(error_of(doc), "");
}

TEST(ExpressionPlant, DivisionByZeroDuringARunIsDivergenceNotACrash) {
  // f blows up when y crosses 0.9 (the reference takes it there)
  const SimulationResult r =
      run(load_experiment(json_chain("-a1*y - a2*y_d1 - a3*y_d2 + 1/(y - 0.9)", "b"), "json"));
  EXPECT_TRUE(r.diverged());
  EXPECT_FALSE(r.reason.empty());
}

TEST(ExpressionPlant, ParallelRunsAgreeWithTheSerialOne) {
  const Experiment ex = load_experiment(json_chain(), "json");
  const SimulationResult serial = run(ex, false);
  std::vector<SimulationResult> parallel(6);
  std::vector<std::thread> threads;
  for (auto& slot : parallel) threads.emplace_back([&] { slot = run(ex, false); });
  for (auto& t : threads) t.join();
  for (const auto& r : parallel) EXPECT_EQ(r.channels[0].rmse_e, serial.channels[0].rmse_e);
}

TEST(ExpressionPlant, MismatchAndTrueDynamicsChangeOnlyThePlant) {
  nlohmann::json doc = json_chain();
  doc["plant"]["true_dynamics"] = {
      {"channels", {{{"f", "-a1*y - a2*y_d1 - a3*y_d2 + 0.3*sin(3*t)"}}}}};
  const SimulationResult with_disturbance = run(load_experiment(doc, "json"), false);
  const SimulationResult clean = run(load_experiment(json_chain(), "json"), false);
  EXPECT_NE(with_disturbance.channels[0].rmse_e, clean.channels[0].rmse_e);
}

TEST(ExperimentDefaults, EmptyDocumentRunsTheDefaultArm) {
  const Experiment ex = load_experiment(nlohmann::json::object(), "empty.json");
  EXPECT_EQ(ex.plant->type_name(), "robot2dof");
  RunOptions o;
  nlohmann::json doc = nlohmann::json::object();
  doc["scenario"] = {{"horizon", 1.0}};
  const SimulationResult r = run(load_experiment(doc, "short.json"), false);
  EXPECT_FALSE(r.diverged()) << r.reason;
}

TEST(ExpressionPlant, ChannelsMayNameTheirStates) {
  nlohmann::json doc = json_chain("-a1*pos - a2*vel - a3*acc", "b");
  doc["plant"]["channels"][0]["states"] = {"pos", "vel", "acc"};
  const Experiment ex = load_experiment(doc, "json");
  EXPECT_EQ(ex.plant->shape().state_names, (std::vector<std::string>{"pos", "vel", "acc"}));
  const SimulationResult named = run(ex, false);
  const SimulationResult plain = run(load_experiment(json_chain(), "json"), false);
  EXPECT_EQ(named.channels[0].rmse_e, plain.channels[0].rmse_e);
  doc["plant"]["channels"][0]["states"] = {"pos", "vel"};
  EXPECT_NE(error_of(doc).find("plant.channels[0].states"), std::string::npos);
}

// Units label the plots and the reports' figures: the built-in plants give theirs, a JSON
// channel takes output_unit and input_unit, and a plant that says nothing gives "".
TEST(ExpressionPlant, ChannelsCarryTheirUnits) {
  nlohmann::json doc = json_chain();
  doc["plant"]["channels"][0]["output_unit"] = "m";
  doc["plant"]["channels"][0]["input_unit"] = "N";
  const Experiment ex = load_experiment(doc, "json");
  EXPECT_EQ(ex.plant->shape().output_unit(0), "m");
  EXPECT_EQ(ex.plant->shape().input_unit(0), "N");
  EXPECT_EQ(ex.plant->shape().output_unit(1), "");  // no such channel
  const Experiment plain = load_experiment(json_chain(), "json");
  EXPECT_EQ(plain.plant->shape().output_unit(0), "");
  const Experiment chain = load_experiment(builtin_chain(), "builtin");
  EXPECT_EQ(chain.plant->shape().input_unit(0), "");
  nlohmann::json arm = nlohmann::json::parse(syntune::testing::read_text(
      std::filesystem::path(SYNTUNE_SOURCE_DIR) / "experiments" / "robot2dof" / "fintsc.json"));
  const Experiment a = load_experiment(arm, "arm");
  EXPECT_EQ(a.plant->shape().output_unit(1), "rad");
  EXPECT_EQ(a.plant->shape().input_unit(0), "N·m");
}
