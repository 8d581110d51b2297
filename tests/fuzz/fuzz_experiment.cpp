// libFuzzer target: experiment files (parse_json, then load_experiment).
//
// Bad input must be an InputError whose message names the file. Anything else is a
// finding: another exception type escaping (std::terminate), an InputError that does not
// say where, a crash, a sanitizer report or a hang. Two promises of the
// loader are checked on every accepted document:
//  - its resolved form (`syntune resolve`) loads again;
//  - the experiment simulates for a few samples without crashing (a diverged run is an
//    outcome, not an error).
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/json_reader.hpp"

namespace {

// A rejection must say where: its message names the input ("fuzz.json"), as every
// InputError names its file (and key). SYNTUNE_FUZZ_VERBOSE=1 prints each rejection, to
// check that the seeds load.
void rejected(const syntune::InputError& e) {
  static const bool verbose = std::getenv("SYNTUNE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
  if (std::string(e.what()).find("fuzz.json") == std::string::npos) {
    std::fprintf(stderr, "fuzz_experiment: an InputError that does not name the input: %s\n",
                 e.what());
    std::abort();
  }
}

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_experiment: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  syntune::Experiment ex;
  try {
    const nlohmann::json doc = syntune::parse_json(text, "fuzz.json");
    ex = syntune::load_experiment(doc, "fuzz.json");
  } catch (const syntune::InputError& e) {
    rejected(e);
    return 0;  // rejected, as it should be
  }
  try {
    (void)syntune::load_experiment(ex.resolved, "fuzz.json (resolved)");
  } catch (const syntune::InputError& e) {
    finding("the resolved document of an accepted experiment is refused", e.what());
  }
  // A few samples, with the integrator's work per sample bounded (the loader accepts
  // up to 10^6 RK4 sub-steps per sample, which is slow but not a bug).
  syntune::Scenario s = ex.scenario;
  s.horizon = std::min(s.horizon, 8.0 * s.Ts);
  s.integrator.substeps = std::min(s.integrator.substeps, 4);
  s.integrator.dormand_prince.max_steps = std::min(s.integrator.dormand_prince.max_steps, 2000L);
  syntune::RunOptions options = ex.run_options;
  options.record_trace = true;
  try {
    (void)syntune::simulate(ex.closed_loop(), s, options);
  } catch (const syntune::InputError& e) {
    finding("simulate refuses an accepted experiment", e.what());
  }
  return 0;
}
