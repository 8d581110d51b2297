#pragma once
// Reading CSV (RFC 4180) as syntune writes it: the header record of a trace or a table, or
// every record of a file.
#include <filesystem>
#include <string>
#include <vector>

namespace syntune {

/// The first record of a CSV file, parsed per RFC 4180 (quoted fields may hold commas,
/// doubled quotes and line breaks), and the physical lines it spans.
/// @throws std::runtime_error if the file cannot be read or the record is malformed.
struct CsvHeader {
  std::vector<std::string> fields;
  int lines = 0;
};
CsvHeader read_csv_header(const std::filesystem::path& path);

/// The header record Trace::csv_header() writes for `columns`, as read_csv_header would
/// read it back (the fields, and the lines a name with a line break makes it span): what a
/// writer that still holds the trace uses, instead of reading its own file back.
CsvHeader csv_header_of(const std::vector<std::string>& columns);

/// Every record of a CSV file per RFC 4180: quoted fields may hold commas, doubled quotes
/// and line breaks; CRLF or LF ends a record; blank lines are skipped.
/// @throws std::runtime_error naming the file (and the record) if it cannot be read or a
/// record is malformed.
std::vector<std::vector<std::string>> read_csv_records(const std::filesystem::path& path);

}  // namespace syntune
