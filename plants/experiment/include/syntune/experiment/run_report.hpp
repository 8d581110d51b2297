#pragma once
// What a run leaves behind: trace.csv, metrics.json, a printed table, gnuplot PNGs. The
// files themselves are written atomically (syntune/io/atomic_file.hpp), so an interrupted
// or failed run never leaves a half-written file in place of a user's.
#include <cstddef>
#include <filesystem>
#include <ostream>
#include <span>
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

/// A trace file as trace_to_csv writes it: the header record, then one number per field.
/// @throws std::runtime_error naming the file and the record if it cannot be read, is not
/// valid CSV, holds a field that is not a number or a record of another width, or has no
/// data row.
Trace read_trace_csv(const std::filesystem::path& path);

/// Buckets of a plotted curve's line envelope: about one per pixel column of the
/// 1000-pixel-wide PNG.
inline constexpr std::size_t kTracePlotBuckets = 1000;

/// Writes to `script` the inline data block `name` (e.g. "$curve1") of one curve:
/// "t,value" for the rows r of `trace` on the line envelope of `values` (values[r] belongs
/// to row r; syntune/core/line_envelope.hpp, kTracePlotBuckets buckets), each number the
/// shortest text that reads back to the same double. Only numbers reach the script, and
/// gnuplot parses at most 4·kTracePlotBuckets rows a curve whatever the trace's length.
/// @throws std::invalid_argument if values.size() != trace.row_count().
void write_curve_block(std::ostream& script, const std::string& name, const Trace& trace,
                       std::span<const double> values);

/// Renders tracking_<output>.png per channel (top: reference and y; bottom: the error e)
/// and control.png (one panel per input) from `trace` into `out_dir` with gnuplot; each
/// curve is an inline data block (write_curve_block), so the script (kept as
/// out_dir/plot.gnuplot) reads no file. File names follow plot_file_names. Returns the PNG
/// paths. Errors name the trace as out_dir/trace.csv (the file `simulate` writes beside the
/// plots). @throws std::runtime_error if the trace has no row or lacks a channel's columns,
/// or gnuplot is missing or fails.
std::vector<std::filesystem::path> plot_run(const Experiment& experiment, const Trace& trace,
                                            const std::filesystem::path& out_dir);
/// The same, for a trace file written earlier (read_trace_csv; errors name the file).
std::vector<std::filesystem::path> plot_run(const Experiment& experiment,
                                            const std::filesystem::path& trace_csv,
                                            const std::filesystem::path& out_dir);

}  // namespace syntune
