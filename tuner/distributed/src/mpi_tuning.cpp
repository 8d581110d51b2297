#include "syntune/distributed/mpi_tuning.hpp"

#include <mpi.h>

#include <cstring>
#include <stdexcept>
#include <string>
#include <vector>

#include "syntune/distributed/mpi_objective.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/tuning_job.hpp"

namespace syntune::distributed {

using nlohmann::json;

namespace {

constexpr int kReportSize = 256;  // a worker's report: its hash, or why it has none

// The document, or "" for no job; every rank calls it (rank 0 sends, the others receive).
std::string broadcast_text(std::string text) {
  long long size = static_cast<long long>(text.size());
  MPI_Bcast(&size, 1, MPI_LONG_LONG, 0, MPI_COMM_WORLD);
  text.resize(static_cast<std::size_t>(size));
  if (size > 0) MPI_Bcast(text.data(), static_cast<int>(size), MPI_CHAR, 0, MPI_COMM_WORLD);
  return text;
}

int broadcast_go(int go) {
  MPI_Bcast(&go, 1, MPI_INT, 0, MPI_COMM_WORLD);
  return go;
}

}  // namespace

json tuning_problem_document(const tuner::TuningSpec& spec) {
  json doc = spec.document;
  doc["experiment"] = spec.base;  // the patch is already applied
  doc.erase("experiment_patch");
  doc.erase("warm_start");  // the start is rank 0's business
  return doc;
}

void share_tuning_problem(const MpiRuntime& mpi, const tuner::TuningSpec& spec) {
  if (mpi.size() == 1) return;
  (void)broadcast_text(tuning_problem_document(spec).dump());
  const std::string expected = tuner::tuning_objective_hash(spec);
  std::vector<char> reports(static_cast<std::size_t>(mpi.size()) * kReportSize, '\0');
  std::vector<char> mine(kReportSize, '\0');
  MPI_Gather(mine.data(), kReportSize, MPI_CHAR, reports.data(), kReportSize, MPI_CHAR, 0,
             MPI_COMM_WORLD);
  for (int r = 1; r < mpi.size(); ++r) {
    const char* report = reports.data() + static_cast<std::size_t>(r) * kReportSize;
    const std::string got(report, strnlen(report, kReportSize));
    if (got != expected) {
      broadcast_go(0);
      throw std::runtime_error(
          "MPI rank " + std::to_string(r) +
          (got.size() == expected.size()
               ? " rebuilt another objective (hash " + got + ", rank 0 " + expected + ")"
               : " could not rebuild the tuning problem: " + got));
    }
  }
  broadcast_go(1);
}

void cancel_tuning_problem(const MpiRuntime& mpi) {
  if (mpi.size() > 1) (void)broadcast_text("");
}

int serve_tuning_problem(const MpiRuntime& mpi) {
  const std::string text = broadcast_text("");
  if (text.empty()) return 0;  // no job: rank 0 says why, and its exit status is the job's
  std::string report;
  std::optional<tuner::TuningSpec> spec;
  try {
    spec = tuner::load_tuning(json::parse(text), "the problem rank 0 sent", ".");
    report = tuner::tuning_objective_hash(*spec);
  } catch (const std::exception& e) {
    report = e.what();
  }
  std::vector<char> mine(kReportSize, '\0');
  std::memcpy(mine.data(), report.data(), std::min<std::size_t>(report.size(), kReportSize - 1));
  MPI_Gather(mine.data(), kReportSize, MPI_CHAR, nullptr, kReportSize, MPI_CHAR, 0, MPI_COMM_WORLD);
  if (!broadcast_go(0) || !spec) return 0;  // rank 0 reports the rank that failed
  const tuner::ExperimentObjective training(*spec, spec->scenarios);
  serve_evaluations(mpi, training);
  return 0;
}

}  // namespace syntune::distributed
