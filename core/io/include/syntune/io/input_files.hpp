#pragma once
// The files this process read as its input (an experiment, a tuning, comparison or
// reproduction file, a gains file), so that no result it writes replaces one: a tuning file named
// gains.json in its own -o folder must not become the result.
//
//   const json doc = read_json_file(path);
//   record_input_file(path);                       // where a loader reads a user's file
//   ...
//   refuse_taken_output_names(out, {"gains.json"}); // before the work (result_set.hpp)
//   write_file_atomically(out / "gains.json", ...); // refuses too, as a last line
//
// A file is the same file by device and inode (a link, "a/../b" or another spelling of the
// path is caught), while the recorded path still leads to it (an input deleted or replaced
// during the run frees its inode for other files). Files this program wrote and may replace (a
// checkpoint it resumes, the manifest of an earlier result set) are not recorded. Thread-safe.
#include <filesystem>
#include <optional>

namespace syntune {

/// Records `path` as an input of this process (nothing when it cannot be examined).
void record_input_file(const std::filesystem::path& path);

/// The recorded input that `path` is, as it was recorded; nothing when `path` is no
/// recorded input (or does not exist).
std::optional<std::filesystem::path> recorded_input_at(const std::filesystem::path& path);

/// Throws InputError at `path` when it is a recorded input: "is an input of this run[ (read
/// as <recorded>, when spelt otherwise)], and this run writes a file of that name there;
/// choose another output folder, or move the input".
void refuse_overwriting_input(const std::filesystem::path& path);

}  // namespace syntune
