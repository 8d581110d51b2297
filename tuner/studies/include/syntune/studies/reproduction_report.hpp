#pragma once
// The report of `syntune reproduce`: one section per result of the paper (a table and
// its figures), then the paper's claims, each marked holds / does not hold / cannot be
// checked with the figures that decide it. Written from a plain struct, so the writer can
// be tested on a synthetic report; nothing here runs a simulation.
//
//   report.html   one self-contained page, every plot embedded as a base64 data: URI
//   report.md     the same text and tables; plots linked as files of the folder
//   <table id>.csv  one per table (RFC 4180), and claims.csv
//
// User text is HTML-escaped in report.html and quoted per RFC 4180 in the CSV files. The
// CSV files hold no timing, so two runs of the same reproduction give the same files.
#include <filesystem>
#include <string>
#include <vector>
#include "syntune/io/report_table.hpp"

namespace syntune::studies {

/// A table of text cells. `id` names its CSV file and its HTML id: [A-Za-z0-9_-] only
/// (the writer refuses others), unique in the report.
using ReproductionTable = ReportTable;  ///< each row as many cells as the header

struct ReproductionPlot {
  std::string title;
  std::string file;  ///< a PNG relative to the output folder
};

struct ReproductionSection {
  std::string id;         ///< the reproduction file's name, e.g. "arm_table3"
  std::string title;      ///< e.g. "Table 3, Figs. 3-4: the arm, AFINTSC vs NTSMC"
  std::string paper_ref;  ///< e.g. "Table 3, Figs. 3-4"
  std::string description;
  std::vector<std::string> choices;   ///< settings the paper leaves unstated, as chosen
  std::vector<std::string> findings;  ///< what happened: divergences with time and reason
  std::vector<ReproductionTable> tables;
  std::vector<ReproductionPlot> plots;
};

enum class ClaimVerdict { holds, does_not_hold, cannot_be_checked };
const char* to_string(ClaimVerdict verdict);

struct ReproductionClaim {
  std::string id;     ///< "smoother", "robust", ...
  std::string claim;  ///< the paper's words, shortened
  ClaimVerdict verdict = ClaimVerdict::cannot_be_checked;
  std::string summary;                ///< one sentence: why this verdict
  std::vector<std::string> evidence;  ///< one line per check: what was compared, result
  std::vector<std::string> figures;   ///< the paper results that decide it ("Table 3", ...)
};

struct ReproductionReport {
  std::string title = "Reproduction of the AFINTSC paper";
  std::string description;
  bool smoke = false;
  std::string smoke_note;  ///< what the smoke mode changed
  bool retuned = false;    ///< the gains were re-tuned by this run (--retune)
  std::vector<std::string> notes;
  std::vector<ReproductionSection> sections;
  std::vector<ReproductionClaim> claims;
  double seconds = 0.0;  ///< wall time; in report.md/html only, never in the CSV files
};

/// Writes report.md, report.html, one CSV per table and claims.csv into out_dir (each
/// atomically). A missing plot is reported in the page as missing, never referenced.
/// @throws std::invalid_argument for a table id outside [A-Za-z0-9_-] or used twice, or a
/// row with the wrong cell count; std::runtime_error if out_dir is not writable.
void write_reproduction_report(const ReproductionReport& report,
                               const std::filesystem::path& out_dir);

}  // namespace syntune::studies
