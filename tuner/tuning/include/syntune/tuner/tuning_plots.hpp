#pragma once
// The tuner's plots: the closed loop under the start and the tuned controller side by side,
// and how the best cost fell with the simulations spent. Like plot_run (trace_plot.hpp),
// the gnuplot scripts name only fixed files relative to the output folder, every title and
// label reaches them through gnuplot_string, and the data only as numbers of inline blocks.
#include <filesystem>
#include <vector>

#include "syntune/core/trace.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/tuner/tuning_summary.hpp"

namespace syntune::tuner {

/// Renders, from out_dir/trace_start.csv and out_dir/trace_tuned.csv (trace_to_csv of the
/// same experiment under the start and the tuned controller), per channel
/// tracking_<output>.png (top: reference and the output y = ref + e under both controllers;
/// bottom: both errors e) and control.png (each channel's applied input, start against
/// tuned, one panel per channel) into out_dir; file names follow plot_file_names. Each
/// curve reaches the script (kept as out_dir/tuning.gnuplot) as inline data on its line
/// envelope (syntune/core/line_envelope.hpp, 1000 buckets), so the script reads no file and
/// draws a long trace in a fraction of the time. Returns the PNG paths.
/// @throws std::runtime_error if a trace cannot be read or is not numeric CSV (read_trace_csv:
/// no blanks around a number), has no data row, the two headers differ or lack a channel's
/// columns, or gnuplot is missing or fails.
std::vector<std::filesystem::path> plot_tuned_against_start(const Experiment& experiment,
                                                            const std::filesystem::path& out_dir);
/// The same from two traces in memory (the tuning job's nominal runs; nothing is read
/// back). The same numbers give the same script as the files.
std::vector<std::filesystem::path> plot_tuned_against_start(const Experiment& experiment,
                                                            const std::filesystem::path& out_dir,
                                                            const Trace& start, const Trace& tuned);

/// Renders out_dir/convergence.png from out_dir/convergence.csv (RFC 4180, header
/// `search,label,simulations,best_cost`, in any column order): the best cost (log scale)
/// against the simulations, one step line with points per search, its legend the search's
/// label (that of its first row). Rows whose best cost is not positive and finite cannot be
/// drawn on the log axis and are left out. The numbers are copied into the script
/// (out_dir/convergence.gnuplot) as inline data, so gnuplot never parses the labels.
/// Returns the PNG path.
/// @throws std::runtime_error if the file cannot be read, is not valid CSV, lacks a column,
/// holds a search that is not an integer, simulations that are not a count (finite, ≥ 0) or
/// a best cost that is not a number, has no row to draw, or gnuplot is missing or fails.
std::filesystem::path plot_convergence(const std::filesystem::path& out_dir);

/// The same plot from a tuning job's convergence log (TuningSummary::convergence), as the
/// job draws it: no file is read back.
/// @throws std::runtime_error if no point has a positive finite best cost, or gnuplot is
/// missing or fails.
std::filesystem::path plot_convergence(const std::filesystem::path& out_dir,
                                       const std::vector<tuner::ConvergencePoint>& points);

}  // namespace syntune::tuner
