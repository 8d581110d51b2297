#pragma once
// A run's trace file (trace.csv, trace_start.csv, trace_tuned.csv): RFC 4180, a header
// record of the column names, then one record per logged sample with every number the
// shortest text that reads back to the same double, so a trace read back is the trace
// written, bit for bit.
#include <filesystem>
#include <string>

#include "syntune/core/trace.hpp"

namespace syntune {

/// CSV with a header row (Trace::csv_header: names quoted per RFC 4180 where needed);
/// each number the shortest text that reads back to the same double (std::to_chars).
std::string trace_to_csv(const Trace& trace);

/// A trace file as trace_to_csv writes it: the header record, then one number per field.
/// @throws std::runtime_error naming the file and the record if it cannot be read, is not
/// valid CSV, holds a field that is not a number or a record of another width, or has no
/// data row.
Trace read_trace_csv(const std::filesystem::path& path);

}  // namespace syntune
