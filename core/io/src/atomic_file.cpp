#include "syntune/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>
#include <algorithm>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>
#include <string>

#include "syntune/io/input_files.hpp"

namespace syntune {

void write_file_atomically(const std::filesystem::path& path, const std::string& content) {
  refuse_overwriting_input(path);  // a result never replaces what the run read
  // The temporary file is ours alone: O_EXCL, and a per-process counter so that threads
  // writing the same target never share one. Every failure after it exists removes it.
  static std::atomic<unsigned> counter{0};
  const std::string stem =
      "." + path.filename().string() + ".tmp" + std::to_string(::getpid()) + ".";
  std::filesystem::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = path.parent_path() / (stem + std::to_string(counter.fetch_add(1)));
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) {
    throw std::runtime_error(path.string() + ": cannot write (" + std::strerror(errno) +
                             "; folder not writable?)");
  }
  const auto fail = [&](const char* what, int err) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    throw std::runtime_error(path.string() + ": " + what + ": " + std::strerror(err));
  };
  const char* p = content.data();
  std::size_t left = content.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, std::min<std::size_t>(left, std::size_t{1} << 30));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail("write failed", n < 0 ? errno : EIO);
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  // on disk before the rename, so a crash leaves the old file or the new, never an empty one
  if (::fsync(fd) != 0 && errno != EINVAL) fail("write failed (fsync)", errno);
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0 && errno != EINTR) fail("write failed (close)", errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot replace the file", errno);
}

std::size_t remove_stale_temporaries(const std::filesystem::path& dir) {
  std::size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string name = entry.path().filename().string();
    // ".NAME.tmpPID.N": digits after ".tmp", a dot, digits to the end
    const std::size_t tmp = name.rfind(".tmp");
    if (name.size() < 2 || name[0] != '.' || tmp == std::string::npos || tmp == 0) continue;
    const std::size_t dot = name.find('.', tmp + 4);
    const auto digits = [&](std::size_t from, std::size_t to) {
      return to > from && std::all_of(name.begin() + static_cast<std::ptrdiff_t>(from),
                                      name.begin() + static_cast<std::ptrdiff_t>(to),
                                      [](char c) { return c >= '0' && c <= '9'; });
    };
    if (dot == std::string::npos || !digits(tmp + 4, dot) || !digits(dot + 1, name.size())) {
      continue;
    }
    if (dot - (tmp + 4) > 10) continue;  // longer than any PID
    const long long number = std::stoll(name.substr(tmp + 4, dot - tmp - 4));
    if (number <= 0 || number > std::numeric_limits<pid_t>::max()) continue;
    const auto pid = static_cast<pid_t>(number);
    const bool running = pid == ::getpid() || ::kill(pid, 0) == 0 || errno == EPERM;
    if (running || !entry.is_regular_file(ec)) continue;
    if (std::filesystem::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

std::uint64_t fnv1a64(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;  // FNV offset basis
  for (const char c : bytes) {
    h ^= static_cast<unsigned char>(c);
    h *= 0x100000001b3ULL;  // FNV prime
  }
  return h;
}

std::string fnv1a64_hex(std::string_view bytes) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(fnv1a64(bytes)));
  return buf;
}

nlohmann::json file_fingerprint(const std::string& file_name, std::string_view bytes) {
  return {{"file", file_name}, {"bytes", bytes.size()}, {"fnv1a64", fnv1a64_hex(bytes)}};
}

}  // namespace syntune
