#pragma once
// Internal to syntune::studies: the number formats and the Markdown/HTML pieces that the
// comparison and the reproduction reports share (not a public header).
#include <filesystem>
#include <string>
#include <vector>

namespace syntune::studies::report_format {

/// The style sheet of every study's report.html.
/// The page never grows wider than its body (1200 px): a wide or long table scrolls inside
/// its own box.
inline constexpr const char* kReportStyle =
    "body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:1em 0;font-size:0.9em;display:block;"
    "max-width:100%;max-height:40em;overflow:auto}"
    "th,td{border:1px solid #bbb;padding:0.25em 0.5em;text-align:right}"
    "th[scope=row]{text-align:left}caption{text-align:left;font-weight:bold;margin:0.3em 0}"
    "img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}.note{color:#a33}";

/// `v` printed through the printf `format` (one double conversion, e.g. "%.9g").
std::string printf_number(const char* format, double v);

/// A value for people: 4 significant digits; NaN "n/a"; +inf "not reached"; -inf "-inf".
std::string readable_number(double v);

/// A value in a plot's data (a data file or an inline block): 9 significant digits; any
/// non-finite value "NaN".
std::string data_number(double v);

/// "theta1 [rad]": a name with its unit in brackets, or the name alone when the unit is "".
std::string with_unit(const std::string& name, const std::string& unit);

/// The strings joined with `separator` between them.
std::string join(const std::vector<std::string>& items, const std::string& separator);

/// The whole content of a file; empty when it cannot be read.
std::string read_file_bytes(const std::filesystem::path& path);

/// A bulleted Markdown list of the items (escaped), then a blank line.
std::string bullet_list_markdown(const std::vector<std::string>& items);
/// An HTML <ul> of the items (escaped).
std::string bullet_list_html(const std::vector<std::string>& items);

/// One "> note: ..." Markdown paragraph per note.
std::string notes_markdown(const std::vector<std::string>& notes);
/// One <p class="note"> paragraph per note.
std::string notes_html(const std::vector<std::string>& notes);

/// A plot in report.md: the image, or "- title: missing" when the PNG is not in out_dir.
std::string plot_markdown(const std::string& title, const std::string& file,
                          const std::filesystem::path& out_dir);
/// A plot in report.html: the PNG embedded as base64 in a <figure>, or a "missing" note.
std::string plot_html(const std::string& title, const std::string& file,
                      const std::filesystem::path& out_dir);

/// The start of report.html up to and including <body>: doctype, <title>, the style sheet.
std::string html_page_start(const std::string& title, const std::string& style);

}  // namespace syntune::studies::report_format
