#include "syntune/io/report_table.hpp"

#include <sstream>

namespace syntune {

std::string html_escape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&#39;";
        break;
      default:
        // control characters other than tab and line feed are not valid HTML text
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') {
          out += ' ';
        } else {
          out += c;
        }
    }
  }
  return out;
}

std::string base64_encode(const std::string& bytes) {
  static constexpr char kAlphabet[] =
      "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8) |
                       static_cast<unsigned char>(bytes[i + 2]);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += kAlphabet[v & 63];
  }
  if (i + 1 == bytes.size()) {
    const unsigned v = static_cast<unsigned char>(bytes[i]) << 16;
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == bytes.size()) {
    const unsigned v = (static_cast<unsigned char>(bytes[i]) << 16) |
                       (static_cast<unsigned char>(bytes[i + 1]) << 8);
    out += kAlphabet[(v >> 18) & 63];
    out += kAlphabet[(v >> 12) & 63];
    out += kAlphabet[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string markdown_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|' || c == '[' || c == ']' || c == '\\' || c == '<' || c == '>' || c == '&') {
      // a table's cell ends at |; [text](url) and ![alt](url) would be a live link or a
      // remote image from user text; < and & would start raw HTML or an entity; a
      // backslash could undo any of these escapes. CommonMark's backslash escapes show
      // the character itself, so report.md holds no HTML entities.
      out += '\\';
      out += c;
    } else if (c == '\n' || c == '\r' || c == '\t') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string table_html(const ReportTable& t) {
  std::ostringstream h;
  h << "<table id=\"" << html_escape(t.id) << "\">\n<caption>" << html_escape(t.caption)
    << "</caption>\n<thead><tr>";
  for (const std::string& c : t.header) h << "<th>" << html_escape(c) << "</th>";
  h << "</tr></thead>\n<tbody>\n";
  for (const auto& r : t.rows) {
    h << "<tr>";
    for (std::size_t i = 0; i < r.size(); ++i) {
      h << (i == 0 ? "<th scope=\"row\">" : "<td>") << html_escape(r[i])
        << (i == 0 ? "</th>" : "</td>");
    }
    h << "</tr>\n";
  }
  h << "</tbody>\n</table>\n";
  return h.str();
}

std::string table_markdown(const ReportTable& t) {
  std::ostringstream m;
  m << "**" << markdown_escape(t.caption) << "**\n\n|";
  for (const std::string& c : t.header) m << " " << markdown_escape(c) << " |";
  m << "\n|";
  for (std::size_t i = 0; i < t.header.size(); ++i) m << (i == 0 ? "---|" : "---:|");
  m << "\n";
  for (const auto& r : t.rows) {
    m << "|";
    for (const std::string& c : r) m << " " << markdown_escape(c) << " |";
    m << "\n";
  }
  m << "\n";
  return m.str();
}

}  // namespace syntune
