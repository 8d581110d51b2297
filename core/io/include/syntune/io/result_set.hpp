#pragma once
// A result set: the files one run writes into its output folder, complete or visibly
// incomplete. The set's last file (its manifest, e.g. summary.json) lists every file of the
// set with its size and FNV-1a hash; it is written last, so a folder with a manifest holds a
// complete set and a reader can check each file against it.
//
// Opening a set first removes the manifest an earlier run left in the folder, then every
// file that manifest listed (refusing, before it removes any, when one of them is an input
// of this run, input_files.hpp): from then until the new manifest is written the folder is
// visibly incomplete (no manifest), and no file of the earlier set stays beside the new
// one. Files the folder holds that no manifest listed (the user's own) are left alone, and
// a listed name is removed only if it is a plain relative path inside the folder (a
// manifest is data from outside like any input).
//
//   ResultSet set(out, "summary.json");
//   set.write("gains.json", gains.dump(2));   // atomically, fingerprinted
//   set.adopt("control.png");                 // written by another program (gnuplot)
//   set.finish(summary);                      // summary + {"files": [...]} as summary.json
//
// A study whose files are written by many parts (reports, plots, tuning jobs in runs/)
// lists them with adopt_new_files(): every file of the folder's tree created or changed
// since the set was opened. The folder lock (FolderLock) makes this run the only writer.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace syntune {

class ResultSet {
 public:
  /// Opens the set in `dir` (which must exist) and clears the earlier one, as above.
  /// @throws InputError if dir/manifest_name is a folder.
  ResultSet(std::filesystem::path dir, std::string manifest_name);

  /// Writes `content` to dir/name atomically and records its fingerprint.
  void write(const std::string& name, const std::string& content);
  /// Records the fingerprint of dir/name as it is now (a file another program wrote).
  /// @throws std::runtime_error if it cannot be read.
  void adopt(const std::string& name);
  /// Records every regular file under dir (its subfolders too) created or modified since
  /// the set was opened and not yet recorded, in name order; dot-files (the folder lock,
  /// temporaries) and the manifest are left out. Returns how many it recorded.
  std::size_t adopt_new_files();
  /// Whether dir/name is a regular file created or modified since the set was opened (a
  /// file this run wrote, not one the folder held before). Never throws.
  bool changed_since_opened(const std::string& name) const;
  /// Writes the manifest: `document` with "files", the fingerprints in the order written.
  void finish(nlohmann::json document);

  const std::filesystem::path& dir() const { return dir_; }
  const nlohmann::json& files() const { return files_; }

 private:
  std::filesystem::path dir_;
  std::string manifest_name_;
  nlohmann::json files_ = nlohmann::json::array();
  /// The files the folder held once the earlier set was cleared, with their times.
  std::map<std::string, std::filesystem::file_time_type> before_;
};

/// The names a manifest (a JSON document with "files": [{"file": name, …}]) lists, each
/// a plain relative path; others are left out.
std::vector<std::string> manifest_files(const nlohmann::json& manifest);

/// Refuses, before a run spends any work, file names it will write in `dir` that are taken
/// there: by a folder (the run would fail at its end, after its work), or by a file this run
/// reads as its input (input_files.hpp: the result would replace it). A name may be a
/// pattern of names: "*.png" (any name of the folder with that ending), "gains_point_*" (any
/// starting so), "runs/" (anything below that subfolder); a file a pattern matches is
/// refused only when it is an input (or a link to one).
/// @throws InputError naming dir/name.
void refuse_taken_output_names(const std::filesystem::path& dir,
                               const std::vector<std::string>& names);

/// Whether every file the manifest in `dir` lists has the size and hash it records.
bool result_set_is_intact(const std::filesystem::path& dir, const std::string& manifest_name);

}  // namespace syntune
