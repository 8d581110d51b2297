#include "syntune/core/trace.hpp"

#include <algorithm>
#include <cstdlib>
#include <stdexcept>

namespace syntune {

std::size_t Trace::column(const std::string& name) const {
  auto it = std::find(columns_.begin(), columns_.end(), name);
  if (it == columns_.end()) throw std::out_of_range("trace has no column '" + name + "'");
  return static_cast<std::size_t>(it - columns_.begin());
}

std::vector<double> Trace::column_values(const std::string& name) const {
  return column_values(column(name));
}

std::vector<double> Trace::column_values(std::size_t index) const {
  std::vector<double> out(row_count());
  for (std::size_t r = 0; r < out.size(); ++r) out[r] = at(r, index);
  return out;
}

std::string Trace::csv_header() const {
  std::string out;
  for (std::size_t c = 0; c < columns_.size(); ++c) {
    if (c) out += ',';
    out += csv_field(columns_[c]);
  }
  return out + '\n';
}

std::string csv_text(std::string_view text) {
  if (text.empty()) return {};
  const char first = text.front();
  bool formula = first == '=' || first == '@' || first == '\t' || first == '\r';
  if (first == '+' || first == '-') {
    const std::string s(text);
    char* end = nullptr;
    (void)std::strtod(s.c_str(), &end);
    formula = s.size() == 1 || end != s.c_str() + s.size();  // not a number as a whole
  }
  return formula ? csv_field("'" + std::string(text)) : csv_field(text);
}

std::string csv_field(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

}  // namespace syntune
