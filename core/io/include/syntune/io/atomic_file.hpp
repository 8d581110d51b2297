#pragma once
// Files that are never half-written: a temporary file in the same folder, synced and renamed
// over the target; and the fingerprint (size, FNV-1a hash) by which one file vouches for
// another written with it.
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

#include <nlohmann/json.hpp>

namespace syntune {

/// Writes `content` to `path` through a temporary file in the same folder (created
/// exclusively, written, fsync'ed, renamed over `path`). On every failure the temporary
/// file is removed and `path` keeps its old content.
/// @throws std::runtime_error if the folder is not writable or a write, the sync or the
/// rename fails; InputError if `path` is an input of this run (input_files.hpp).
void write_file_atomically(const std::filesystem::path& path, const std::string& content);

/// Removes from `dir` (not below it) the temporary files write_file_atomically left when
/// its process was killed: ".NAME.tmpPID.N" of a PID that no longer runs. Returns how many.
/// Other files, a live process's temporaries included, are left alone.
std::size_t remove_stale_temporaries(const std::filesystem::path& dir);

/// FNV-1a, 64 bits, of `bytes` (offset basis 0xcbf29ce484222325, prime 0x100000001b3).
std::uint64_t fnv1a64(std::string_view bytes);
/// The same as 16 lower-case hex digits, e.g. "af63dc4c8601ec8c" for "a".
std::string fnv1a64_hex(std::string_view bytes);

/// {"file": file_name, "bytes": size, "fnv1a64": hex} of a file's exact content: what
/// metrics.json records of the trace.csv written with it, so that a reader can tell
/// the two belong together (same size, same hash) and that both were written in full.
nlohmann::json file_fingerprint(const std::string& file_name, std::string_view bytes);

}  // namespace syntune
