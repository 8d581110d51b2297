#include "syntune/distributed/mpi_tuning.hpp"

#include <mpi.h>

#include <algorithm>
#include <atomic>
#include <cstring>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "syntune/distributed/mpi_objective.hpp"
#include "syntune/optimisers/vector_through_residuals.hpp"
#include "syntune/tuner/cost_scaling.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/pareto_objective.hpp"

namespace syntune::distributed {

using nlohmann::json;

namespace {

constexpr int kReportSize = 256;  // a worker's report: its hash, or why it has none

// The document, or "" for no further job; every rank calls it (rank 0 sends).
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

// Rank 0: sends the problem, gathers every worker's hash, and tells them whether to serve.
// What a worker receives: the problem document and the warm start's values, which make
// their log-scaled coordinates exact (ParameterSpace::add_exact_point) on every rank.
std::string problem_message(const tuner::TuningSpec& spec) {
  const json warm = spec.warm_start ? json(*spec.warm_start) : json(nullptr);
  return json{{"problem", tuning_problem_document(spec)}, {"warm_start", warm}}.dump();
}

void share_tuning_problem(const MpiRuntime& mpi, const tuner::TuningSpec& spec) {
  // everything that can throw comes before the first collective call
  const std::string expected = tuner::tuning_objective_hash(spec);
  (void)broadcast_text(problem_message(spec));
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

}  // namespace

json tuning_problem_document(const tuner::TuningSpec& spec) {
  json doc = spec.document;
  doc["experiment"] = spec.base;  // the patch is already applied
  doc.erase("experiment_patch");
  doc.erase("warm_start");  // the start is rank 0's business
  return doc;
}

MpiTuningSession::MpiTuningSession(const MpiRuntime& mpi) : mpi_(mpi) {
  if (mpi.rank() != 0) throw std::logic_error("MpiTuningSession runs on rank 0 only");
}

MpiTuningSession::~MpiTuningSession() {
  if (mpi_.size() > 1) (void)broadcast_text("");
}

tuner::EvaluatorFactory MpiTuningSession::evaluators() {
  return [this](const tuner::TuningSpec& spec, const optimisers::Objective& training,
                const tuner::SimulationInterrupt& interrupt)
             -> std::shared_ptr<const optimisers::Objective> {
    if (workers() == 0) return nullptr;  // the job's own objective, here
    share_tuning_problem(mpi_, spec);
    // when the job lets it go: its figures join the session's, then the workers are freed
    return std::shared_ptr<const MpiObjective>(
        new MpiObjective(mpi_, training, interrupt.stop, interrupt.deadline),
        [this](const MpiObjective* remote) {
          {
            const std::lock_guard lock(mutex_);
            dispatched_ += remote->dispatched();
            busy_seconds_ += remote->busy_seconds();
          }
          delete remote;
        });
  };
}

long MpiTuningSession::dispatched() const {
  const std::lock_guard lock(mutex_);
  return dispatched_;
}

double MpiTuningSession::utilisation() const {
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started_).count();
  const std::lock_guard lock(mutex_);
  return workers() > 0 && elapsed > 0 ? busy_seconds_ / (workers() * elapsed) : 0.0;
}

int serve_tuning_problems(const MpiRuntime& mpi) {
  for (;;) {
    const std::string text = broadcast_text("");
    if (text.empty()) return 0;  // the session ended
    std::string report;
    std::optional<tuner::TuningSpec> spec;
    // a tuning job's objective, or a Pareto job's carried as residuals (as rank 0 asks)
    std::unique_ptr<tuner::ExperimentObjective> scalar;
    std::unique_ptr<tuner::ParetoObjective> pareto;
    std::unique_ptr<optimisers::VectorThroughResiduals> carried;
    const optimisers::Objective* training = nullptr;
    try {
      const json message = json::parse(text);
      spec = tuner::load_tuning(message.at("problem"), "the problem rank 0 sent", ".");
      if (!message.at("warm_start").is_null()) {
        spec->warm_start = message.at("warm_start").get<std::vector<double>>();
        spec->space.add_exact_point(*spec->warm_start);
      }
      report = tuner::tuning_objective_hash(*spec);
      if (spec->objectives.empty()) {
        (void)tuner::normalise_cost_at_start(*spec);  // as rank 0's job does: the same weights
        scalar = std::make_unique<tuner::ExperimentObjective>(*spec, spec->scenarios);
        training = scalar.get();
      } else {  // run_pareto_job: no normalisation
        pareto = std::make_unique<tuner::ParetoObjective>(*spec, spec->scenarios);
        carried = std::make_unique<optimisers::VectorThroughResiduals>(*pareto);
        training = carried.get();
      }
    } catch (const std::exception& e) {
      report = e.what();
      training = nullptr;
    }
    std::vector<char> mine(kReportSize, '\0');
    std::memcpy(mine.data(), report.data(), std::min<std::size_t>(report.size(), kReportSize - 1));
    MPI_Gather(mine.data(), kReportSize, MPI_CHAR, nullptr, kReportSize, MPI_CHAR, 0,
               MPI_COMM_WORLD);
    if (!broadcast_go(0) || !training) continue;  // rank 0 reports it; the session goes on or ends
    // rank 0 cancels the items in flight when its job's stop or deadline fires
    std::atomic<bool> cancelled{false};
    if (scalar) scalar->interrupt_with({&cancelled, std::nullopt});
    if (pareto) pareto->interrupt_with({&cancelled, std::nullopt});
    serve_evaluations(mpi, *training, &cancelled);
  }
}

}  // namespace syntune::distributed
