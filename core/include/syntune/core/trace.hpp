#pragma once
// A time trace: named columns, one row per logged sample, stored row-major.
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace syntune {

class Trace {
 public:
  Trace() = default;
  explicit Trace(std::vector<std::string> columns) : columns_(std::move(columns)) {}

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t column_count() const { return columns_.size(); }
  std::size_t row_count() const { return columns_.empty() ? 0 : values_.size() / columns_.size(); }
  void reserve_rows(std::size_t rows) { values_.reserve(rows * columns_.size()); }
  void append_row(std::span<const double> row) {
    values_.insert(values_.end(), row.begin(), row.end());
  }
  double at(std::size_t row, std::size_t column) const {
    return values_[row * columns_.size() + column];
  }
  /// Index of a column. @throws std::out_of_range if absent.
  std::size_t column(const std::string& name) const;
  std::vector<double> column_values(const std::string& name) const;
  /// Column `index` (0-based, below column_count(): unchecked, as at()), one value per row.
  std::vector<double> column_values(std::size_t index) const;
  /// The header record of a CSV export: every column name through csv_field, joined by
  /// commas, ending in "\n". Names are free text (a plant's channel may be called "a,b"
  /// or carry a newline), so a CSV parser reads back exactly column_count() fields.
  std::string csv_header() const;

 private:
  std::vector<std::string> columns_;
  std::vector<double> values_;
};

/// One CSV field per RFC 4180: `text` as it is, or, if it holds a comma, a double quote,
/// CR or LF, in double quotes with each double quote doubled ("a,b" -> "\"a,b\"").
std::string csv_field(std::string_view text);

/// A text cell of a CSV table a person opens in a spreadsheet (names, labels, paths):
/// csv_field of `text`, with a leading ' when a spreadsheet would take the text for a
/// formula (it starts with =, +, -, @, tab or CR, and is not a number such as "-1.5"), as
/// OWASP's rule for CSV injection says. csv_field alone is for headers syntune reads back.
std::string csv_text(std::string_view text);

}  // namespace syntune
