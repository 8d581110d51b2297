// A PlantRegistry is a value a program extends with plants of its own: the loaders build
// exactly the plants of the registry they are given, and the built-in one is unaffected.
#include <gtest/gtest.h>

#include <memory>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/plants/pendulum.hpp"
#include "syntune/plants/plant_registry.hpp"
#include "syntune/tuner/tuning_spec.hpp"
#include "test_support.hpp"

using nlohmann::json;

namespace syntune {
namespace {

// The pendulum under another type name: the same dynamics, so the same closed loop.
PlantFactory renamed_pendulum() {
  PlantFactory f = Pendulum::factory();
  f.type = "user_pendulum";
  return f;
}

json pendulum_experiment(const std::string& type) {
  return {{"name", "pendulum"},
          {"plant", {{"type", type}, {"parameters", {{"b", 0.3}}}}},
          {"controller",
           {{"type", "fintsc"},
            {"c1", 5.0},
            {"c2", 5.0},
            {"alpha1", 1.3},
            {"nu_over_rho", 1.3},
            {"mu", {{"type", "manual"}, {"value", 0.05}}}}},
          {"scenario", {{"horizon", 2.0}, {"Ts", 0.001}}}};
}

TEST(PlantRegistry, AnExtendedCopyBuildsItsOwnPlantsAndTheBuiltinOneIsUnchanged) {
  PlantRegistry plants = PlantRegistry::builtin();
  plants.add(renamed_pendulum());
  EXPECT_TRUE(plants.contains("user_pendulum"));
  EXPECT_FALSE(PlantRegistry::builtin().contains("user_pendulum"));

  const Experiment mine = load_experiment(pendulum_experiment("user_pendulum"), "mine", plants);
  const Experiment builtin = load_experiment(pendulum_experiment("pendulum"), "builtin");
  const SimulationResult a = testing::run(mine, false), b = testing::run(builtin, false);
  ASSERT_EQ(a.channels.size(), 1u);
  EXPECT_EQ(a.end_time, b.end_time);
  EXPECT_EQ(a.channels[0].rmse_e, b.channels[0].rmse_e);  // bit for bit: the same dynamics
  EXPECT_EQ(mine.resolved["plant"]["parameters"], builtin.resolved["plant"]["parameters"]);

  try {
    (void)load_experiment(pendulum_experiment("user_pendulum"), "elsewhere.json");
    FAIL() << "the built-in registry built a plant it does not have";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("elsewhere.json: plant.type"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("user_pendulum"), std::string::npos) << e.what();
  }
}

TEST(PlantRegistry, RefusesATakenOrReservedNameAndAnIncompleteFactory) {
  PlantRegistry plants = PlantRegistry::builtin();
  EXPECT_THROW(plants.add(Pendulum::factory()), std::invalid_argument);
  PlantFactory expression = renamed_pendulum();
  expression.type = "expression";
  EXPECT_THROW(plants.add(expression), std::invalid_argument);
  PlantFactory unnamed = renamed_pendulum();
  unnamed.type.clear();
  EXPECT_THROW(plants.add(unnamed), std::invalid_argument);
  PlantFactory no_make = renamed_pendulum();
  no_make.make = nullptr;
  EXPECT_THROW(plants.add(no_make), std::invalid_argument);
  EXPECT_FALSE(plants.contains("user_pendulum"));
}

TEST(PlantRegistry, ATuningJobLoadsEveryScenarioWithItsRegistry) {
  auto plants = std::make_shared<PlantRegistry>(PlantRegistry::builtin());
  plants->add(renamed_pendulum());
  const json tuning = {
      {"syntune_tuning", 1},
      {"experiment", pendulum_experiment("user_pendulum")},
      {"parameters", {{{"path", "controller.c1"}, {"min", 1}, {"max", 10}}}},
      {"scenarios", {{{"name", "nominal"}}, {{"name", "heavy"}, {"mismatch", {{"m", 1.2}}}}}},
      {"holdout", {{{"name", "damped"}, {"mismatch", {{"b", 2.0}}}}}}};
  const tuner::TuningSpec spec = tuner::load_tuning(tuning, "tune.json", ".", plants);
  EXPECT_EQ(&spec.plant_registry(), plants.get());
  EXPECT_EQ(spec.load(spec.scenario_document(spec.holdout[0]), "damped").plant->type_name(),
            "pendulum");
  EXPECT_THROW((void)tuner::load_tuning(tuning, "tune.json", "."), InputError);
}

}  // namespace
}  // namespace syntune
