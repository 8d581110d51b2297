#pragma once
// A multi-objective tuning job: a tuning file with "objectives" (objective_spec.hpp). NSGA-II
// (nsga2_search.hpp, pagmo2) runs on the training scenarios with the job's budget and seed,
// then Nelder–Mead polishes the front's ends and knee with optimiser.front_polish of the
// budget; every front point is then run on the held-out scenarios. The output folder gets:
//
//   pareto.csv             the front: point, knee, each parameter (physical units), each
//                          objective on the training and on the held-out set,
//                          on_holdout_front, evaluation, generation, polish
//   gains.json             the knee's controller (a gains file simulate --gains reads)
//   gains_point_N.json     every front point's controller, N its row in pareto.csv (1-based)
//   tuned_experiment.json  the resolved base experiment with the knee's controller
//   base_experiment.json   the base experiment (patch applied)
//   evaluations.csv        every evaluation: sequence, generation, polish (0: NSGA-II, k: the
//                          k-th polish), parameters, objectives, feasible, rank, status (in
//                          the order they were asked for)
//   pareto.png             the front (pareto_plot.hpp), unless plots are off
//   summary.json           written last (pareto_summary.hpp, with the set's file list)
//
// Why NSGA-II: pagmo2's implementation evaluates a generation as one batch (both cores
// busy), keeps a population of mutually non-dominated points, and its crowding distance
// spreads the front; the archive of every evaluation is filtered again at the end, so a
// point found early and lost by the population is kept. The result is bit-identical for
// any thread count.
//
// Checkpoint (pareto_checkpoint.hpp): every completed evaluation, written to checkpoint.json
// every checkpoint_interval seconds and when the job stops early (Ctrl-C, the time limit),
// and removed when it completes. --resume DIR replays it: the same points are answered from
// memory, so the resumed job's archive, front and files are the uninterrupted job's. The MPI
// backend is refused.
#include <nlohmann/json.hpp>

#include "syntune/core/errors.hpp"

#include "syntune/tuner/pareto_summary.hpp"
#include "syntune/tuner/tuning_job.hpp"

namespace syntune::tuner {

struct ParetoJobResult {
  TuningOutcome outcome = TuningOutcome::completed;
  ParetoSummary summary;
  std::string report;    ///< summary.brief_report()
  nlohmann::json gains;  ///< the knee's gains document (gains.json); null without a front
};

/// @throws InputError at `where` unless the spec's budget pays for NSGA-II's first
/// population and one generation after the polish's share (nsga2_minimum_budget). The
/// loader does not check it, since --budget and a comparison's budget replace the file's:
/// whoever sets the final budget calls this, naming where the budget came from.
void check_pareto_budget(const TuningSpec& spec, const Location& where);

/// @throws InputError for a budget that cannot pay for two generations, a resume folder whose
/// checkpoint is missing, of another job or does not hold (read_pareto_checkpoint), or a
/// remote evaluator; std::runtime_error for unwritable output.
ParetoJobResult run_pareto_job(const TuningSpec& spec, const TuningJobOptions& options);

}  // namespace syntune::tuner
