// The CLI's shared helpers (cli_support.hpp): the stop flag and its signal handlers.
#include "cli_support.hpp"

#include <unistd.h>

#include <csignal>

#include <CLI/CLI.hpp>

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

CLI::Option* add_output_option(CLI::App& command, std::string& out_dir) {
  return command.add_option("-o,--out", out_dir, "output folder")
      ->capture_default_str()
      ->check([](const std::string& path) {
        return path.empty() ? std::string("an empty path: give the output folder") : std::string();
      });
}

std::string terminal_safe(std::string_view text) {
  static const char* hex = "0123456789abcdef";
  const auto shown = [&](std::string& out, unsigned char c) {
    out += "\\x";
    out += hex[c >> 4];
    out += hex[c & 15];
  };
  std::string out;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if ((c < 0x20 && c != '\n') || c == 0x7f) {
      shown(out, c);
    } else if (c == 0xe2 && i + 2 < text.size() &&
               ((static_cast<unsigned char>(text[i + 1]) == 0x80 &&
                 static_cast<unsigned char>(text[i + 2]) >= 0xaa &&
                 static_cast<unsigned char>(text[i + 2]) <= 0xae) ||
                (static_cast<unsigned char>(text[i + 1]) == 0x81 &&
                 static_cast<unsigned char>(text[i + 2]) >= 0xa6 &&
                 static_cast<unsigned char>(text[i + 2]) <= 0xa9))) {
      // the bidirectional overrides and isolates (U+202A–U+202E, U+2066–U+2069) reorder
      // what the terminal shows
      for (int k = 0; k < 3; ++k) shown(out, static_cast<unsigned char>(text[i + k]));
      i += 2;
    } else if (c == 0xc2 && i + 1 < text.size() &&
               static_cast<unsigned char>(text[i + 1]) >= 0x80 &&
               static_cast<unsigned char>(text[i + 1]) <= 0x9f) {
      shown(out, c);
      shown(out, static_cast<unsigned char>(text[++i]));
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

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
