#pragma once
// One run owns its output folder. Before any simulation, a command that writes results
// creates the folder, proves it can write there, and takes an exclusive lock on it for
// the whole run, so a mistyped -o fails at once rather than after hours, and two runs
// given the same -o (two `simulate`s, a `simulate` and a `tune`) cannot mix their files.
//
//   refuse_file_as_folder(out);  // bad input: -o names a file
//   prepare_output_folder(out);  // create, probe-write
//   FolderLock lock(out);        // flock(out/.syntune.lock, LOCK_EX | LOCK_NB)
#include <filesystem>

namespace syntune {

/// An existing path that is not a folder is bad input, not a failure to write: the user
/// named a file where the results should go.
/// @throws InputError "-o <out>: exists and is not a folder".
void refuse_file_as_folder(const std::filesystem::path& out);

/// Creates `dir` (and its parents) if needed, then creates, writes and removes a probe
/// file in it.
/// @throws std::runtime_error naming the folder and the reason (e.g. a path under a
/// regular file, no permission, a read-only file system).
void prepare_output_folder(const std::filesystem::path& dir);

/// An exclusive advisory lock (flock) on dir/.syntune.lock, held while the object lives
/// (the kernel drops it when the process ends, however it ends). The lock file stays
/// in the folder; it holds nothing. `dir` must exist. Once the lock is taken, the
/// temporaries of killed runs are removed (remove_stale_temporaries).
class FolderLock {
 public:
  /// @throws std::runtime_error if the lock file cannot be opened, or another process
  /// holds the lock ("another syntune run is writing this folder").
  explicit FolderLock(const std::filesystem::path& dir);
  ~FolderLock();
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

}  // namespace syntune
