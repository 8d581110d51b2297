#include "syntune/experiment/trace_csv.hpp"

#include <charconv>
#include <stdexcept>
#include <string>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/io/csv.hpp"

namespace syntune {

std::string trace_to_csv(const Trace& trace) {
  std::string out = trace.csv_header();
  out.reserve(out.size() + trace.row_count() * trace.column_count() * 12 + 256);
  char buf[32];
  for (std::size_t r = 0; r < trace.row_count(); ++r) {
    for (std::size_t c = 0; c < trace.column_count(); ++c) {
      if (c) out += ',';
      // the shortest text that reads back to the same double
      const char* end = std::to_chars(buf, buf + sizeof buf, trace.at(r, c)).ptr;
      out.append(buf, static_cast<std::size_t>(end - buf));
    }
    out += '\n';
  }
  return out;
}

Trace read_trace_csv(const std::filesystem::path& path) {
  const std::vector<std::vector<std::string>> records = read_csv_records(path);
  if (records.empty()) throw std::runtime_error(path.string() + ": empty file");
  Trace trace(records.front());
  std::vector<double> row(records.front().size());
  for (std::size_t r = 1; r < records.size(); ++r) {
    const auto bad = [&](const std::string& why) {
      return std::runtime_error(path.string() + ": record " + std::to_string(r + 1) + ": " + why);
    };
    if (records[r].size() != row.size())
      throw bad(std::to_string(records[r].size()) + " fields, the header has " +
                std::to_string(row.size()));
    for (std::size_t c = 0; c < row.size(); ++c) {
      const std::string& field = records[r][c];
      const char* end = field.data() + field.size();
      const auto [ptr, ec] = std::from_chars(field.data(), end, row[c]);
      if (ec != std::errc() || ptr != end || field.empty())
        throw bad("field " + std::to_string(c + 1) + " '" + printable(field) + "' is not a number");
    }
    trace.append_row(row);
  }
  if (trace.row_count() == 0) throw std::runtime_error(path.string() + ": no data row to plot");
  return trace;
}

}  // namespace syntune
