#pragma once
// gnuplot, safely: no user text is ever part of gnuplot's command language. A script refers
// to files only by fixed or plot_file_names() names relative to its own folder, gnuplot runs
// with that folder as working directory, and every title and label goes through
// gnuplot_string.
#include <filesystem>
#include <string>
#include <vector>

namespace syntune {

/// A gnuplot single-quoted string literal holding `s` as plain text. Inside single quotes
/// gnuplot expands no backslash escapes, no `backquote` commands and no @macros, and ''
/// is the only escape; so each ' is doubled, and line breaks and other control characters
/// (which would end the command) become spaces. Use it with noenhanced text.
std::string gnuplot_string(const std::string& s);

/// Whether `s` can stand in a file name as it is: 1 to 64 characters from [A-Za-z0-9_.+-].
bool is_file_token(const std::string& s);

/// File names prefix + name + suffix for `names` (one per channel or input) when a name
/// is 1 to 64 characters from [A-Za-z0-9_.+-]; prefix + number (1-based) + suffix for any
/// other name, and for all of them if two names would coincide. Never a path separator.
std::vector<std::string> plot_file_names(const std::string& prefix,
                                         const std::vector<std::string>& names,
                                         const std::string& suffix);

/// The terminal line of a plot embedded in a self-contained page (report.html): gnuplot's
/// libgd `png` terminal, whose palette PNGs are 4 to 10 times smaller than pngcairo's
/// antialiased ones (reproduce's 44 plots: 3.3 MB with pngcairo), so a report stays small.
/// `width` at most 1400 px, the page's width.
std::string embedded_png_terminal(int width, int height);

/// Writes `script` to `script_path` and runs `gnuplot -d <file name>` (no init files) in
/// the script's folder, as a child process with an argument vector (no shell). The script
/// must name its data and output files relative to that folder.
/// @throws std::runtime_error if gnuplot is missing or fails.
void run_gnuplot(const std::filesystem::path& script_path, const std::string& script);

}  // namespace syntune
