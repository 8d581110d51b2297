#pragma once
// pareto.png: a Pareto job's front, objective 1 (x) against objective 2 (y): every feasible
// evaluation (grey), the training front (green line), the front points' held-out values
// (orange), the start (black cross) and the knee (red circle). A third objective is in
// pareto.csv, not on the plot. As the other plots (tuning_plots.hpp), the numbers are inline
// data in out_dir/pareto.gnuplot and every label reaches gnuplot through gnuplot_string.
#include <filesystem>
#include <vector>

#include "syntune/optimisers/pareto_front.hpp"
#include "syntune/tuner/pareto_summary.hpp"

namespace syntune::tuner {

/// @throws std::runtime_error if the front is empty, or gnuplot is missing or fails.
std::filesystem::path plot_pareto_front(const std::filesystem::path& out_dir,
                                        const ParetoSummary& summary,
                                        const std::vector<optimisers::ObjectiveVector>& feasible);

}  // namespace syntune::tuner
