#include "report_format.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "syntune/io/report_table.hpp"

namespace syntune::studies::report_format {

std::string printf_number(const char* format, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}

std::string readable_number(double v) {
  if (std::isnan(v)) return "n/a";
  if (std::isinf(v)) return v > 0 ? "not reached" : "-inf";
  return printf_number("%.4g", v);
}

std::string data_number(double v) {
  if (!std::isfinite(v)) return "NaN";
  return printf_number("%.9g", v);
}

std::string with_unit(const std::string& name, const std::string& unit) {
  return unit.empty() ? name : name + " [" + unit + "]";
}

std::string join(const std::vector<std::string>& items, const std::string& separator) {
  std::string s;
  for (std::size_t i = 0; i < items.size(); ++i) s += (i ? separator : "") + items[i];
  return s;
}

std::string read_file_bytes(const std::filesystem::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return {};
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string bullet_list_markdown(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& item : items) s += "- " + markdown_escape(item) + "\n";
  return s + "\n";
}

std::string bullet_list_html(const std::vector<std::string>& items) {
  std::string s = "<ul>\n";
  for (const std::string& item : items) s += "<li>" + html_escape(item) + "</li>\n";
  return s + "</ul>\n";
}

std::string notes_markdown(const std::vector<std::string>& notes) {
  std::string s;
  for (const std::string& n : notes) s += "> note: " + markdown_escape(n) + "\n\n";
  return s;
}

std::string notes_html(const std::vector<std::string>& notes) {
  std::string s;
  for (const std::string& n : notes)
    s += "<p class=\"note\">" + html_escape("note: " + n) + "</p>\n";
  return s;
}

std::string plot_markdown(const std::string& title, const std::string& file,
                          const std::filesystem::path& out_dir) {
  if (std::filesystem::exists(out_dir / file)) {
    return "![" + markdown_escape(title) + "](" + file + ")\n\n";
  }
  return "- " + markdown_escape(title) + ": missing\n";
}

std::string plot_html(const std::string& title, const std::string& file,
                      const std::filesystem::path& out_dir) {
  const std::string png = read_file_bytes(out_dir / file);
  if (png.empty()) return "<p class=\"note\">" + html_escape(title + ": missing") + "</p>\n";
  return "<figure><img alt=\"" + html_escape(title) + "\" src=\"data:image/png;base64," +
         base64_encode(png) + "\"><figcaption>" + html_escape(title) + "</figcaption></figure>\n";
}

std::string html_page_start(const std::string& title, const std::string& style) {
  return "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>" +
         html_escape(title) + "</title>\n<style>" + style + "</style>\n</head>\n<body>\n";
}

}  // namespace syntune::studies::report_format
