// Tunes FINTSC on a plant written in C++ (dc_motor.hpp) with syntune's whole tuning pipeline
// (scenarios with a held-out set, pruning, the portfolio of NLopt searches, the Ceres polish,
// the checkpoint, the gains file and the plots), from an installed syntune:
//
//   1. register the plant beside the built-in ones (a PlantRegistry is a plain value);
//   2. describe the experiment and the tuning job (here as JSON values built in C++);
//   3. run the tuning job;
//   4. replay the exported gains through the library: the same cost, bit for bit.
//
// Usage: tune_dc_motor [OUTPUT_FOLDER]. Exit 0 when the tuned cost beats the start and both
// replays agree with the gains file; 1 otherwise, saying which check failed.
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <memory>

#include "dc_motor.hpp"
#include "syntune/core/simulator.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/gains_file.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"

using nlohmann::json;
namespace tuner = syntune::tuner;

namespace {

// The closed loop: FINTSC with a manual µ tracks a 0.5 Hz sine of 1 rad with the torque
// limited to ±1 N·m; the paper-style gains below are a plausible but untuned start.
json dc_motor_experiment() {
  return {{"syntune_experiment", 1},
          {"name", "dc-motor-fintsc"},
          {"plant",
           {{"type", "dc_motor"},
            {"parameters", {{"J", 0.01}, {"b", 0.02}, {"tau_c", 0.05}, {"omega_s", 0.05}}},
            {"initial_state", {0.3, 0.0}},
            {"limits", {{"input_min", -1.0}, {"input_max", 1.0}}}}},
          {"controller",
           {{"type", "fintsc"},
            {"c1", 2.0},
            {"c2", 2.0},
            {"alpha1", 1.5},
            {"nu_over_rho", 1.5},
            {"mu", {{"type", "manual"}, {"value", 0.05}}}}},
          {"scenario",
           {{"horizon", 4.0},
            {"Ts", 0.001},
            {"reference", {{"sines", {{{"amplitude", 1.0}, {"frequency", 0.5}}}}}}}}};
}

// Four gains, a nominal training scenario, a held-out one with a heavier load and more
// friction; the cost is RMSE(e) of θ.
json dc_motor_tuning() {
  return {{"syntune_tuning", 1},
          {"name", "dc-motor-fintsc"},
          {"experiment", dc_motor_experiment()},
          {"parameters",
           {{{"path", "controller.c1"}, {"min", 0.0}, {"max", 20.0}},
            {{"path", "controller.c2"}, {"min", 0.1}, {"max", 50.0}},
            {{"path", "controller.alpha1"}, {"min", 1.01}, {"max", 1.99}},
            {{"path", "controller.mu.value"}, {"min", 1e-3}, {"max", 1.0}, {"scale", "log"}}}},
          {"scenarios", {{{"name", "nominal"}}}},
          {"holdout", {{{"name", "heavy"}, {"mismatch", {{"J", 1.3}, {"tau_c", 1.5}}}}}},
          {"cost", {{"channels", {{"rmse_e", 1}}}}},
          {"optimiser", {{"budget", 120}, {"seed", 1}}}};
}

bool check(bool ok, const char* what) {
  std::cout << (ok ? "check passed: " : "CHECK FAILED: ") << what << "\n";
  return ok;
}

}  // namespace

int main(int argc, char** argv) {
  const std::filesystem::path out = argc > 1 ? argv[1] : "out";
  try {
    // 1. the built-in plants and ours
    auto plants = std::make_shared<syntune::PlantRegistry>(syntune::PlantRegistry::builtin());
    plants->add(example::DcMotor::factory());

    // 2-3. the tuning job, as `syntune tune` runs it
    const tuner::TuningSpec spec = tuner::load_tuning(dc_motor_tuning(), "dc_motor", ".", plants);
    tuner::TuningJobOptions options;
    options.out_dir = out;
    const tuner::TuningJobResult result = tuner::run_tuning_job(spec, options);
    std::cout << result.report;

    // 4. the exported gains, replayed
    const json gains = syntune::read_json_file(out / "gains.json");
    std::vector<double> values;
    for (const json& p : gains.at("parameters")) values.push_back(p.at("value").get<double>());
    const double exported = gains.at("cost").at("training").get<double>();
    const double start = gains.at("cost").at("start_training").get<double>();

    double replayed = 0.0;  // (a) the values through the tuning objective
    (void)tuner::ExperimentObjective(spec, spec.scenarios).report(values, &replayed);

    // (b) the gains' controller section in the experiment, simulated as `simulate` does
    const json document = tuner::apply_gains(spec.scenario_document(spec.scenarios.front()),
                                             spec.base_source, gains, "gains.json", *plants);
    const syntune::Experiment replay = syntune::load_experiment(document, "replay", *plants);
    const syntune::SimulationResult run =
        syntune::simulate(replay.closed_loop(), replay.scenario, replay.run_options);
    const double simulated = spec.cost.scenario_cost(run, replay.scenario.horizon);

    std::printf("training cost: start %.17g, tuned %.17g, replayed %.17g and %.17g\n", start,
                exported, replayed, simulated);
    bool ok = check(exported < start, "the tuned cost beats the start");
    ok &= check(replayed == exported, "the objective replays the gains' cost bit for bit");
    ok &= check(simulated == exported, "the simulated gains file gives the same cost bit for bit");
    return ok ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "tune_dc_motor: " << e.what() << "\n";
    return 1;
  }
}
