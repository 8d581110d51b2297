// libFuzzer target: gains files (parse_json, tuner::validate_gains, tuner::apply_gains,
// then load_experiment on the result, as `syntune simulate BASE.json --gains` does).
//
// The base experiment is the one of experiments/ whose plant and controller types the
// gains name, when there is one (so the gains' controller section reaches the loader),
// else the embedded default (so the mismatch checks run). Bad input must be an
// InputError naming the gains file; any other exception escaping, a crash, a sanitizer
// report or a hang is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/tuner/gains_file.hpp"

namespace {

// A rejection must say where: its message names the input ("fuzz_gains.json"), as every
// InputError names its file (and key). SYNTUNE_FUZZ_VERBOSE=1 prints each rejection, to
// check that the seeds load.
void rejected(const syntune::InputError& e) {
  static const bool verbose = std::getenv("SYNTUNE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
  if (std::string(e.what()).find("fuzz_gains.json") == std::string::npos) {
    std::fprintf(stderr, "fuzz_gains: an InputError that does not name the input: %s\n", e.what());
    std::abort();
  }
}

struct Base {
  std::string source;
  nlohmann::json document;
  std::string plant_type, controller_type;
};

std::vector<Base> load_bases() {
  std::vector<Base> out;
  const std::filesystem::path root = std::filesystem::path(SYNTUNE_SOURCE_DIR) / "experiments";
  for (const char* name :
       {"robot2dof/fintsc.json", "robot2dof/ntsmc.json", "robot2dof/synergetic.json",
        "hydraulic/afintsc.json", "hydraulic/ntsmc.json", "user_plants/chain3_fintsc.json",
        "user_plants/duffing_afintsc.json"}) {
    try {
      const nlohmann::json doc = syntune::read_json_file(root / name);
      const syntune::Experiment ex = syntune::load_experiment(doc, name);
      out.push_back({name, doc, ex.resolved["plant"]["type"].get<std::string>(),
                     ex.resolved["controller"]["type"].get<std::string>()});
    } catch (const syntune::InputError&) {
      // a seed another change broke: the default below still serves
    }
  }
  const nlohmann::json doc = nlohmann::json::parse(syntune::default_experiment_json());
  out.push_back({"default", doc, "robot2dof", "fintsc"});
  return out;
}

const Base& base_for(const nlohmann::json& gains) {
  static const std::vector<Base> bases = load_bases();
  if (gains.is_object()) {
    const auto p = gains.find("plant_type"), c = gains.find("controller_type");
    for (const Base& b : bases) {
      if (p != gains.end() && c != gains.end() && *p == b.plant_type && *c == b.controller_type)
        return b;
    }
  }
  return bases.back();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json gains = syntune::parse_json(text, "fuzz_gains.json");
    syntune::tuner::validate_gains(gains, "fuzz_gains.json");
    const Base& base = base_for(gains);
    const nlohmann::json applied =
        syntune::tuner::apply_gains(base.document, base.source, gains, "fuzz_gains.json");
    (void)syntune::load_experiment(applied, base.source + " with fuzz_gains.json");
  } catch (const syntune::InputError& e) {
    rejected(e);
    // rejected, as it should be
  }
  return 0;
}
