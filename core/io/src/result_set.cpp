#include "syntune/io/result_set.hpp"

#include <algorithm>
#include <fstream>
#include <iterator>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"

namespace syntune {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// A name a manifest may list: relative, non-empty, with no "..", "." or root part.
bool plain_relative(const std::string& name) {
  if (name.empty() || name.size() > 4096) return false;
  const fs::path p(name);
  if (p.is_absolute() || p.has_root_name() || p.has_root_directory()) return false;
  for (const fs::path& part : p) {
    if (part == ".." || part == "." || part.empty()) return false;
  }
  return true;
}

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path.string() + ": cannot read");
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The manifest in dir, or null when there is none or it is not JSON. Read like any input
// (read_json_file: bounded depth, numbers in range): a manifest is data from outside.
json read_manifest(const fs::path& path) {
  std::error_code ec;
  if (!fs::is_regular_file(path, ec)) return nullptr;
  try {
    return read_json_file(path);
  } catch (const InputError&) {
    return nullptr;
  }
}

// Whether every folder on the way from dir to dir/name is a real folder (no symbolic
// link), so that removing dir/name cannot reach outside dir.
bool inside_by_real_folders(const fs::path& dir, const std::string& name) {
  std::error_code ec;
  fs::path at = dir;
  const fs::path rel(name);
  for (auto it = rel.begin(); it != rel.end() && std::next(it) != rel.end(); ++it) {
    at /= *it;
    const fs::file_status s = fs::symlink_status(at, ec);
    if (ec || fs::is_symlink(s) || !fs::is_directory(s)) return false;
  }
  return true;
}

// The regular files under dir, by relative name (generic form, in name order), with their
// modification times. Dot-files and dot-folders (the lock, temporaries) are left out, and
// symbolic links are not followed.
std::map<std::string, fs::file_time_type> listing(const fs::path& dir) {
  std::map<std::string, fs::file_time_type> out;
  std::error_code ec;
  fs::recursive_directory_iterator it(dir, ec), end;
  for (; !ec && it != end; it.increment(ec)) {
    const std::string leaf = it->path().filename().string();
    if (!leaf.empty() && leaf[0] == '.') {
      if (it->is_directory(ec)) it.disable_recursion_pending();
      continue;
    }
    if (!it->is_regular_file(ec) || it->is_symlink(ec)) continue;
    const auto time = fs::last_write_time(it->path(), ec);
    if (ec) continue;
    out.emplace(fs::relative(it->path(), dir, ec).generic_string(), time);
  }
  return out;
}

}  // namespace

std::vector<std::string> manifest_files(const json& manifest) {
  std::vector<std::string> out;
  if (!manifest.is_object() || !manifest.contains("files") || !manifest["files"].is_array()) {
    return out;
  }
  for (const json& f : manifest["files"]) {
    if (!f.is_object() || !f.contains("file") || !f["file"].is_string()) continue;
    const std::string name = f["file"].get<std::string>();
    if (plain_relative(name)) out.push_back(name);
  }
  return out;
}

ResultSet::ResultSet(fs::path dir, std::string manifest_name)
    : dir_(std::move(dir)), manifest_name_(std::move(manifest_name)) {
  const fs::path manifest = dir_ / manifest_name_;
  refuse_taken_output_names(dir_, {manifest_name_});
  const json earlier = read_manifest(manifest);
  for (const std::string& name : manifest_files(earlier)) {  // before anything goes
    if (inside_by_real_folders(dir_, name)) refuse_overwriting_input(dir_ / name);
  }
  std::error_code ec;
  fs::remove(manifest, ec);  // first: the folder is visibly incomplete from here on
  if (ec) throw std::runtime_error(manifest.string() + ": cannot remove: " + ec.message());
  for (const std::string& name : manifest_files(earlier)) {
    const fs::path p = dir_ / name;
    if (!inside_by_real_folders(dir_, name)) continue;  // never through a symlinked folder
    if (fs::is_regular_file(fs::symlink_status(p, ec))) fs::remove(p, ec);
    // the subfolders it leaves empty (runs/<variant>/seed1/) go too
    for (fs::path up = fs::path(name).parent_path(); !up.empty(); up = up.parent_path()) {
      if (!fs::is_directory(fs::symlink_status(dir_ / up, ec)) || !fs::is_empty(dir_ / up, ec)) {
        break;
      }
      fs::remove(dir_ / up, ec);
    }
  }
  for (const auto& [name, time] : listing(dir_)) before_.emplace(name, time);
}

