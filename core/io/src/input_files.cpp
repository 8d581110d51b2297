#include "syntune/io/input_files.hpp"

#include <sys/stat.h>

#include <map>
#include <mutex>
#include <utility>

#include "syntune/core/errors.hpp"

namespace syntune {

namespace fs = std::filesystem;

namespace {

using FileId = std::pair<dev_t, ino_t>;

std::optional<FileId> file_id(const fs::path& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode)) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

struct Input {
  fs::path shown;     ///< as recorded (messages)
  fs::path absolute;  ///< to tell, at each lookup, that the file is still there
};

struct Registry {
  std::mutex mutex;
  std::map<FileId, Input> inputs;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void record_input_file(const fs::path& path) {
  const std::optional<FileId> id = file_id(path);
  if (!id) return;
  std::error_code ec;
  fs::path absolute = fs::absolute(path, ec);
  if (ec) absolute = path;
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  r.inputs.insert_or_assign(*id, Input{path, std::move(absolute)});
}

std::optional<fs::path> recorded_input_at(const fs::path& path) {
  const std::optional<FileId> id = file_id(path);
  if (!id) return std::nullopt;
  Registry& r = registry();
  const std::lock_guard<std::mutex> lock(r.mutex);
  const auto it = r.inputs.find(*id);
  if (it == r.inputs.end()) return std::nullopt;
  // an input deleted or replaced since (an editor's save, a checkout) freed its inode for
  // another file: the entry no longer names it
  if (file_id(it->second.absolute) != id) {
    r.inputs.erase(it);
    return std::nullopt;
  }
  return it->second.shown;
}

void refuse_overwriting_input(const fs::path& path) {
  if (const std::optional<fs::path> input = recorded_input_at(path)) {
    const std::string read_as =
        *input == path ? std::string() : " (read as " + input->string() + ")";
    throw InputError(Location(path.string(), ""),
                     "is an input of this run" + read_as +
                         ", and this run writes a file of that name there; choose another "
                         "output folder, or move the input");
  }
}

}  // namespace syntune
