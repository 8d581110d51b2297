#pragma once
// Tables and text for the HTML and Markdown reports: escaping that keeps user text data,
// and base64 for plots embedded in a self-contained page.
#include <string>
#include <vector>

namespace syntune {

/// A table of a report: a header and rows of cells (each as many as the header).
struct ReportTable {
  std::string id;
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

/// The table as HTML (every cell escaped; the first cell of a row is its header) and as
/// Markdown (cells through markdown_escape, numbers right-aligned).
std::string table_html(const ReportTable& table);
std::string table_markdown(const ReportTable& table);

/// Text for a Markdown paragraph or table cell: | [ ] \ < > & backslash-escaped (CommonMark
/// shows the character itself: no link, no raw HTML, no HTML entity), line breaks and tabs
/// as spaces.
std::string markdown_escape(const std::string& text);

/// Text as HTML character data or attribute value: & < > " ' escaped.
std::string html_escape(const std::string& text);

/// RFC 4648 base64 of bytes.
std::string base64_encode(const std::string& bytes);

}  // namespace syntune
