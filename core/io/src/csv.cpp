#include "syntune/io/csv.hpp"

#include <fstream>
#include <stdexcept>

namespace syntune {

CsvHeader csv_header_of(const std::vector<std::string>& columns) {
  CsvHeader h{columns, 1};
  for (const std::string& name : columns) {
    for (char c : name) h.lines += c == '\n' ? 1 : 0;  // csv_field keeps it inside quotes
  }
  return h;
}

CsvHeader read_csv_header(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path.string() + ": cannot read");
  const auto malformed = [&](const char* why) {
    return std::runtime_error(path.string() + ": header row is not valid CSV (" + why + ")");
  };
  CsvHeader h;
  std::string field;
  bool quoted = false;  // inside a quoted field
  bool closed = false;  // just after a quoted field's closing quote
  char c;
  while (f.get(c)) {
    if (quoted) {
      if (c == '"' && f.peek() == '"') {
        f.get();
        field += '"';
      } else if (c == '"') {
        quoted = false;
        closed = true;
      } else {
        if (c == '\n') ++h.lines;
        field += c;
      }
    } else if (c == ',' || c == '\n') {
      if (c == '\n' && !field.empty() && field.back() == '\r' && !closed) field.pop_back();
      h.fields.push_back(std::move(field));
      field.clear();
      closed = false;
      if (c == '\n') {
        ++h.lines;
        return h;
      }
    } else if (closed) {
      if (c != '\r' || f.peek() != '\n') throw malformed("text after a closing quote");
    } else if (c == '"') {
      if (!field.empty()) throw malformed("a quote inside an unquoted field");
      quoted = true;
    } else {
      field += c;
    }
  }
  if (quoted) throw malformed("unterminated quoted field");
  if (h.fields.empty() && field.empty() && !closed) throw malformed("empty file");
  h.fields.push_back(std::move(field));
  ++h.lines;
  return h;
}

}  // namespace syntune
