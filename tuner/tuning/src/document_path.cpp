#include "syntune/tuner/document_path.hpp"

#include <algorithm>
#include <cctype>
#include <stdexcept>

namespace syntune::tuner {

DocumentPath DocumentPath::of(std::vector<Segment> segments) {
  DocumentPath p;
  for (const Segment& s : segments) {
    if (const auto* key = std::get_if<std::string>(&s)) {
      p.text_ += (p.text_.empty() ? "" : ".") + *key;
    } else {
      p.text_ += "[" + std::to_string(std::get<std::size_t>(s)) + "]";
    }
  }
  p.segments_ = std::move(segments);
  return p;
}

DocumentPath DocumentPath::parse(const std::string& text) {
  DocumentPath p;
  p.text_ = text;
  std::size_t i = 0;
  const auto key_char = [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) != 0 || c == '_';
  };
  while (i < text.size()) {
    if (text[i] == '[') {
      const std::size_t close = text.find(']', i);
      if (close == std::string::npos || close == i + 1 || close - i > 7) {
        throw std::invalid_argument("expected an index [0-999999] at character " +
                                    std::to_string(i + 1));
      }
      std::size_t value = 0;
      for (std::size_t k = i + 1; k < close; ++k) {
        if (!std::isdigit(static_cast<unsigned char>(text[k]))) {
          throw std::invalid_argument("index at character " + std::to_string(i + 1) +
                                      " is not a whole number");
        }
        value = value * 10 + static_cast<std::size_t>(text[k] - '0');
      }
      if (p.segments_.empty()) throw std::invalid_argument("a path starts with a key");
      p.segments_.emplace_back(value);
      i = close + 1;
      if (i < text.size() && text[i] == '.') {
        ++i;
        if (i == text.size()) throw std::invalid_argument("the path ends with '.'");
      }
      continue;
    }
    std::size_t end = i;
    while (end < text.size() && key_char(text[end])) ++end;
    if (end == i) {
      throw std::invalid_argument("unexpected character at " + std::to_string(i + 1) +
                                  " (keys are letters, digits and _)");
    }
    p.segments_.emplace_back(text.substr(i, end - i));
    i = end;
    if (i < text.size() && text[i] == '.') {
      ++i;
      if (i == text.size()) throw std::invalid_argument("the path ends with '.'");
    } else if (i < text.size() && text[i] != '[') {
      throw std::invalid_argument("unexpected character at " + std::to_string(i + 1));
    }
  }
  if (p.segments_.empty()) throw std::invalid_argument("empty path");
  return p;
}

bool DocumentPath::ends_with_index() const {
  return !segments_.empty() && std::holds_alternative<std::size_t>(segments_.back());
}

std::size_t DocumentPath::trailing_index() const {
  return std::get<std::size_t>(segments_.back());
}

DocumentPath DocumentPath::without_trailing_index() const {
  DocumentPath p = *this;
  if (ends_with_index()) {
    p.segments_.pop_back();
    p.text_ = p.text_.substr(0, p.text_.rfind('['));
  }
  return p;
}

namespace {
template <class Json>
Json* find_in(Json& document, const std::vector<DocumentPath::Segment>& segments) {
  Json* at = &document;
  for (const auto& s : segments) {
    if (const auto* key = std::get_if<std::string>(&s)) {
      if (!at->is_object()) return nullptr;
      auto it = at->find(*key);
      if (it == at->end()) return nullptr;
      at = &*it;
    } else {
      const std::size_t i = std::get<std::size_t>(s);
      if (!at->is_array() || i >= at->size()) return nullptr;
      at = &(*at)[i];
    }
  }
  return at;
}

void collect(const nlohmann::json& v, const std::string& path, std::vector<std::string>& out) {
  if (v.is_number()) {
    out.push_back(path);
  } else if (v.is_object()) {
    for (auto it = v.begin(); it != v.end(); ++it) collect(*it, path + "." + it.key(), out);
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i)
      collect(v[i], path + "[" + std::to_string(i) + "]", out);
  }
}

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}
}  // namespace

const nlohmann::json* DocumentPath::find(const nlohmann::json& document) const {
  return find_in(document, segments_);
}

nlohmann::json* DocumentPath::find(nlohmann::json& document) const {
  return find_in(document, segments_);
}

std::vector<std::string> numeric_paths(const nlohmann::json& document, const std::string& prefix) {
  std::vector<std::string> out;
  const nlohmann::json* at = DocumentPath::parse(prefix).find(document);
  if (at) collect(*at, prefix, out);
  return out;
}

std::vector<std::string> nearest_paths(const std::string& path,
                                       const std::vector<std::string>& candidates,
                                       std::size_t count) {
  std::vector<std::pair<std::size_t, std::string>> ranked;
  for (const std::string& c : candidates) ranked.emplace_back(edit_distance(path, c), c);
  std::stable_sort(ranked.begin(), ranked.end(),
                   [](const auto& a, const auto& b) { return a.first < b.first; });
  std::vector<std::string> out;
  for (std::size_t i = 0; i < ranked.size() && i < count; ++i) out.push_back(ranked[i].second);
  return out;
}

}  // namespace syntune::tuner
