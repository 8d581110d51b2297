#include "syntune/studies/reproduction_report.hpp"

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

#include "syntune/core/trace.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/studies/comparison_report.hpp"

#include "report_format.hpp"

namespace syntune::studies {

namespace {

namespace fs = std::filesystem;
using report_format::join;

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
  for (std::size_t i = 0; i < header.size(); ++i) s << (i ? "," : "") << csv_text(header[i]);
  s << "\n";
  for (const auto& r : rows) {
    for (std::size_t i = 0; i < r.size(); ++i) s << (i ? "," : "") << csv_text(r[i]);
    s << "\n";
  }
  return s.str();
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

std::string factor_text(double factor) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", factor);
  return buf;
}

// "3 of 4", or "none printed" where the results behind a claim print no number.
std::string reproduced_cell(const ReproductionClaim& c) {
  if (c.paper_numbers == 0) return "none printed";
  return std::to_string(c.reproduced_numbers) + " of " + std::to_string(c.paper_numbers);
}

std::vector<std::string> claim_header(const ReproductionReport& r) {
  return {"claim",
          "with the paper's gains",
          "with syntune's tuned gains",
          "why",
          "paper's numbers within x" + factor_text(r.reproduced_factor),
          "decided by"};
}

std::vector<std::vector<std::string>> claim_rows(const ReproductionReport& r) {
  std::vector<std::vector<std::string>> rows;
  for (const ReproductionClaim& c : r.claims) {
    rows.push_back({c.claim, to_string(c.verdict), to_string(c.tuned_verdict), c.summary,
                    reproduced_cell(c), join(c.figures, ", ")});
  }
  return rows;
}

// claims.csv: the summary's columns and every check's evidence.
std::vector<std::string> claim_csv_header(const ReproductionReport& r) {
  std::vector<std::string> h = claim_header(r);
  h.push_back("evidence");
  return h;
}

std::vector<std::vector<std::string>> claim_csv_rows(const ReproductionReport& r) {
  std::vector<std::vector<std::string>> rows = claim_rows(r);
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i].push_back(join(r.claims[i].evidence, "; "));
  return rows;
}

// How the summary's verdicts are reached, in words.
std::string verdict_rule(const ReproductionReport& r) {
  return "Each claim is decided twice by one rule: on the checks run with the paper's printed "
         "gains, and on those run with gains syntune tuned; neither column overrides the "
         "other. A claim holds when at least one check was decided and every decided check "
         "holds, does not hold when a decided check fails, and cannot be checked when none "
         "was decided. A comparative check is inconclusive when every run it compares failed "
         "(diverged, NMSE above 100 % on a channel, or at the plant's end stop), not decided "
         "when a run it compares with did not complete, and asks for a 1 % margin (\"lower\" "
         "means lower by more than 1 %). A paper's number counts as reproduced when "
         "syntune's, with the paper's gains, is within a factor " +
         factor_text(r.reproduced_factor) + " of it.";
}

// The reproduction report's additions to the shared style sheet.
constexpr const char* kVerdictStyle =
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

