#include "syntune/io/csv.hpp"

#include <fstream>
#include <sstream>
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

namespace {

std::string read_whole_file(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path.string() + ": cannot read");
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

// Every record of an RFC 4180 text: quoted fields may hold commas, doubled quotes and line
// breaks; CRLF or LF ends a record; blank lines are skipped.
std::vector<std::vector<std::string>> parse_csv(const std::string& text,
                                                const std::filesystem::path& path) {
  const auto malformed = [&](std::size_t record, const char* why) {
    return std::runtime_error(path.string() + ": record " + std::to_string(record) +
                              " is not valid CSV (" + why + ")");
  };
  std::vector<std::vector<std::string>> records;
  std::vector<std::string> record;
  std::string field;
  bool quoted = false;  // inside a quoted field
  bool closed = false;  // just after a quoted field's closing quote
  const auto end_record = [&] {
    record.push_back(std::move(field));
    field.clear();
    closed = false;
    if (record.size() > 1 || !record.front().empty()) records.push_back(std::move(record));
    record.clear();
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    const char next = i + 1 < text.size() ? text[i + 1] : '\0';
    if (quoted) {
      if (c == '"' && next == '"') {
        field += '"';
        ++i;
      } else if (c == '"') {
        quoted = false;
        closed = true;
      } else {
        field += c;
      }
    } else if (c == ',') {
      record.push_back(std::move(field));
      field.clear();
      closed = false;
    } else if (c == '\n') {
      if (!closed && !field.empty() && field.back() == '\r') field.pop_back();
      end_record();
    } else if (closed) {
      if (c != '\r' || next != '\n')
        throw malformed(records.size() + 1, "text after a closing quote");
    } else if (c == '"') {
      if (!field.empty()) throw malformed(records.size() + 1, "a quote inside an unquoted field");
      quoted = true;
    } else {
      field += c;
    }
  }
  if (quoted) throw malformed(records.size() + 1, "unterminated quoted field");
  if (!field.empty() || !record.empty() || closed) end_record();
  return records;
}

}  // namespace

std::vector<std::vector<std::string>> read_csv_records(const std::filesystem::path& path) {
  return parse_csv(read_whole_file(path), path);
}

}  // namespace syntune
