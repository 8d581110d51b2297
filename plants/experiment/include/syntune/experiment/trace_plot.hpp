#pragma once
// Plots of traces, drawn by gnuplot from a script that reads no file: each curve is an
// inline data block ($curveN << EOD) of numbers only, on the curve's line envelope
// (syntune/core/line_envelope.hpp), so no name from an input reaches the script as a
// column reference and gnuplot parses at most 4·kTracePlotBuckets points a curve, however
// long the trace.
//
//   std::ostringstream gp;
//   gp << trace_plot_preamble();
//   CurveBlocks blocks(gp);
//   gp << "plot " << blocks.add(trace, trace.column_values(ref)) << "with lines\n";
#include <cstddef>
#include <filesystem>
#include <ostream>
#include <span>
#include <string>
#include <vector>

#include "syntune/core/trace.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/csv.hpp"

namespace syntune {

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

/// A channel's measured output y = ref + e, one value per row of `trace`.
std::vector<double> trace_output(const Trace& trace, const ChannelColumns& channel);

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

/// The inline data blocks of one plot script, numbered $curve1, $curve2, ... in the order
/// they are added, so a plot command names a curve by its number only.
class CurveBlocks {
 public:
  explicit CurveBlocks(std::ostream& script) : script_(script) {}
  /// Writes the block of `values` (values[r] belongs to row r of `trace`; write_curve_block)
  /// and returns what a plot command names it by: "$curveN using 1:2 ".
  std::string add(const Trace& trace, std::span<const double> values);

 private:
  std::ostream& script_;
  int count_ = 0;
};

/// The PNG files a trace plot writes in `out_dir`: `tracking_names` (plot_file_names of the
/// outputs), then control.png, in that order.
std::vector<std::filesystem::path> trace_plot_pngs(const std::filesystem::path& out_dir,
                                                   const std::vector<std::string>& tracking_names);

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
