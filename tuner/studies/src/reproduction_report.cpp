#include "syntune/studies/reproduction_report.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "syntune/core/trace.hpp"
#include "syntune/experiment/run_report.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/studies/comparison_report.hpp"

namespace syntune {

namespace {

namespace fs = std::filesystem;

std::string read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  if (!f) return {};
  std::ostringstream s;
  s << f.rdbuf();
  return s.str();
}

bool valid_id(const std::string& id) {
  return !id.empty() && id.size() <= 96 && std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

void check(const ReproductionReport& r) {
  std::set<std::string> ids{"claims"};
  for (const ReproductionSection& s : r.sections) {
    for (const ReproductionTable& t : s.tables) {
      if (!valid_id(t.id))
        throw std::invalid_argument("table id '" + t.id + "': not [A-Za-z0-9_-]");
      if (!ids.insert(t.id).second) throw std::invalid_argument("table id '" + t.id + "' twice");
      for (const auto& row : t.rows) {
        if (row.size() != t.header.size()) {
          throw std::invalid_argument("table " + t.id + ": a row with " +
                                      std::to_string(row.size()) + " cells for " +
                                      std::to_string(t.header.size()) + " columns");
        }
      }
    }
  }
}

std::string to_csv(const std::vector<std::string>& header,
                   const std::vector<std::vector<std::string>>& rows) {
  std::ostringstream s;
  for (std::size_t i = 0; i < header.size(); ++i) s << (i ? "," : "") << csv_field(header[i]);
  s << "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) s << (i ? "," : "") << csv_field(r[i]);
    s << "\n";
  }
  return s.str();
}

std::string join(const std::vector<std::string>& v, const std::string& sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? sep : "") + v[i];
  return s;
}

std::string settings_line(const ReproductionReport& r) {
  std::ostringstream s;
  s << (r.smoke ? "Smoke mode" : "Full run");
  if (r.smoke && !r.smoke_note.empty()) s << " (" << r.smoke_note << ")";
  s << "; tuned gains " << (r.retuned ? "re-tuned by this run (--retune)" : "as shipped");
  char buf[64];
  std::snprintf(buf, sizeof buf, "; wall time %.1f s", r.seconds);
  s << buf;
  return s.str();
}

std::vector<std::string> claim_header() {
  return {"claim", "verdict", "why", "decided by", "evidence"};
}

std::vector<std::vector<std::string>> claim_rows(const ReproductionReport& r) {
  std::vector<std::vector<std::string>> rows;
  for (const ReproductionClaim& c : r.claims) {
    rows.push_back(
        {c.claim, to_string(c.verdict), c.summary, join(c.figures, ", "), join(c.evidence, "; ")});
  }
  return rows;
}

constexpr const char* kStyle =
    "body{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}"
    "table{border-collapse:collapse;margin:1em 0;font-size:0.9em}"
    "th,td{border:1px solid #bbb;padding:0.25em 0.5em;text-align:right}"
    "th[scope=row]{text-align:left}caption{text-align:left;font-weight:bold;margin:0.3em 0}"
    "img{max-width:100%;border:1px solid #ddd;margin:0.5em 0}.note{color:#a33}"
    ".holds{color:#161}.does-not-hold{color:#a11}.cannot-be-checked{color:#666}"
    "section{border-top:2px solid #ccc;margin-top:2em}";

const char* verdict_class(ClaimVerdict v) {
  switch (v) {
    case ClaimVerdict::holds:
      return "holds";
    case ClaimVerdict::does_not_hold:
      return "does-not-hold";
    case ClaimVerdict::cannot_be_checked:
      break;
  }
  return "cannot-be-checked";
}

}  // namespace

const char* to_string(ClaimVerdict verdict) {
  switch (verdict) {
    case ClaimVerdict::holds:
      return "holds";
    case ClaimVerdict::does_not_hold:
      return "does not hold";
    case ClaimVerdict::cannot_be_checked:
      break;
  }
  return "cannot be checked";
}

