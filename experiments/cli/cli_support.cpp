// The CLI's shared helpers (cli_support.hpp): the stop flag and its signal handlers.
#include "cli_support.hpp"

#include <unistd.h>

#include <csignal>
#include <cstdint>
#include <ctime>

#include <CLI/CLI.hpp>

#include "syntune/core/errors.hpp"

namespace syntune::cli {

namespace {

// Set by SIGINT/SIGTERM; a tuning job polls it. A second signal ends the process at once,
// unless it comes within kSameStopSignal of the first: then it is the same Ctrl-C delivered
// twice (timeout(1) signals its child and then the child's process group, so that the
// child sees SIGINT twice within microseconds; two presses of Ctrl-C are farther apart).
std::atomic<bool> g_stop{false};
std::atomic<std::int64_t> g_first_stop_ns{0};  // CLOCK_MONOTONIC
static_assert(std::atomic<bool>::is_always_lock_free);
static_assert(std::atomic<std::int64_t>::is_always_lock_free);
constexpr std::int64_t kSameStopSignal = 300'000'000;  // ns

// async-signal-safe: clock_gettime, signal and raise are (POSIX.1-2017, 2.4.3), and the
// atomics are lock-free
extern "C" void on_stop_signal(int sig) {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  const std::int64_t ns = static_cast<std::int64_t>(now.tv_sec) * 1'000'000'000 + now.tv_nsec;
  if (!g_stop.load()) {
    g_first_stop_ns.store(ns);
    g_stop.store(true);
    return;
  }
  if (ns - g_first_stop_ns.load() < kSameStopSignal) return;
  // a second Ctrl-C: the default action, which ends the process once the handler returns
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

}  // namespace

CLI::Option* add_output_option(CLI::App& command, std::string& out_dir) {
  return command.add_option("-o,--out", out_dir, "output folder")
      ->capture_default_str()
      ->check([](const std::string& path) {
        return path.empty() ? std::string("an empty path: give the output folder") : std::string();
      });
}

void refuse_empty_values(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    if (option->get_type_size() == 0) continue;  // a flag
    option->check(CLI::Validator(
        [](std::string& value) {
          return value.empty() ? std::string(kEmptyValueRefused) : std::string();
        },
        "", "not empty"));
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    refuse_empty_values(*sub);
}

std::string_view first_empty_equals_option(int argc, const char* const* argv) {
  for (int i = 1; i < argc && std::string_view(argv[i]) != "--"; ++i) {
    const std::string_view arg = argv[i];
    if (arg.size() > 3 && arg.rfind("--", 0) == 0 && arg.find('=') == arg.size() - 1)
      return arg.substr(0, arg.size() - 1);
  }
  return {};
}

std::string command_line_error(std::string_view what) {
  return "syntune: error: " + terminal_safe_line(what) +
         "\nRun with --help for more information.\n";
}

const std::atomic<bool>& stop_flag() {
  return g_stop;
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  // one handler at a time: a SIGTERM during the SIGINT handler waits for it
  sigemptyset(&sa.sa_mask);
  sigaddset(&sa.sa_mask, SIGINT);
  sigaddset(&sa.sa_mask, SIGTERM);
  sigaddset(&sa.sa_mask, SIGUSR1);
  sa.sa_flags = 0;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
  // mpirun forwards SIGUSR1 to every rank without ending the job (it ends a job on SIGINT
  // or SIGTERM itself), so `kill -USR1 <mpirun>` stops an MPI job as Ctrl-C stops one here
  sigaction(SIGUSR1, &sa, nullptr);
}

bool stderr_is_terminal() {
  return ::isatty(STDERR_FILENO) != 0;
}

void require_file_or_default(const std::string& command, const std::string& what,
                             const std::string& file, bool use_default) {
  if (use_default == !file.empty()) {
    throw InputError(command + ": give either " + what + " FILE or --default");
  }
}

}  // namespace syntune::cli
