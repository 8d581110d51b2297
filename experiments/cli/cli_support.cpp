// The CLI's shared helpers (cli_support.hpp): the stop flag and its signal handlers.
#include "cli_support.hpp"

#include <unistd.h>

#include <csignal>

#include "syntune/core/errors.hpp"

namespace syntune::cli {

namespace {

// Set by SIGINT/SIGTERM; a tuning job polls it. A second signal ends the process at once
// (SA_RESETHAND restores the default action).
std::atomic<bool> g_stop{false};
static_assert(std::atomic<bool>::is_always_lock_free);

extern "C" void on_stop_signal(int) {
  g_stop.store(true);
}

}  // namespace

const std::atomic<bool>& stop_flag() {
  return g_stop;
}

void install_stop_handlers() {
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESETHAND;
  sigaction(SIGINT, &sa, nullptr);
  sigaction(SIGTERM, &sa, nullptr);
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
