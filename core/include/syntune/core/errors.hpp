#pragma once
// The two tiers of errors (as in Drake):
//  - InputError: the user's input is wrong. It carries, as data, where (the file or the
//    name of a document, and the path of keys and indices inside it) and what is wrong
//    there, so a tool such as `syntune validate` can list problems without reading its
//    text; `what()` is the message the command line prints before exiting non-zero:
//
//      fintsc.json: controller.alpha1 = 2.5 is outside the allowed range (1, 2)
//      ^ source     ^ path          ^ form  ^ detail
//
//  - SYNTUNE_DEMAND: a broken internal invariant, i.e. a bug in syntune.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace syntune {

/// Where in the input a value sits: a document (a file's path, or a name such as
/// "tune.json: experiment" for one embedded in another) and a path into it, written
/// key.key[index] ("controller.c2[1]"). Either may be empty: a core object names its
/// fields by path alone, and the loader that built it adds the document.
struct Location {
  std::string source;  ///< "" when not known here
  std::string path;    ///< "" for the document itself

  Location() = default;
  /// A path alone (a core object naming its fields: "outputs", "scenario").
  Location(const char* path_only) : path(path_only) {}
  Location(std::string path_only) : path(std::move(path_only)) {}
  Location(std::string source_name, std::string path_in_it)
      : source(std::move(source_name)), path(std::move(path_in_it)) {}

  /// The location of `key` below this one ("controller" → "controller.c1").
  Location key(std::string_view key) const;
  /// The location of entry `i` of this list ("sines" → "sines[2]").
  Location index(std::size_t i) const;
  /// "source: path", or whichever of the two is not empty.
  std::string text() const;
};

/// Text from an input quoted in an error message: each control character (below 0x20, and
/// 0x7f) becomes '?', so a file's bytes cannot move the terminal's cursor or start a line.
std::string printable(std::string_view text);

class InputError : public std::runtime_error {
 public:
  /// How the message joins the location and the detail.
  enum class Form {
    colon,   ///< "where: detail"
    equals,  ///< "where = detail" (the detail starts with the value found there)
    phrase,  ///< "where detail" (the detail goes on with the sentence: "has 3 entries")
  };

  /// An error that names no location (the command line's own options, a file that
  /// cannot be opened: the message says which).
  explicit InputError(const std::string& message);
  InputError(Location where, std::string detail, Form form = Form::colon);
  /// The same data printed as `text` (a message whose wording puts the path inside).
  static InputError worded(Location where, std::string detail, std::string text);

  const Location& where() const { return where_; }
  /// What is wrong at where(), without the location ("2.5 is outside the allowed
  /// range (1, 2)", "unknown key (allowed here: a, b)").
  const std::string& detail() const { return detail_; }
  bool located() const { return !where_.source.empty() || !where_.path.empty(); }

  /// This error, raised while building something at `outer`: an error with no
  /// document of its own moves into outer's document (its path appended to outer's);
  /// one that names another document becomes a detail at `outer`.
  InputError within(const Location& outer) const;
  /// The same detail at another location (a path of a patch mapped back to the file that
  /// holds the patch).
  InputError relocated(Location where) const;
  /// The same error with `note` appended to its detail (" (channel 2)").
  InputError noted(const std::string& note) const;

 private:
  InputError(Location where, std::string detail, Form form, std::string text);

  Location where_;
  std::string detail_;
  Form form_ = Form::colon;
  bool worded_ = false;
};

[[noreturn]] void demand_failed(const char* condition, const char* file, int line);

}  // namespace syntune

#define SYNTUNE_DEMAND(condition) \
  ((condition) ? (void)0 : ::syntune::demand_failed(#condition, __FILE__, __LINE__))
