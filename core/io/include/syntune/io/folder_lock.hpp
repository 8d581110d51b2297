#pragma once
// One run owns its output folder. Before any simulation, a command that writes results
// creates the folder, proves it can write there, and takes an exclusive lock on it for
// the whole run, so a mistyped -o fails at once rather than after hours, and two runs
// given the same -o (two `simulate`s, a `simulate` and a `tune`) cannot mix their files.
//
//   refuse_file_as_folder(out);  // bad input: -o names a file
//   const auto made_here = folders_to_make(out);
//   prepare_output_folder(out);  // create, probe-write
//   FolderLock lock(out);        // flock(out/.syntune.lock, LOCK_EX | LOCK_NB)
//   NewFolderCleanup made(out, made_here); // a run that can still refuse its input: the
//                                          // folders go again unless made.keep()
#include <filesystem>
#include <vector>

namespace syntune {

/// An existing path that is not a folder is bad input, not a failure to write: the user
/// named a file where the results should go.
/// @throws InputError "-o <out>: exists and is not a folder"; for a symbolic link at `out` or
/// above it that leads to a missing path (through any chain of links) or round a loop,
/// "-o <out>: [<the link> is ]a symbolic link to a missing path (<where it ends>); ..." or
/// "... a loop of symbolic links; ...".
void refuse_file_as_folder(const std::filesystem::path& out);

/// Creates `dir` (and its parents) if needed, then creates, writes and removes a probe
/// file in it.
/// @throws std::runtime_error naming the folder and the reason (e.g. a path under a
/// regular file, no permission, a read-only file system).
void prepare_output_folder(const std::filesystem::path& dir);

/// The folders prepare_output_folder(out) would make: `out` and each missing parent above it,
/// innermost first, as absolute paths ("a/./b" and "a/../b" as written, their "." and ".."
/// steps left out); empty when something is at `out` already (a path that cannot be examined
/// counts as taken).
std::vector<std::filesystem::path> folders_to_make(const std::filesystem::path& out);

/// A run's output folders that this run made (folders_to_make, taken before
/// prepare_output_folder) and whose lock it holds (constructed after FolderLock, so a run that
/// lost the lock to another never touches them): if the run ends before keep(), e.g. on input
/// refused once the folder was made (a checkpoint that does not match the job), the
/// destructor removes the lock file and each of those folders again, innermost first, while
/// nothing else is in it.
class NewFolderCleanup {
 public:
  /// `made`: folders_to_make(out) before this run made them (empty: this object does nothing).
  NewFolderCleanup(const std::filesystem::path& out, std::vector<std::filesystem::path> made);
  ~NewFolderCleanup();
  NewFolderCleanup(const NewFolderCleanup&) = delete;
  NewFolderCleanup& operator=(const NewFolderCleanup&) = delete;
  /// The run wrote, or will write, its results here: the folders stay.
  void keep() { kept_ = true; }

 private:
  std::filesystem::path lock_file_;
  std::vector<std::filesystem::path> made_;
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
