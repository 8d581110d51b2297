#pragma once
// A comparison of fronts: a comparison file (comparison.hpp) with "pareto": every variant,
// seed 1..K, runs as a Pareto job (pareto_job.hpp) with the comparison's two objectives,
// budget and held-out scenarios, into runs/<variant>/seed<k>/. Then, on the held-out set:
//
//   front F_v,k     the front points of variant v, seed k, that stay feasible and
//                   non-dominated on the held-out set (their held-out values)
//   at level r      t_v,k(r) = min { f_1 : f ∈ F_v,k, f_2 ≤ r }   (+inf: no point that
//                   smooth), read off the front exactly, no interpolation
//   per variant     the median, min and max of t_v,k(r) over the seeds
//   verdict at r    the variant with the lowest median; "clear" when its worst seed beats
//                   every seed of every other variant (the noise here is the seed: the
//                   tuning's own randomness), "by median only" when the seed ranges
//                   overlap, "tie" when the two lowest medians differ by less than 0.1 %
//   levels          the file's, or level_count levels evenly spaced over the f_2 range
//                   every variant's median seed reaches (from the largest over variants
//                   of the median over seeds of a front's smallest f_2, to the smallest
//                   of the medians of its largest); repeated values are dropped
//   hypervolume     of each F_v,k, all with one reference point: the objectives' given
//                   `reference`, else per objective the maximum over every front and
//                   untuned point plus 10 % of the range
//
// Untuned variants add their start's held-out point as a one-point front. The jobs run
// one after another, each bit-identical for any thread count, so the tables are too.
#include <cstdint>
#include <string>
#include <vector>

#include "syntune/optimisers/pareto_front.hpp"
#include "syntune/studies/comparison.hpp"

namespace syntune::studies {

struct FrontRun {
  std::size_t variant = 0;
  std::uint64_t seed = 0;  ///< 0: the untuned start
  std::vector<optimisers::ObjectiveVector> holdout_front;
  double hypervolume = 0.0;  ///< with the comparison's reference
  long simulations = 0;
  std::string folder;  ///< relative to the output folder (empty: untuned)
};

struct LevelVerdict {
  double level = 0.0;
  std::vector<ComparisonStat> tracking;  ///< per variant (tuned runs), over the seeds
  std::size_t best = 0;
  bool has_best = true;  ///< false when no variant reaches the level
  std::string verdict;   ///< "clear", "by median only", "tie", "no variant reaches it"
};

struct ParetoComparison {
  std::string name;
  std::vector<std::string> objectives;  ///< the two names
  std::vector<std::string> variants;
  int seeds = 0;
  long budget = 0;
  std::vector<FrontRun> runs;
  optimisers::ObjectiveVector reference;
  bool reference_given = false;             ///< the objectives' "reference" (else from the fronts)
  std::vector<ComparisonStat> hypervolume;  ///< per variant, over the seeds
  std::vector<LevelVerdict> levels;
  bool levels_given = false;
  bool smoke = false;  ///< smoke mode: a check that the comparison runs, not a result
  bool interrupted = false;
  double seconds = 0.0;
  std::vector<std::string> notes;
};

/// t(r) of one front (the definition above).
double objective_at_level(const std::vector<optimisers::ObjectiveVector>& front, double level);

/// @throws InputError for bad input; std::runtime_error for an unwritable output folder.
ParetoComparison run_pareto_comparison(const ComparisonSpec& spec,
                                       const ComparisonOptions& options);

/// The printed report: the hypervolumes, the table at equal levels and the verdicts.
std::string pareto_comparison_text(const ParetoComparison& c);

}  // namespace syntune::studies
