#pragma once
// The report of `syntune reproduce`: the claims' summary first (each claim's verdict with
// the paper's gains and with syntune's tuned gains, side by side, the reason in a line, and
// how many of the paper's numbers behind it were reproduced within a factor), then one
// section per result of the paper (a table and its figures), then each claim's evidence. Written
// from a plain struct, so the writer can be tested on a synthetic report; nothing here runs a
// simulation.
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
  /// The paper's printed numbers in this section, and how many of them syntune's run with
  /// the paper's gains reproduces within ReproductionReport::reproduced_factor.
  int paper_numbers = 0, reproduced_numbers = 0;
};

enum class ClaimVerdict { holds, does_not_hold, cannot_be_checked };
const char* to_string(ClaimVerdict verdict);

/// One claim of the paper. Both verdicts follow one rule, on the checks run with the
/// paper's printed gains and on those run with syntune's tuned gains: holds when at least
/// one check was decided and every decided check holds, does not hold when a decided check
/// fails, cannot be checked when none was decided. Neither column overrides the other.
struct ReproductionClaim {
  std::string id;                                          ///< "smoother", "robust", ...
  std::string claim;                                       ///< the paper's words, shortened
  ClaimVerdict verdict = ClaimVerdict::cannot_be_checked;  ///< with the paper's gains
  std::string summary;                                     ///< one line: why these verdicts
  std::vector<std::string> evidence;  ///< one line per check: what was compared, result
  std::vector<std::string> figures;   ///< the paper results that decide it ("Table 3", ...)
  ClaimVerdict tuned_verdict = ClaimVerdict::cannot_be_checked;  ///< with the tuned gains
  /// The paper's numbers in the results of `figures`, and how many are reproduced (with
  /// the paper's gains, within ReproductionReport::reproduced_factor).
  int paper_numbers = 0, reproduced_numbers = 0;
};

struct ReproductionReport {
  std::string title = "Reproduction of the AFINTSC paper";
  std::string description;
  bool smoke = false;
  std::string smoke_note;  ///< what the smoke mode changed
  bool retuned = false;    ///< the gains were re-tuned by this run (--retune)
  std::vector<std::string> notes;
  /// What each figure in the tables is, one line each (printed after the sections).
  std::vector<std::string> definitions;
  std::vector<ReproductionSection> sections;
  std::vector<ReproductionClaim> claims;
  /// A paper's number v_p counts as reproduced by syntune's v_s when both are finite and
  /// max(v_s/v_p, v_p/v_s) <= this factor (a run that did not complete reproduces nothing).
  double reproduced_factor = 2.0;
  double seconds = 0.0;  ///< wall time; in report.md/html only, never in the CSV files
};

/// Writes report.md, report.html, one CSV per table and claims.csv into out_dir (each
/// atomically). A missing plot is reported in the page as missing, never referenced.
/// @throws std::invalid_argument for a table id outside [A-Za-z0-9_-] or used twice, or a
/// row with the wrong cell count; std::runtime_error if out_dir is not writable.
void write_reproduction_report(const ReproductionReport& report,
                               const std::filesystem::path& out_dir);

}  // namespace syntune::studies
