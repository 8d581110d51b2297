#pragma once
// What a run leaves behind: trace.csv, metrics.json, a printed table, gnuplot PNGs. The
// files themselves are written atomically (syntune/io/atomic_file.hpp), so an interrupted
// or failed run never leaves a half-written file in place of a user's.
#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/core/simulator.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/csv.hpp"

namespace syntune {

/// The result as JSON: status, end time, reason, per-channel metrics (NaN → null),
/// events, and the experiment document that produced it.
nlohmann::json result_to_json(const Experiment& experiment, const SimulationResult& result);

/// A fixed-width table of the per-channel metrics, for the terminal.
std::string metrics_table(const Experiment& experiment, const SimulationResult& result);

/// CSV with a header row (Trace::csv_header: names quoted per RFC 4180 where needed);
/// each number the shortest text that reads back to the same double (std::to_chars).
std::string trace_to_csv(const Trace& trace);

/// The 0-based columns of one channel in a trace's header: reference, error, input.
struct ChannelColumns {
  std::size_t ref = 0, e = 0, input = 0;
};
/// Per channel of `shape`, its columns in `header` (the order Trace writes: t, the states,
/// then each channel's block), found by name as written, so no name ever reaches a plot
/// script as a column reference. @throws std::runtime_error naming `file` and the column.
std::vector<ChannelColumns> trace_channel_columns(const PlantShape& shape, const CsvHeader& header,
                                                  const std::filesystem::path& file);

/// The first lines of every trace plot script: CSV input, the PNG terminal, the look.
std::string trace_plot_preamble();

/// Renders tracking_<output>.png per channel and control.png from `trace_csv` into
/// `out_dir` with gnuplot (script kept as out_dir/plot.gnuplot); file names follow
/// plot_file_names. Returns the PNG paths. `trace_csv` must lie in `out_dir`; `header` is
/// its header record (csv_header_of the trace's columns, as the writer of the file knows
/// them). @throws std::invalid_argument if it does not lie there; std::runtime_error if a
/// channel's columns are missing, or gnuplot is missing or fails.
std::vector<std::filesystem::path> plot_run(const Experiment& experiment,
                                            const std::filesystem::path& trace_csv,
                                            const CsvHeader& header,
                                            const std::filesystem::path& out_dir);
/// The same, for a trace file written earlier: its header is read from the file.
std::vector<std::filesystem::path> plot_run(const Experiment& experiment,
                                            const std::filesystem::path& trace_csv,
                                            const std::filesystem::path& out_dir);

}  // namespace syntune
