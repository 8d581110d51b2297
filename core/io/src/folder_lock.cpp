#include "syntune/io/folder_lock.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>
#include <cerrno>
#include <cstring>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/io/atomic_file.hpp"

namespace syntune {

namespace fs = std::filesystem;

namespace {

// A symbolic link that leads nowhere: to a missing path (through any chain of links), or
// round a loop. Empty when `link` is no such link.
std::string broken_link(const fs::path& link) {
  std::error_code ec;
  if (!fs::is_symlink(fs::symlink_status(link, ec))) return "";
  const fs::file_status followed = fs::status(link, ec);
  if (ec == std::errc::too_many_symbolic_link_levels) return "a loop of symbolic links";
  if (fs::exists(followed)) return "";
  // where the chain of links ends: its missing path (a relative target is read from the
  // link's folder)
  fs::path end = link;
  for (int hop = 0; hop < 40 && fs::is_symlink(fs::symlink_status(end, ec)); ++hop) {
    const fs::path target = fs::read_symlink(end, ec);
    if (ec) break;
    end = target.is_absolute() ? target : end.parent_path() / target;
  }
  return "a symbolic link to a missing path (" + end.string() + ")";
}

}  // namespace

void refuse_file_as_folder(const fs::path& out) {
  std::error_code ec;  // a path that cannot be examined is prepare_output_folder's to report
  if (fs::exists(out, ec) && !fs::is_directory(out, ec))
    throw InputError("-o " + out.string() + ": exists and is not a folder");
  // a link that leads nowhere, at -o or above it: no folder is made through it (mkdir -p
  // does not follow one either)
  fs::path prefix;
  for (const fs::path& step : out) {
    prefix /= step;
    const std::string broken = broken_link(prefix);
    if (broken.empty()) continue;
    if (prefix == out)
      throw InputError("-o " + out.string() + ": " + broken +
                       "; make that folder, or name another");
    throw InputError("-o " + out.string() + ": " + prefix.string() + " is " + broken +
                     "; make that folder, or name another");
  }
}

void prepare_output_folder(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir.string() + ": cannot create the folder: " + ec.message());
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir.string() + ": not a folder");
  const fs::path probe = dir / (".syntune-probe.tmp" + std::to_string(::getpid()));
  const int fd = ::open(probe.c_str(), O_CREAT | O_TRUNC | O_WRONLY | O_CLOEXEC | O_NOFOLLOW, 0644);
  if (fd < 0) {
    throw std::runtime_error(dir.string() +
                             ": cannot write in this folder: " + std::strerror(errno));
  }
  const char byte = '\n';
  const bool written = ::write(fd, &byte, 1) == 1;
  const int write_errno = errno;
  ::close(fd);
  ::unlink(probe.c_str());
  if (!written) {
    throw std::runtime_error(dir.string() +
                             ": cannot write in this folder: " + std::strerror(write_errno));
  }
}

std::vector<fs::path> folders_to_make(const fs::path& out) {
  std::error_code ec;
  fs::path p = fs::absolute(out, ec);
  if (ec) return {};
  if (!p.has_filename() && p.has_parent_path()) p = p.parent_path();  // "new/"
  std::vector<fs::path> missing;
  // as create_directories walks it: each missing prefix, "." and ".." steps aside (they name
  // a folder another entry names); symlink_status sets its error for a missing path too,
  // whose type is then not_found
  for (; fs::symlink_status(p, ec).type() == fs::file_type::not_found; p = p.parent_path()) {
    if (p.filename() != "." && p.filename() != "..") missing.push_back(p);
    if (p == p.root_path() || !p.has_parent_path()) break;
  }
  return missing;
}

NewFolderCleanup::NewFolderCleanup(const fs::path& out, std::vector<fs::path> made)
    : lock_file_(out / ".syntune.lock"), made_(std::move(made)) {}

NewFolderCleanup::~NewFolderCleanup() {
  if (made_.empty() || kept_) return;
  std::error_code ec;
  fs::remove(lock_file_, ec);
  for (const fs::path& dir : made_)
    if (!fs::remove(dir, ec)) break;  // only an empty folder goes
}

FolderLock::FolderLock(const fs::path& dir) {
  const fs::path p = dir / ".syntune.lock";
  fd_ = ::open(p.c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
  if (fd_ < 0) {
    throw std::runtime_error(dir.string() +
                             ": cannot write in this folder: " + std::strerror(errno));
  }
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(fd_);
    fd_ = -1;
    throw std::runtime_error(dir.string() +
                             ": another syntune run is writing this folder (it holds " +
                             p.filename().string() + "); wait for it to end or use another -o");
  }
  // the folder is ours: what a killed run's atomic writes left half-done goes
  (void)remove_stale_temporaries(dir);
}

FolderLock::~FolderLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace syntune
