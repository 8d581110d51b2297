#include "syntune/io/json_reader.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <fstream>
#include <iterator>
#include <set>
#include <sstream>
#include <utility>
#include <vector>

#include "syntune/core/errors.hpp"

namespace syntune {

std::string excerpt(const std::string& text, std::size_t max_chars) {
  if (text.size() <= max_chars) return text;
  return text.substr(0, max_chars) + "... (" + std::to_string(text.size()) + " characters)";
}

nlohmann::json read_json_file(const std::filesystem::path& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError(Location(path.string(), ""), "is a folder, not a JSON file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(Location(path.string(), ""), "cannot open the file");
  return parse_json(in, path.string());
}

namespace {

// Where the parser is: one frame per open object or array, the key or index being read.
// Kept from the parser's events, so that an error the lexer raises inside a value (a number
// beyond a double's range) names the key it belongs to.
class ParsePosition {
 public:
  explicit ParsePosition(std::string source) : source_(std::move(source)) {}

  void on(nlohmann::json::parse_event_t event, const nlohmann::json& parsed) {
    using Event = nlohmann::json::parse_event_t;
    switch (event) {
      case Event::object_start:
      case Event::array_start:
        frames_.push_back({event == Event::array_start, "", 0});
        break;
      case Event::key: {
        Frame& f = frames_.back();
        f.key = parsed.get<std::string>();
        // JSON would keep the last of two equal keys: a silent choice between two values
        if (!f.keys.insert(f.key).second) {
          throw InputError(location(source_),
                           "given twice in one object (a JSON reader keeps only one of "
                           "them): give it once");
        }
        break;
      }
      case Event::object_end:
      case Event::array_end:
        frames_.pop_back();
        element_done();
        break;
      case Event::value:
        element_done();
        break;
    }
  }

  /// The path of the value being read ("scenario.Ts", "c[1]"), "" at the top.
  Location location(const std::string& source) const {
    Location at(source, "");
    for (const Frame& f : frames_) {
      if (f.is_array) at = at.index(f.read);
      if (!f.is_array && !f.key.empty()) at = at.key(f.key);
    }
    return at;
  }

 private:
  struct Frame {
    bool is_array;
    std::string key;
    std::size_t read;  ///< an array: elements read so far, the index of the one being read
    std::set<std::string> keys = {};  ///< an object: its keys so far
  };
  std::string source_;
  void element_done() {
    if (!frames_.empty() && frames_.back().is_array) ++frames_.back().read;
  }
  std::vector<Frame> frames_;
};

/// The library's words without its "[json.exception.parse_error.101] " tag.
std::string without_library_tag(const std::string& what) {
  const std::string tag = "[json.exception.";
  if (what.compare(0, tag.size(), tag) != 0) return what;
  const std::size_t end = what.find("] ");
  return end == std::string::npos ? what : what.substr(end + 2);
}

}  // namespace

nlohmann::json parse_json(std::istream& in, const std::string& source) {
  // The nesting depth is bounded while parsing (the parser itself is iterative), so no
  // later recursive copy, walk or destruction of the document can exhaust the stack.
  ParsePosition position(source);
  const auto depth_guard = [&](int depth, nlohmann::json::parse_event_t event,
                               nlohmann::json& parsed) {
    if (depth > kMaxJsonDepth) {
      throw InputError(Location(source, ""),
                       "JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
    }
    position.on(event, parsed);
    return true;
  };
  // nlohmann's lexer takes a NUL byte for the end of the input: what follows one would be
  // dropped unread (`{...}\0garbage` parsed as `{...}`), so a NUL is refused where it is
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (const std::size_t nul = text.find('\0'); nul != std::string::npos) {
    const std::size_t line_start = text.rfind('\n', nul);
    const std::size_t line = 1 + static_cast<std::size_t>(std::count(
                                     text.begin(), text.begin() + static_cast<long>(nul), '\n'));
    const std::size_t column = nul - (line_start == std::string::npos ? 0 : line_start + 1) + 1;
    throw InputError(Location(source, ""), "not valid JSON: a NUL byte at line " +
                                               std::to_string(line) + ", column " +
                                               std::to_string(column) + " (a JSON file is text)");
  }
  try {
    return nlohmann::json::parse(text, depth_guard);
  } catch (const nlohmann::json::out_of_range& e) {
    // a number beyond a double's range (1e309): "number overflow parsing '1e309'", at the
    // key it was read for
    const Location at = position.location(source);
    const std::string words = without_library_tag(e.what());
    if (at.path.empty()) throw InputError(at, "not valid JSON: " + excerpt(words, 240));
    throw InputError(at,
                     "a number beyond a double's range (|x| <= 1.8e308): " + excerpt(words, 240));
  } catch (const nlohmann::json::parse_error& e) {
    // "parse error at line 4, column 23: syntax error while parsing value - unexpected ',';
    // expected ..."; bounded, since the token last read (quoted in the message) can be as
    // long as the file
    throw InputError(Location(source, ""),
                     "not valid JSON: " + excerpt(without_library_tag(e.what()), 240));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(Location(source, ""),
                     "not valid JSON: " + excerpt(without_library_tag(e.what()), 240));
  }
}

nlohmann::json parse_json(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  return parse_json(in, source);
}

int json_depth(const nlohmann::json& value) {
  if (!value.is_structured()) return 0;
  int deepest = 0;
  for (const nlohmann::json& member : value) deepest = std::max(deepest, json_depth(member));
  return 1 + deepest;  // bounded: parse_json refused anything deeper than kMaxJsonDepth + 1
}

InputError missing_key_error(const Location& object, const std::string& key) {
  return InputError::worded(object.key(key), "missing required key",
                            object.text() + ": missing required key '" + key + "'");
}

const char* json_type_name(const nlohmann::json& v) {
  if (v.is_null()) return "null";
  if (v.is_boolean()) return "boolean";
  if (v.is_number()) return "number";
  if (v.is_string()) return "string";
  if (v.is_array()) return "array";
  return "object";
}

JsonObject::JsonObject(const nlohmann::json& value, std::string source, std::string path,
                       nlohmann::json* resolved)
    : value_(value), source_(std::move(source)), path_(std::move(path)), resolved_(resolved) {
  if (!value_.is_object()) {
    throw InputError(where(), std::string("expected an object, got ") + json_type_name(value_));
  }
  if (resolved_ && !resolved_->is_object()) *resolved_ = nlohmann::json::object();
}

nlohmann::json* JsonObject::resolved_slot(const std::string& key) {
  return resolved_ ? &(*resolved_)[key] : nullptr;
}

void JsonObject::record(const std::string& key, const nlohmann::json& value) {
  if (resolved_) (*resolved_)[key] = value;
}

namespace {
// JSON has no infinities: a non-finite default (an absent limit) stays unwritten.
bool recordable(double v) {
  return std::isfinite(v);
}
}  // namespace

JsonObject JsonObject::child(const nlohmann::json& value, const std::string& path,
                             nlohmann::json* slot) const {
  if (slot && !value.is_object()) slot = nullptr;
  if (slot && !slot->is_object()) *slot = nlohmann::json::object();
  return JsonObject(value, source_, path, slot);
}

JsonObject JsonObject::section(const std::string& key) {
  static const nlohmann::json empty = nlohmann::json::object();
  const nlohmann::json* v = get(key);
  if (v && !v->is_object()) type_error(key, "an object");
  return JsonObject(v ? *v : empty, source_, child_path(key), resolved_slot(key));
}

std::string JsonObject::child_path(const std::string& key) const {
  return path_.empty() ? key : path_ + "." + key;
}

Location JsonObject::where(const std::string& key) const {
  return {source_, key.empty() ? path_ : child_path(key)};
}

bool JsonObject::has(const std::string& key) const {
  return value_.contains(key);
}

const nlohmann::json* JsonObject::get(const std::string& key) {
  known_.insert(key);
  auto it = value_.find(key);
  if (it == value_.end()) return nullptr;
  if (resolved_) (*resolved_)[key] = *it;  // child readers refine it with their defaults
  return &*it;
}

const nlohmann::json& JsonObject::require(const std::string& key) {
  const nlohmann::json* v = get(key);
  if (!v) throw missing_key_error(where(), key);
  return *v;
}

void JsonObject::type_error(const std::string& key, const char* expected) const {
  throw InputError(where(key),
                   std::string("expected ") + expected + ", got " + json_type_name(value_.at(key)));
}

double JsonObject::number(const std::string& key, double fallback) {
  const double v = optional_number(key).value_or(fallback);
  if (recordable(v)) record(key, v);
  return v;
}

std::optional<double> JsonObject::optional_number(const std::string& key) {
  const nlohmann::json* v = get(key);
  if (!v) return std::nullopt;
  if (!v->is_number()) type_error(key, "a number");
  return v->get<double>();
}

long JsonObject::integer(const std::string& key, long fallback, long min, long max) {
  const nlohmann::json* v = get(key);
  if (!v) {
    record(key, fallback);
    return fallback;
  }
  const std::string range =
      "an integer in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  // checked as a number in range before any conversion: no overflow, no wrong echo
  if (v->is_number_unsigned()) {
    const auto u = v->get<std::uint64_t>();
    if (u <= static_cast<std::uint64_t>(max) && static_cast<long>(u) >= min)
      return static_cast<long>(u);
  } else if (v->is_number_integer()) {
    const auto i = v->get<std::int64_t>();
    if (i >= min && i <= max) return static_cast<long>(i);
  } else if (v->is_number()) {
    const double d = v->get<double>();
    if (std::isfinite(d) && std::floor(d) == d && d >= static_cast<double>(min) &&
        d <= static_cast<double>(max)) {
      return static_cast<long>(d);
    }
  } else {
    type_error(key, range.c_str());
  }
  throw InputError(where(key), excerpt(v->dump()) + ": expected " + range,
                   InputError::Form::equals);
}

bool JsonObject::boolean(const std::string& key, bool fallback) {
  const nlohmann::json* v = get(key);
  if (!v) {
    record(key, fallback);
    return fallback;
  }
  if (!v->is_boolean()) type_error(key, "true or false");
  return v->get<bool>();
}

std::string JsonObject::string(const std::string& key, const std::string& fallback) {
  const nlohmann::json* v = get(key);
  if (!v) {
    record(key, fallback);
    return fallback;
  }
  if (!v->is_string()) type_error(key, "a string");
  return v->get<std::string>();
}

std::string JsonObject::choice(const std::string& key, const std::string& fallback,
                               const std::vector<std::string>& allowed) {
  const std::string s = string(key, fallback);
  for (const std::string& a : allowed) {
    if (a == s) return s;
  }
  std::string list;
  for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + ("'" + a + "'");
  throw InputError(where(key), "'" + excerpt(s) + "' is not one of " + list,
                   InputError::Form::equals);
}

std::optional<std::vector<double>> JsonObject::optional_numbers(const std::string& key,
                                                                std::size_t n) {
  const nlohmann::json* v = get(key);
  if (!v) return std::nullopt;
  if (v->is_number()) return std::vector<double>(n, v->get<double>());
  if (!v->is_array()) type_error(key, "a number or an array of numbers");
  if (v->size() != n) {
    throw InputError(
        where(key), "expected " + std::to_string(n) + " entries, got " + std::to_string(v->size()));
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < n; ++i) {
    const nlohmann::json& e = (*v)[i];
    if (!e.is_number()) {
      throw InputError(where(key).index(i),
                       std::string("expected a number, got ") + json_type_name(e));
    }
    out.push_back(e.get<double>());
  }
  return out;
}

std::vector<double> JsonObject::numbers(const std::string& key, std::size_t n, double fallback) {
  if (auto v = optional_numbers(key, n)) return *v;
  if (recordable(fallback)) record(key, fallback);
  return std::vector<double>(n, fallback);
}

std::optional<JsonObject> JsonObject::object(const std::string& key) {
  const nlohmann::json* v = get(key);
  if (!v) return std::nullopt;
  if (!v->is_object()) type_error(key, "an object");
  return JsonObject(*v, source_, child_path(key), resolved_slot(key));
}

void JsonObject::finish() const {
  for (auto it = value_.begin(); it != value_.end(); ++it) {
    if (known_.count(it.key())) continue;
    std::string list;
    for (const std::string& k : known_) list += (list.empty() ? "" : ", ") + k;
    const std::string allowed = " (allowed here: " + list + ")";
    throw InputError::worded(where(it.key()), "unknown key" + allowed,
                             source_ + ": unknown key '" + child_path(it.key()) + "'" + allowed);
  }
}

}  // namespace syntune
