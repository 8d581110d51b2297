// libFuzzer target: checkpoints (read_checkpoint, what `syntune tune --resume` trusts).
//
// The job is the shipped tune_fintsc.json on a 0.2 s horizon, so that the one simulation
// read_checkpoint spends on the entry a checkpoint claims as best stays cheap. The input
// is either a whole checkpoint document or, to reach the entries, their list alone, which
// is wrapped with this job's identity. A checkpoint is data from outside: a bad one must be
// an InputError naming checkpoint.json; an accepted one must hold only points of the
// search box, finite non-negative costs and known statuses. Any other exception, a crash, a
// sanitizer report or a hang is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include <unistd.h>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/tuner/checkpoint.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_checkpoint: %s: %s\n", what, detail.c_str());
  std::abort();
}

struct Job {
  syntune::tuner::TuningSpec spec;
  json identity;
  fs::path dir;
};

const Job& job() {
  static const Job j = [] {
    const fs::path robot = fs::path(SYNTUNE_SOURCE_DIR) / "experiments" / "robot2dof";
    json doc = syntune::read_json_file(robot / "tune_fintsc.json");
    doc["experiment_patch"]["scenario"]["horizon"] = 0.2;
    Job out{syntune::tuner::load_tuning(doc, "tune_fintsc.json", robot), json(), fs::path()};
    out.identity = syntune::tuner::tuning_job_identity(out.spec);
    out.dir = fs::temp_directory_path() / ("syntune_fuzz_checkpoint_" + std::to_string(::getpid()));
    fs::create_directories(out.dir);
    return out;
  }();
  return j;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const Job& j = job();
  const std::string text(reinterpret_cast<const char*>(data), size);
  json doc;
  try {
    doc = syntune::parse_json(text, "input");
  } catch (const syntune::InputError&) {
    doc = text;  // not JSON: written as it came, for the reader to refuse
  }
  {
    std::ofstream f(j.dir / "checkpoint.json", std::ios::binary | std::ios::trunc);
    if (doc.is_array()) {
      f << json{{"syntune_checkpoint", 1}, {"job", j.identity}, {"evaluations", doc}}.dump();
    } else {
      f << text;
    }
  }
  static const syntune::tuner::ExperimentObjective objective(j.spec, j.spec.scenarios);
  try {
    const std::vector<syntune::tuner::Trial> trials =
        syntune::tuner::read_checkpoint(j.dir, j.identity, objective);
    const syntune::optimisers::Box& box = objective.box();
    for (const syntune::tuner::Trial& t : trials) {
      if (t.z.size() != box.size()) finding("an accepted entry of the wrong size", text);
      for (std::size_t i = 0; i < t.z.size(); ++i) {
        if (!(t.z[i] >= box.lower[i] && t.z[i] <= box.upper[i])) {
          finding("an accepted point outside the box", text);
        }
      }
      if (!std::isfinite(t.evaluation.cost) || t.evaluation.cost < 0) {
        finding("an accepted cost that is not finite and >= 0", text);
      }
    }
  } catch (const syntune::InputError& e) {
    if (std::string(e.what()).find("checkpoint.json") == std::string::npos) {
      finding("an InputError that does not name checkpoint.json", e.what());
    }
  }
  return 0;
}
