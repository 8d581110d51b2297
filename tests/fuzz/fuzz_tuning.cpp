// libFuzzer target: tuning files (parse_json, then tuner::load_tuning).
//
// Relative paths ("experiment": "fintsc.json", "warm_start") resolve against a copy of
// experiments/robot2dof/ (with its sibling folders) in the build folder, so the seed
// tune_fintsc.json loads its real base experiment. Beside each experiment there,
// gains_<name>.json holds its controller section as a gains file, so warm starts load too.
// Bad input must be an InputError naming the tuning file; any other exception escaping,
// a crash, a sanitizer report or a hang is a finding. An accepted tuning file must also give
// loadable experiments for its start values and for every scenario.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace {

// A rejection must say where: its message names the input ("fuzz_tuning.json"), as every
// InputError names its file (and key). SYNTUNE_FUZZ_VERBOSE=1 prints each rejection, to
// check that the seeds load.
void rejected(const syntune::InputError& e) {
  static const bool verbose = std::getenv("SYNTUNE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
  if (std::string(e.what()).find("fuzz_tuning.json") == std::string::npos) {
    std::fprintf(stderr, "fuzz_tuning: an InputError that does not name the input: %s\n", e.what());
    std::abort();
  }
}

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_tuning: %s: %s\n", what, detail.c_str());
  std::abort();
}

// The JSON files of experiments/, copied to SYNTUNE_FUZZ_WORK_DIR, plus the gains files.
std::filesystem::path make_directory() {
  namespace fs = std::filesystem;
  const fs::path source = fs::path(SYNTUNE_SOURCE_DIR) / "experiments";
  const fs::path work = SYNTUNE_FUZZ_WORK_DIR;
  fs::remove_all(work);
  for (const fs::directory_entry& e : fs::recursive_directory_iterator(source)) {
    if (!e.is_regular_file() || e.path().extension() != ".json") continue;
    const fs::path to = work / fs::relative(e.path(), source);
    fs::create_directories(to.parent_path());
    fs::copy_file(e.path(), to);
  }
  for (const fs::directory_entry& e : fs::directory_iterator(work / "robot2dof")) {
    const std::string stem = e.path().stem().string();
    if (stem.rfind("tune_", 0) == 0 || stem.rfind("gains_", 0) == 0) continue;
    try {
      const syntune::Experiment ex =
          syntune::load_experiment(syntune::read_json_file(e.path()), stem);
      const nlohmann::json gains = {{"syntune_gains", 1},
                                    {"plant_type", ex.resolved["plant"]["type"]},
                                    {"controller_type", ex.resolved["controller"]["type"]},
                                    {"channels", ex.plant->channel_count()},
                                    {"controller", ex.resolved["controller"]}};
      std::ofstream(work / "robot2dof" / ("gains_" + stem + ".json")) << gains.dump(2);
    } catch (const syntune::InputError&) {
      // not an experiment (or one another change broke): no gains file for it
    }
  }
  return work / "robot2dof";
}

const std::filesystem::path& directory() {
  static const std::filesystem::path d = make_directory();
  return d;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  syntune::tuner::TuningSpec spec;
  try {
    const nlohmann::json doc = syntune::parse_json(text, "fuzz_tuning.json");
    spec = syntune::tuner::load_tuning(doc, "fuzz_tuning.json", directory());
  } catch (const syntune::InputError& e) {
    rejected(e);
    return 0;  // rejected, as it should be
  }
  try {
    (void)syntune::load_experiment(spec.experiment_with(spec.space.start_values()), "start");
    for (const auto* list : {&spec.scenarios, &spec.holdout}) {
      for (const syntune::tuner::ScenarioSpec& s : *list) {
        (void)syntune::load_experiment(spec.scenario_document(s), "scenario " + s.name);
      }
    }
  } catch (const syntune::InputError& e) {
    finding("an accepted tuning file gives an experiment the loader refuses", e.what());
  }
  return 0;
}