namespace {

// One section of report.md: its text, what happened, its tables and its plots.
std::string section_markdown(const ReproductionSection& s, const fs::path& out_dir) {
  std::ostringstream m;
  m << "## " << markdown_escape(s.title) << "\n\n";
  if (!s.description.empty()) m << markdown_escape(s.description) << "\n\n";
  if (!s.choices.empty()) {
    m << "Settings the paper leaves unstated, as chosen here:\n\n"
      << report_format::bullet_list_markdown(s.choices);
  }
  if (!s.findings.empty()) {
    m << "What happened:\n\n" << report_format::bullet_list_markdown(s.findings);
  }
  for (const ReproductionTable& t : s.tables) m << table_markdown(t);
  for (const ReproductionPlot& p : s.plots)
    m << report_format::plot_markdown(p.title, p.file, out_dir);
  m << "\n";
  return m.str();
}

// report.md: the settings, the notes, the claims' summary, every section, then the claims'
// evidence.
std::string reproduction_markdown(const ReproductionReport& r, const fs::path& out_dir) {
  std::ostringstream m;
  m << "# " << markdown_escape(r.title) << "\n\n";
  if (!r.description.empty()) m << markdown_escape(r.description) << "\n\n";
  m << markdown_escape(settings_line(r)) << ".\n\n";
  m << report_format::notes_markdown(r.notes);
  m << "## The paper's claims: what holds\n\n"
    << markdown_escape(verdict_rule(r)) << "\n\n"
    << table_markdown(
           ReproductionTable{"claims", "The paper's claims", claim_header(r), claim_rows(r)});
  for (const ReproductionSection& s : r.sections) m << section_markdown(s, out_dir);
  if (!r.definitions.empty())
    m << "## The figures\n\n" << report_format::bullet_list_markdown(r.definitions);
  m << "## The paper's claims: the evidence\n\n";
  for (const ReproductionClaim& c : r.claims) {
    m << "- **" << markdown_escape(c.claim) << "**: " << to_string(c.verdict)
      << " with the paper's gains, " << to_string(c.tuned_verdict) << " with the tuned gains. "
      << markdown_escape(c.summary);
    if (!c.figures.empty()) m << " Decided by " << markdown_escape(join(c.figures, ", ")) << ".";
    m << "\n";
    for (const std::string& e : c.evidence) m << "  - " << markdown_escape(e) << "\n";
  }
  m << "\n";
  return m.str();
}

// One <section> of report.html, with its plots embedded.
std::string section_html(const ReproductionSection& s, const fs::path& out_dir) {
  std::ostringstream h;
  h << "<section id=\"" << html_escape("section-" + s.id) << "\">\n<h2>" << html_escape(s.title)
    << "</h2>\n";
  if (!s.description.empty()) h << "<p>" << html_escape(s.description) << "</p>\n";
  if (!s.choices.empty()) {
    h << "<p>Settings the paper leaves unstated, as chosen here:</p>\n"
      << report_format::bullet_list_html(s.choices);
  }
  if (!s.findings.empty()) {
    h << "<p>What happened:</p>\n" << report_format::bullet_list_html(s.findings);
  }
  for (const ReproductionTable& t : s.tables) h << table_html(t);
  for (const ReproductionPlot& p : s.plots) h << report_format::plot_html(p.title, p.file, out_dir);
  h << "</section>\n";
  return h.str();
}

std::string verdict_span(ClaimVerdict v) {
  return std::string("<span class=\"") + verdict_class(v) + "\">" + html_escape(to_string(v)) +
         "</span>";
}

// The claims' summary <section> of report.html, first on the page: the rule, then the table.
std::string claims_summary_html(const ReproductionReport& r) {
  std::ostringstream h;
  h << "<section id=\"claims-summary\">\n<h2>The paper's claims: what holds</h2>\n<p>"
    << html_escape(verdict_rule(r)) << "</p>\n"
    << table_html(ReproductionTable{"claims", "The paper's claims", claim_header(r), claim_rows(r)})
    << "<p>The evidence for each claim is at the <a href=\"#claims\">end of the page</a>.</p>\n"
    << "</section>\n";
  return h.str();
}

// The claims' evidence <section> of report.html, last: each claim with its checks.
std::string claims_html(const ReproductionReport& r) {
  std::ostringstream h;
  h << "<section id=\"claims\">\n<h2>The paper's claims: the evidence</h2>\n<ul>\n";
  for (const ReproductionClaim& c : r.claims) {
    h << "<li><strong>" << html_escape(c.claim) << "</strong>: " << verdict_span(c.verdict)
      << " with the paper's gains, " << verdict_span(c.tuned_verdict) << " with the tuned gains. "
      << html_escape(c.summary);
    if (!c.figures.empty()) h << " Decided by " << html_escape(join(c.figures, ", ")) << ".";
    if (!c.evidence.empty()) h << "\n" << report_format::bullet_list_html(c.evidence);
    h << "</li>\n";
  }
  h << "</ul>\n</section>\n";
  return h.str();
}

// report.html: every image embedded, so the page opens offline.
std::string reproduction_html(const ReproductionReport& r, const fs::path& out_dir) {
  std::ostringstream h;
  h << report_format::html_page_start("syntune reproduce: " + r.title,
                                      std::string(report_format::kReportStyle) + kVerdictStyle)
    << "<h1>" << html_escape(r.title) << "</h1>\n";
  if (!r.description.empty()) h << "<p>" << html_escape(r.description) << "</p>\n";
  h << "<p>" << html_escape(settings_line(r)) << ".</p>\n";
  h << report_format::notes_html(r.notes) << claims_summary_html(r);
  for (const ReproductionSection& s : r.sections) h << section_html(s, out_dir);
  if (!r.definitions.empty())
    h << "<section id=\"figures\">\n<h2>The figures</h2>\n"
      << report_format::bullet_list_html(r.definitions) << "</section>\n";
  h << claims_html(r) << "</body>\n</html>\n";
  return h.str();
}

}  // namespace

void write_reproduction_report(const ReproductionReport& r, const fs::path& out_dir) {
  check(r);
  write_file_atomically(out_dir / "report.md", reproduction_markdown(r, out_dir));
  write_file_atomically(out_dir / "report.html", reproduction_html(r, out_dir));
  // the tables as CSV (no timing)
  for (const ReproductionSection& s : r.sections) {
    for (const ReproductionTable& t : s.tables) {
      write_file_atomically(out_dir / (t.id + ".csv"), to_csv(t.header, t.rows));
    }
  }
  write_file_atomically(out_dir / "claims.csv", to_csv(claim_csv_header(r), claim_csv_rows(r)));
}

}  // namespace syntune::studies
