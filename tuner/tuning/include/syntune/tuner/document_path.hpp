#pragma once
// Paths into a JSON document, as a tuning file names the values it tunes:
//
//   controller.c1                        a key
//   controller.c2[1]                     entry 1 of an array (channel 2 of a per-channel gain)
//   controller.mu.inputs.e.sets[1].sigma[0]
//
// A path is a list of segments, each a key or an index. Parsing is strict: keys are
// [A-Za-z0-9_]+, indices are decimal, nothing else is accepted.
#include <cstddef>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

namespace syntune::tuner {

class DocumentPath {
 public:
  using Segment = std::variant<std::string, std::size_t>;

  /// @throws std::invalid_argument with the reason for a malformed path.
  static DocumentPath parse(const std::string& text);
  /// The path of these segments (keys as they are: a tool walking a document's own keys).
  static DocumentPath of(std::vector<Segment> segments);

  const std::vector<Segment>& segments() const { return segments_; }
  const std::string& text() const { return text_; }
  bool empty() const { return segments_.empty(); }
  /// The path without its last segment when that is an index (else itself).
  DocumentPath without_trailing_index() const;
  bool ends_with_index() const;
  std::size_t trailing_index() const;

  /// The value at this path, or nullptr.
  const nlohmann::json* find(const nlohmann::json& document) const;
  nlohmann::json* find(nlohmann::json& document) const;

 private:
  std::vector<Segment> segments_;
  std::string text_;
};

/// Every path to a number in `document` under `prefix` ("controller"), in document
/// order; array entries appear with their index.
std::vector<std::string> numeric_paths(const nlohmann::json& document, const std::string& prefix);

/// The `count` entries of `candidates` closest to `path` (edit distance), for messages.
std::vector<std::string> nearest_paths(const std::string& path,
                                       const std::vector<std::string>& candidates,
                                       std::size_t count = 3);

}  // namespace syntune::tuner
