#include "syntune/io/gnuplot.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cerrno>
#include <set>
#include <stdexcept>

#include "syntune/io/atomic_file.hpp"

namespace syntune {

bool is_file_token(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '_' || c == '.' || c == '+' || c == '-';
    if (!ok) return false;
  }
  return true;
}

std::string gnuplot_string(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {
      out += "''";
    } else if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) {
      out += ' ';  // a line break would end the command
    } else {
      out += c;
    }
  }
  return out + "'";
}

std::vector<std::string> plot_file_names(const std::string& prefix,
                                         const std::vector<std::string>& names,
                                         const std::string& suffix) {
  std::vector<std::string> out;
  std::set<std::string> seen;
  bool distinct = true;
  for (std::size_t k = 0; k < names.size(); ++k) {
    out.push_back(prefix + (is_file_token(names[k]) ? names[k] : std::to_string(k + 1)) + suffix);
    distinct = seen.insert(out.back()).second && distinct;
  }
  if (!distinct) {
    for (std::size_t k = 0; k < names.size(); ++k) out[k] = prefix + std::to_string(k + 1) + suffix;
  }
  return out;
}

void run_gnuplot(const std::filesystem::path& script_path, const std::string& script) {
  write_file_atomically(script_path, script);
  const std::filesystem::path folder =
      script_path.has_parent_path() ? script_path.parent_path() : std::filesystem::path(".");
  // "./name": a file name that starts with '-' is not taken for an option
  const std::string script_arg = "./" + script_path.filename().string();

  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) throw std::runtime_error("cannot start gnuplot: no pipe");
  // in the child: cd to the script's folder, stdin from /dev/null, stdout and stderr to us
  posix_spawn_file_actions_t actions;
  int spawned = ::posix_spawn_file_actions_init(&actions);
  if (spawned == 0) spawned = ::posix_spawn_file_actions_addchdir_np(&actions, folder.c_str());
  if (spawned == 0)
    spawned = ::posix_spawn_file_actions_addopen(&actions, 0, "/dev/null", O_RDONLY, 0);
  if (spawned == 0) spawned = ::posix_spawn_file_actions_adddup2(&actions, fds[1], 1);
  if (spawned == 0) spawned = ::posix_spawn_file_actions_adddup2(&actions, fds[1], 2);
  std::string arg0 = "gnuplot", arg1 = "-d";  // -d: read no initialisation file
  std::string arg2 = script_arg;
  char* argv[] = {arg0.data(), arg1.data(), arg2.data(), nullptr};
  pid_t pid = 0;
  if (spawned == 0) spawned = ::posix_spawnp(&pid, "gnuplot", &actions, nullptr, argv, environ);
  ::posix_spawn_file_actions_destroy(&actions);
  ::close(fds[1]);
  if (spawned != 0) {
    ::close(fds[0]);
    throw std::runtime_error(std::string("cannot start gnuplot (is gnuplot-nox installed?): ") +
                             std::strerror(spawned));
  }
  std::string output;
  char buf[512];
  for (;;) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n > 0) {
      output.append(buf, static_cast<std::size_t>(n));
    } else if (n == 0 || errno != EINTR) {
      break;
    }
  }
  ::close(fds[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw std::runtime_error("gnuplot: lost the child process");
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw std::runtime_error("gnuplot failed (is gnuplot-nox installed?): " + output);
  }
}

std::string embedded_png_terminal(int width, int height) {
  return "set terminal png size " + std::to_string(std::min(width, 1400)) + "," +
         std::to_string(height) + " noenhanced font 'Sans,10'\n";
}

}  // namespace syntune
