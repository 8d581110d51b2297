#pragma once
// What the CLI's commands share: the exit codes, the stop flag that SIGINT/SIGTERM set,
// and the "a FILE or --default" check of simulate, tune and resolve.
#include <atomic>
#include <string>
#include <string_view>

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

/// SIGINT, SIGTERM and SIGUSR1 set stop_flag(); a second signal ends the process at once.
void install_stop_handlers();

/// `text` as it may reach a terminal: control characters from input files and paths (ESC,
/// BEL, CR, … and the C1 controls U+0080–U+009F), the bidirectional marks, embeddings,
/// overrides and isolates, and every byte that is not part of well-formed UTF-8 (a lone 0x9b
/// is CSI to an 8-bit terminal) shown as \xHH instead of sent; line breaks kept.
std::string terminal_safe(std::string_view text);

/// One line of it (an error, a problem of validate, a verdict): a line break from an input
/// file (a key, a value, a path quoted in the message) shown as \x0a as well, so that input
/// cannot add lines that look like the program's own.
std::string terminal_safe_line(std::string_view text);

/// The -o,--out option of a command that writes a folder; an empty path is refused at
/// parsing (exit 2, naming -o) instead of failing later without the option's name.
CLI::Option* add_output_option(CLI::App& command, std::string& out_dir);

/// Every option of `app` and its subcommands that takes a value refuses an empty one
/// (`--resume ""` would otherwise start a fresh job, `--seed ""` keep the file's seed).
void refuse_empty_values(CLI::App& app);

/// True when stderr is a terminal (progress lines redraw in place).
bool stderr_is_terminal();

/// @throws InputError "COMMAND: give either WHAT FILE or --default" unless exactly one of
/// `file` (non-empty) and `use_default` is given.
void require_file_or_default(const std::string& command, const std::string& what,
                             const std::string& file, bool use_default);

}  // namespace syntune::cli