std::size_t ResultSet::adopt_new_files() {
  std::set<std::string> recorded;
  for (const json& f : files_) recorded.insert(f["file"].get<std::string>());
  std::size_t n = 0;
  for (const auto& [name, time] : listing(dir_)) {
    if (name == manifest_name_ || recorded.contains(name)) continue;
    const auto it = before_.find(name);
    if (it != before_.end() && it->second == time) continue;  // the folder's own, untouched
    adopt(name);
    ++n;
  }
  return n;
}

bool ResultSet::changed_since_opened(const std::string& name) const {
  std::error_code ec;
  const fs::path file = dir_ / name;
  if (!fs::is_regular_file(fs::symlink_status(file, ec))) return false;
  const auto time = fs::last_write_time(file, ec);
  if (ec) return false;
  const auto it = before_.find(name);
  return it == before_.end() || it->second != time;
}

namespace {

// Whether a file named `name`, directly in the output folder, is written under `pattern`
// ("*.png", "gains_point_*").
bool written_as(const fs::path& name, const std::string& pattern) {
  const std::string n = name.string();
  const std::size_t stem = pattern.size() - 1;
  if (pattern.front() == '*')
    return n.size() >= stem && n.compare(n.size() - stem, std::string::npos, pattern, 1) == 0;
  if (pattern.back() == '*') return n.compare(0, stem, pattern, 0, stem) == 0;
  return n == pattern;
}

bool is_pattern(const std::string& name) {
  return name.size() > 1 && (name.front() == '*' || name.back() == '*' || name.back() == '/');
}

}  // namespace

void refuse_taken_output_names(const fs::path& dir, const std::vector<std::string>& names) {
  std::error_code ec;
  // the files a pattern would write over: an input, or a link to one (gnuplot's output
  // follows a link)
  bool file_patterns = false;
  for (const std::string& name : names) {
    if (!is_pattern(name)) continue;
    if (name.back() != '/') {
      file_patterns = true;
      continue;
    }
    // "runs/": its subtree, not through symlinked folders
    const fs::path sub = dir / name.substr(0, name.size() - 1);
    if (!fs::is_directory(fs::symlink_status(sub, ec))) continue;
    for (auto it = fs::recursive_directory_iterator(sub, ec);
         !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
      if (!it->is_directory(ec)) refuse_overwriting_input(it->path());
    }
  }
  // the folder is listed once, whatever the number of file patterns
  if (file_patterns) {
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
      const fs::path name = it->path().filename();
      const bool written = std::any_of(names.begin(), names.end(), [&](const std::string& n) {
        return is_pattern(n) && n.back() != '/' && written_as(name, n);
      });
      if (written) refuse_overwriting_input(it->path());
    }
  }
  for (const std::string& name : names) {
    if (is_pattern(name)) continue;
    if (fs::is_directory(fs::symlink_status(dir / name, ec))) {
      throw InputError(Location((dir / name).string(), ""),
                       "is a folder, and this run writes a file of that name there; move it, "
                       "or choose another output folder");
    }
    refuse_overwriting_input(dir / name);
  }
}

void ResultSet::write(const std::string& name, const std::string& content) {
  write_file_atomically(dir_ / name, content);
  files_.push_back(file_fingerprint(name, content));
}

void ResultSet::adopt(const std::string& name) {
  files_.push_back(file_fingerprint(name, read_bytes(dir_ / name)));
}

void ResultSet::finish(json document) {
  document["files"] = files_;
  write_file_atomically(dir_ / manifest_name_, document.dump(2) + "\n");
}

bool result_set_is_intact(const fs::path& dir, const std::string& manifest_name) {
  const json manifest = read_manifest(dir / manifest_name);
  if (!manifest.is_object() || !manifest.contains("files") || !manifest["files"].is_array()) {
    return false;
  }
  for (const json& f : manifest["files"]) {
    if (!f.is_object() || !f.contains("file") || !f["file"].is_string()) return false;
    const std::string name = f["file"].get<std::string>();
    if (!plain_relative(name)) return false;
    try {
      if (file_fingerprint(name, read_bytes(dir / name)) != f) return false;
    } catch (const std::exception&) {
      return false;
    }
  }
  return true;
}

}  // namespace syntune
