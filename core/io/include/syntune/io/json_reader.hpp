#pragma once
// Strict reading of JSON objects: every error names the file and the full key path,
// unknown keys are errors (with the allowed ones listed), missing keys take the
// documented default the caller passes.
//
//   JsonObject plant(json, "fintsc.json", "plant");
//   std::string type = plant.string("type", "robot2dof");
//   plant.finish();   // throws on any key not read
//
// Resolution: a JsonObject given a `resolved` sink writes into it every key it reads,
// with the value in effect: the file's value, or the default the caller passed. So the
// loader, where each default is written once, also produces the resolved document
// (`syntune resolve`), in which every tunable value has a visible path.
#include <filesystem>
#include <istream>
#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/core/errors.hpp"

namespace syntune {

class JsonObject {
 public:
  /// @throws InputError if `value` is not an object. `resolved`, if given, receives
  /// every key read with its value in effect (see above); it must outlive this object.
  JsonObject(const nlohmann::json& value, std::string source, std::string path,
             nlohmann::json* resolved = nullptr);

  bool has(const std::string& key) const;
  /// Marks `key` as known; returns it or nullptr when absent.
  const nlohmann::json* get(const std::string& key);
  const nlohmann::json& require(const std::string& key);

  double number(const std::string& key, double fallback);
  std::optional<double> optional_number(const std::string& key);
  /// An integer in [min, max], checked before any conversion (a huge or fractional
  /// value is an error naming the key, never undefined behaviour).
  long integer(const std::string& key, long fallback, long min = std::numeric_limits<long>::min(),
               long max = std::numeric_limits<long>::max());
  bool boolean(const std::string& key, bool fallback);
  std::string string(const std::string& key, const std::string& fallback);
  /// A string that must be one of `allowed`.
  std::string choice(const std::string& key, const std::string& fallback,
                     const std::vector<std::string>& allowed);
  /// A number (applied to all n) or an array of exactly n numbers.
  std::vector<double> numbers(const std::string& key, std::size_t n, double fallback);
  std::optional<std::vector<double>> optional_numbers(const std::string& key, std::size_t n);
  std::optional<JsonObject> object(const std::string& key);
  /// The object at `key`, or an empty one when absent (so its defaults are resolved too).
  JsonObject section(const std::string& key);
  /// A child object read from `value` (an array element or a stand-in default) at
  /// `path`, resolving into `slot` (from resolved_slot) when this object resolves.
  JsonObject child(const nlohmann::json& value, const std::string& path,
                   nlohmann::json* slot) const;

  /// The sink's entry for `key` (created), or nullptr when this object does not resolve.
  nlohmann::json* resolved_slot(const std::string& key);
  /// Writes a derived value in effect (e.g. a default table) to the sink, if any.
  void record(const std::string& key, const nlohmann::json& value);

  /// @throws InputError for any key that no accessor asked for.
  void finish() const;

  const std::string& source() const { return source_; }
  const nlohmann::json& raw() const { return value_; }
  const std::string& path() const { return path_; }
  /// The file and the path of `key` (of this object when empty), for errors.
  Location where(const std::string& key = "") const;
  std::string child_path(const std::string& key) const;

 private:
  [[noreturn]] void type_error(const std::string& key, const char* expected) const;

  const nlohmann::json& value_;
  std::string source_;
  std::string path_;
  std::set<std::string> known_;
  nlohmann::json* resolved_ = nullptr;
};

/// "FILE: PATH: missing required key 'KEY'", located at the key.
InputError missing_key_error(const Location& object, const std::string& key);

/// Documents nested deeper than this are refused while parsing.
constexpr int kMaxJsonDepth = 64;

/// The nesting of a value as parse_json counts it: a number or string 0, an object or
/// array 1 + its deepest member. parse_json reads documents up to kMaxJsonDepth + 1.
int json_depth(const nlohmann::json& value);

/// The levels syntune's own files add above a document they embed (gains.json's
/// base_experiment.document, a checkpoint's job.tuning): an input must leave room for
/// them, so that syntune never writes a file it would refuse to read.
constexpr int kEmbeddingDepth = 2;

/// Reads and parses a JSON file: a folder, an unreadable file, invalid JSON, a number
/// beyond a double's range, a key given twice in one object (JSON readers keep one of the
/// two values, silently) or nesting deeper than kMaxJsonDepth is an InputError naming the
/// file (and, for a number or a key, where in it).
nlohmann::json read_json_file(const std::filesystem::path& path);
nlohmann::json parse_json(std::istream& in, const std::string& source);
nlohmann::json parse_json(const std::string& text, const std::string& source);

/// At most `max_chars` of `text`, with its length when cut (for messages).
std::string excerpt(const std::string& text, std::size_t max_chars = 80);

/// "number", "string", … for messages.
const char* json_type_name(const nlohmann::json& value);

}  // namespace syntune
