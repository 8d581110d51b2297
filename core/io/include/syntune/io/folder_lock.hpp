#pragma once
// One run owns its output folder. Before any simulation, a command that writes results
// creates the folder, proves it can write there, and takes an exclusive lock on it for
// the whole run, so a mistyped -o fails at once rather than after hours, and two runs
// given the same -o (two `simulate`s, a `simulate` and a `tune`) cannot mix their files.
//
//   refuse_file_as_folder(out);  // bad input: -o names a file
//   const bool is_new = nothing_at(out);
//   prepare_output_folder(out);  // create, probe-write
//   FolderLock lock(out);        // flock(out/.syntune.lock, LOCK_EX | LOCK_NB)
//   NewFolderCleanup made(out, is_new);    // a run that can still refuse its input: the
//                                          // folder goes again unless made.keep()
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

/// Nothing is at `out` yet (not even a dangling symlink); a path that cannot be examined
/// counts as taken.
bool nothing_at(const std::filesystem::path& out);

/// A run's output folder that this run made (it did not exist before prepare_output_folder)
/// and holds the lock of (constructed after FolderLock, so a run that lost the lock to
/// another never touches the folder): if the run ends before keep(), e.g. on input refused
/// once the folder was made (a checkpoint that does not match the job), the destructor
/// removes the lock file and the folder again, if nothing else is in it.
class NewFolderCleanup {
 public:
  /// `made_here`: the folder did not exist before this run's prepare_output_folder; false:
  /// this object does nothing.
  NewFolderCleanup(std::filesystem::path dir, bool made_here);
  ~NewFolderCleanup();
  NewFolderCleanup(const NewFolderCleanup&) = delete;
  NewFolderCleanup& operator=(const NewFolderCleanup&) = delete;
  /// The run wrote, or will write, its results here: the folder stays.
  void keep() { kept_ = true; }

 private:
  std::filesystem::path dir_;
  bool made_here_;
  bool kept_ = false;
};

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
