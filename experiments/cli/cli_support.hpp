#pragma once
// What the CLI's commands share: the exit codes, the stop flag that SIGINT/SIGTERM set,
// and the "a FILE or --default" check of simulate, tune and resolve.
#include <atomic>
#include <string>
#include <string_view>

#include "syntune/io/terminal_text.hpp"

namespace CLI {
class App;
class Option;
}  // namespace CLI

namespace syntune::cli {

inline constexpr int kExitFailure = 1;      ///< any other failure
inline constexpr int kExitBadInput = 2;     ///< bad input: the message names the file and key
inline constexpr int kExitDiverged = 3;     ///< the run diverged (results still written)
inline constexpr int kExitInterrupted = 4;  ///< Ctrl-C or SIGTERM
inline constexpr int kExitTimeLimit = 5;    ///< a job stopped at its own time limit

/// Becomes true on SIGINT/SIGTERM once install_stop_handlers() ran; a run polls it.
const std::atomic<bool>& stop_flag();

/// SIGINT, SIGTERM and SIGUSR1 set stop_flag(); a second signal ends the process at once,
/// unless it follows the first within 0.3 s (the same Ctrl-C delivered twice, as
/// `timeout -s INT` does: to the child, then to its process group).
void install_stop_handlers();

// terminal_safe and terminal_safe_line (syntune/io/terminal_text.hpp), as the commands
// call them
using syntune::terminal_safe;
using syntune::terminal_safe_line;

/// The -o,--out option of a command that writes a folder; an empty path is refused at
/// parsing (exit 2, naming -o) instead of failing later without the option's name.
CLI::Option* add_output_option(CLI::App& command, std::string& out_dir);

/// Every option of `app` and its subcommands that takes a value refuses an empty one
/// (`--resume ""` would otherwise start a fresh job, `--seed ""` keep the file's seed).
void refuse_empty_values(CLI::App& app);

/// The option written `--name=` with nothing after the `=` among argv[1..argc) (up to a
/// `--`), or an empty string: CLI11 would take the next argument as its value, so that
/// `--out= --no-plot` wrote into a folder named `--no-plot`.
std::string_view first_empty_equals_option(int argc, const char* const* argv);

/// A command-line error as the CLI prints it: "syntune: error: WHAT" on one safe line, and
/// a pointer to --help.
std::string command_line_error(std::string_view what);

/// Why an empty option value is refused (the text of refuse_empty_values and of
/// first_empty_equals_option's error).
inline constexpr std::string_view kEmptyValueRefused =
    "an empty value: give one, or leave the option out";

/// True when stderr is a terminal (progress lines redraw in place).
bool stderr_is_terminal();

/// @throws InputError "COMMAND: give either WHAT FILE or --default" unless exactly one of
/// `file` (non-empty) and `use_default` is given.
void require_file_or_default(const std::string& command, const std::string& what,
                             const std::string& file, bool use_default);

}  // namespace syntune::cli
