#pragma once
// `syntune validate FILE.json`: every problem of an experiment, tuning, gains or
// comparison file, found by the loaders themselves, without simulating.
//
// The format is chosen by the version key: syntune_tuning, syntune_gains or
// syntune_compare; a file with none of them (or with syntune_experiment) is an
// experiment. The schemas of the same formats are in experiments/schema/.
//
// The loaders stop at the first error. To report every problem, the check runs the
// loader, records the problem its InputError carries as data (the document, the JSON path
// and the detail: no message is read back as text), replaces the
// offending part of a copy of the document by its default (the key removed; a list
// entry emptied or dropped; a whole section when the problem is its `type`) and runs the
// loader again, until it passes or no edit helps (at most kMaxLoaderRuns runs). An error
// that an earlier edit caused (at, above or below an edited path) is not reported: the
// edit moves one level up instead. List indices in messages are those of the file.
//
//   tuning files   the base experiment (file or inline, with experiment_patch) is
//                  checked as an experiment first; then the tuning loader runs on the
//                  cleaned base (scenarios, parameter bounds, cost, optimiser, warm start)
//   gains files    validate_gains, then the controller section is loaded on the
//                  embedded base_experiment.document (or, without one, on the default
//                  plant of plant_type when its channel orders are fixed)
//   comparisons    each variant's tuning checked as a tuning file (file or inline); then
//                  the comparison loader runs, the variants with problems left out
//   reproductions  the reproduction loader
//
// Each problem is one line on `err`: "FILE: json.path: message" ("(document)" when the
// message names no path). A problem of another file (a base experiment or a variant's
// tuning file named by path) is reported at the key that names it, with that file's
// own path and message.
#include <iosfwd>
#include <string>

namespace CLI {
class App;
}

namespace syntune::cli {

/// Loader runs per document before the check gives up (each finds at most one problem).
inline constexpr int kMaxLoaderRuns = 64;

/// Adds the `validate` subcommand, its file bound to `path`.
CLI::App* add_validate_subcommand(CLI::App& app, std::string& path);

/// Checks `path` and prints its problems to `err`, then "FILE: valid <format> file" or
/// "FILE: invalid <format> file (N problems)" to `out`.
/// @return 0 when valid, 2 when any problem was found (as for bad input elsewhere),
/// 1 when a check failed for another reason than bad input.
int validate_file(const std::string& path, std::ostream& out, std::ostream& err);

/// validate_file(path) on stdout and stderr.
int validate_command(const std::string& path);

}  // namespace syntune::cli