void write_reproduction_report(const ReproductionReport& r, const fs::path& out_dir) {
  check(r);

  // ---- report.md
  {
    std::ostringstream m;
    m << "# " << markdown_escape(r.title) << "\n\n";
    if (!r.description.empty()) m << markdown_escape(r.description) << "\n\n";
    m << markdown_escape(settings_line(r)) << ".\n\n";
    for (const std::string& n : r.notes) m << "> note: " << markdown_escape(n) << "\n\n";
    for (const ReproductionSection& s : r.sections) {
      m << "## " << markdown_escape(s.title) << "\n\n";
      if (!s.description.empty()) m << markdown_escape(s.description) << "\n\n";
      if (!s.choices.empty()) {
        m << "Settings the paper leaves unstated, as chosen here:\n\n";
        for (const std::string& c : s.choices) m << "- " << markdown_escape(c) << "\n";
        m << "\n";
      }
      if (!s.findings.empty()) {
        m << "What happened:\n\n";
        for (const std::string& f : s.findings) m << "- " << markdown_escape(f) << "\n";
        m << "\n";
      }
      for (const ReproductionTable& t : s.tables) m << table_markdown(t);
      for (const ReproductionPlot& p : s.plots) {
        if (fs::exists(out_dir / p.file)) {
          m << "![" << markdown_escape(p.title) << "](" << p.file << ")\n\n";
        } else {
          m << "- " << markdown_escape(p.title) << ": missing\n";
        }
      }
      m << "\n";
    }
    m << "## The paper's claims\n\n";
    for (const ReproductionClaim& c : r.claims) {
      m << "- **" << markdown_escape(c.claim) << "**: " << to_string(c.verdict) << ". "
        << markdown_escape(c.summary);
      if (!c.figures.empty()) m << " Decided by " << markdown_escape(join(c.figures, ", ")) << ".";
      m << "\n";
      for (const std::string& e : c.evidence) m << "  - " << markdown_escape(e) << "\n";
    }
    m << "\n";
    write_file_atomically(out_dir / "report.md", m.str());
  }

  // ---- report.html: every image embedded, so the page opens offline
  {
    std::ostringstream h;
    h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<title>"
      << html_escape("syntune reproduce: " + r.title) << "</title>\n<style>" << kStyle
      << "</style>\n</head>\n<body>\n<h1>" << html_escape(r.title) << "</h1>\n";
    if (!r.description.empty()) h << "<p>" << html_escape(r.description) << "</p>\n";
    h << "<p>" << html_escape(settings_line(r)) << ".</p>\n";
    for (const std::string& n : r.notes) {
      h << "<p class=\"note\">" << html_escape("note: " + n) << "</p>\n";
    }
    for (const ReproductionSection& s : r.sections) {
      h << "<section id=\"" << html_escape("section-" + s.id) << "\">\n<h2>" << html_escape(s.title)
        << "</h2>\n";
      if (!s.description.empty()) h << "<p>" << html_escape(s.description) << "</p>\n";
      if (!s.choices.empty()) {
        h << "<p>Settings the paper leaves unstated, as chosen here:</p>\n<ul>\n";
        for (const std::string& c : s.choices) h << "<li>" << html_escape(c) << "</li>\n";
        h << "</ul>\n";
      }
      if (!s.findings.empty()) {
        h << "<p>What happened:</p>\n<ul>\n";
        for (const std::string& f : s.findings) h << "<li>" << html_escape(f) << "</li>\n";
        h << "</ul>\n";
      }
      for (const ReproductionTable& t : s.tables) h << table_html(t);
      for (const ReproductionPlot& p : s.plots) {
        const std::string png = read_bytes(out_dir / p.file);
        if (png.empty()) {
          h << "<p class=\"note\">" << html_escape(p.title + ": missing") << "</p>\n";
          continue;
        }
        h << "<figure><img alt=\"" << html_escape(p.title) << "\" src=\"data:image/png;base64,"
          << base64_encode(png) << "\"><figcaption>" << html_escape(p.title)
          << "</figcaption></figure>\n";
      }
      h << "</section>\n";
    }
    h << "<section id=\"claims\">\n<h2>The paper's claims</h2>\n<ul>\n";
    for (const ReproductionClaim& c : r.claims) {
      h << "<li><strong>" << html_escape(c.claim) << "</strong>: <span class=\""
        << verdict_class(c.verdict) << "\">" << html_escape(to_string(c.verdict)) << "</span>. "
        << html_escape(c.summary);
      if (!c.figures.empty()) h << " Decided by " << html_escape(join(c.figures, ", ")) << ".";
      if (!c.evidence.empty()) {
        h << "\n<ul>\n";
        for (const std::string& e : c.evidence) h << "<li>" << html_escape(e) << "</li>\n";
        h << "</ul>\n";
      }
      h << "</li>\n";
    }
    h << "</ul>\n";
    ReproductionTable claims{"claims", "The paper's claims", claim_header(), claim_rows(r)};
    h << table_html(claims) << "</section>\n</body>\n</html>\n";
    write_file_atomically(out_dir / "report.html", h.str());
  }

  // ---- the tables as CSV (no timing)
  for (const ReproductionSection& s : r.sections) {
    for (const ReproductionTable& t : s.tables) {
      write_file_atomically(out_dir / (t.id + ".csv"), to_csv(t.header, t.rows));
    }
  }
  write_file_atomically(out_dir / "claims.csv", to_csv(claim_header(), claim_rows(r)));
}

}  // namespace syntune
