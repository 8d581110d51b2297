#pragma once
// What a run leaves behind: trace.csv, metrics.json, a printed table, gnuplot PNGs.
// Files are written atomically (a temporary file renamed over the target), so an
// interrupted or failed run never leaves a half-written file in place of a user's.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/core/simulator.hpp"
#include "syntune/experiment/experiment.hpp"

namespace syntune {

/// The result as JSON: status, end time, reason, per-channel metrics (NaN → null),
/// events, and the experiment document that produced it.
nlohmann::json result_to_json(const Experiment& experiment, const SimulationResult& result);

/// A fixed-width table of the per-channel metrics, for the terminal.
std::string metrics_table(const Experiment& experiment, const SimulationResult& result);

/// CSV with a header row (Trace::csv_header: names quoted per RFC 4180 where needed);
/// numbers with 17 significant digits (round-trip exact).
std::string trace_to_csv(const Trace& trace);

/// The first record of a CSV file, parsed per RFC 4180 (quoted fields may hold commas,
/// doubled quotes and line breaks), and the physical lines it spans.
/// @throws std::runtime_error if the file cannot be read or the record is malformed.
struct CsvHeader {
  std::vector<std::string> fields;
  int lines = 0;
};
CsvHeader read_csv_header(const std::filesystem::path& path);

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

/// Writes `content` to `path` through a temporary file in the same folder (created
/// exclusively, written, fsync'ed, renamed over `path`). On every failure the temporary
/// file is removed and `path` keeps its old content.
/// @throws std::runtime_error if the folder is not writable or a write, the sync or the
/// rename fails.
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

/// FNV-1a, 64 bits, of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
std::uint64_t fnv1a64(std::string_view bytes);
/// The same as 16 lower-case hex digits, e.g. "af63dc4c8601ec8c" for "a".
std::string fnv1a64_hex(std::string_view bytes);

/// {"file": file_name, "bytes": size, "fnv1a64": hex} of a file's exact content: what
/// metrics.json records of the trace.csv written with it, so that a reader can tell
/// the two belong together (same size, same hash) and that both were written in full.
nlohmann::json file_fingerprint(const std::string& file_name, std::string_view bytes);

// --- gnuplot -------------------------------------------------------------------------
// No user text is ever part of gnuplot's command language. A script refers to files only
// by fixed or plot_file_names() names relative to its own folder, gnuplot runs with that
// folder as working directory, and every title and label goes through gnuplot_string.

/// A gnuplot single-quoted string literal holding `s` as plain text. Inside single quotes
/// gnuplot expands no backslash escapes, no `backquote` commands and no @macros, and ''
/// is the only escape; so each ' is doubled, and line breaks and other control characters
/// (which would end the command) become spaces. Use it with noenhanced text.
std::string gnuplot_string(const std::string& s);

/// File names prefix + name + suffix for `names` (one per channel or input) when a name
/// is 1 to 64 characters from [A-Za-z0-9_.+-]; prefix + number (1-based) + suffix for any
/// other name, and for all of them if two names would coincide. Never a path separator.
std::vector<std::string> plot_file_names(const std::string& prefix,
                                         const std::vector<std::string>& names,
                                         const std::string& suffix);

/// Writes `script` to `script_path` and runs `gnuplot -d <file name>` (no init files) in
/// the script's folder, as a child process with an argument vector (no shell). The script
/// must name its data and output files relative to that folder.
/// @throws std::runtime_error if gnuplot is missing or fails.
void run_gnuplot(const std::filesystem::path& script_path, const std::string& script);

/// Renders tracking_<output>.png per channel and control.png from `trace_csv` into
/// `out_dir` with gnuplot (script kept as out_dir/plot.gnuplot); file names follow
/// plot_file_names. Returns the PNG paths. `trace_csv` must lie in `out_dir`.
/// @throws std::invalid_argument if it does not; std::runtime_error if gnuplot is missing
/// or fails.
std::vector<std::filesystem::path> plot_run(const Experiment& experiment,
                                            const std::filesystem::path& trace_csv,
                                            const std::filesystem::path& out_dir);

}  // namespace syntune
