#include "syntune/studies/comparison_report.hpp"

#include "syntune/studies/comparison.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "syntune/core/trace.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/report_table.hpp"
#include "syntune/io/terminal_text.hpp"

#include "report_format.hpp"

namespace syntune::studies {

NoiseVerdict judge_difference(double difference, double spread, double a, double b) {
  const double d = std::abs(difference);
  if (std::isnan(d)) return NoiseVerdict::unmeasured;
  const double scale = std::max(std::abs(a), std::abs(b));
  if (d == 0.0 || (std::isfinite(scale) && d <= kTieTolerance * scale)) return NoiseVerdict::tie;
  if (spread == 0.0) return NoiseVerdict::unmeasured;
  return d > spread ? NoiseVerdict::beyond : NoiseVerdict::within;
}

NoiseVerdict judge_interval(double low, double high, double a, double b, bool measured) {
  if (std::isnan(low) || std::isnan(high)) return NoiseVerdict::unmeasured;
  const double scale = std::max(std::abs(a), std::abs(b));
  const double tol = std::isfinite(scale) ? kTieTolerance * scale : 0.0;
  if (low >= -tol && high <= tol) return NoiseVerdict::tie;
  if (!measured) return NoiseVerdict::unmeasured;
  // beyond the noise only on the side of the difference itself (a percentile interval of a
  // few seeds can lie on the other side of its point estimate: then nothing is decided)
  const double d = a - b;
  return (low > 0.0 && d > 0.0) || (high < 0.0 && d < 0.0) ? NoiseVerdict::beyond
                                                           : NoiseVerdict::within;
}

const char* to_string(NoiseVerdict verdict) {
  switch (verdict) {
    case NoiseVerdict::tie:
      return "tie";
    case NoiseVerdict::beyond:
      return "beyond the noise";
    case NoiseVerdict::within:
      return "within the noise";
    case NoiseVerdict::unmeasured:
      break;
  }
  return "noise not measured";
}

PairOutcome outcome_of(const ComparisonPair& pair) {
  if (std::isnan(pair.difference)) return PairOutcome::not_decided;
  switch (pair.verdict) {
    case NoiseVerdict::tie:
      return PairOutcome::tie;
    case NoiseVerdict::beyond:
      return pair.difference < 0.0 ? PairOutcome::better : PairOutcome::worse;
    case NoiseVerdict::within:
    case NoiseVerdict::unmeasured:
      break;
  }
  return PairOutcome::not_decided;
}

const char* to_string(PairOutcome outcome) {
  switch (outcome) {
    case PairOutcome::better:
      return "better";
    case PairOutcome::worse:
      return "worse";
    case PairOutcome::tie:
      return "tie";
    case PairOutcome::not_decided:
      break;
  }
  return "not decided";
}

namespace {

// The pairs table's mark of a verdict.
const char* pair_mark(NoiseVerdict verdict) {
  switch (verdict) {
    case NoiseVerdict::tie:
      return "=";
    case NoiseVerdict::beyond:
      return "*";
    case NoiseVerdict::within:
      return "~";
    case NoiseVerdict::unmeasured:
      break;
  }
  return "?";
}

namespace fs = std::filesystem;
using report_format::join;
using report_format::printf_number;
using report_format::readable_number;

// A value for a CSV file: round-trip exact; NaN and inf spelled out.
std::string csv_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  return printf_number("%.17g", v);
}

std::string cell(const ComparisonStat& s) {
  if (!s.available()) return "n/a";
  if (s.count == 1 || s.min == s.max) return readable_number(s.median);
  return readable_number(s.median) + " [" + readable_number(s.min) + "–" + readable_number(s.max) +
         "]";
}

std::string figure_title(const ComparisonFigure& f) {
  return report_format::with_unit(f.channel.empty() ? f.label : f.label + " (" + f.channel + ")",
                                  f.unit);
}

std::string row_title(const ComparisonRow& r) {
  return r.tuned ? r.name : r.name + " (untuned)";
}

std::vector<std::size_t> figures_where(const ComparisonReport& r, bool per_channel,
                                       const std::string& channel) {
  std::vector<std::size_t> out;
  for (std::size_t f = 0; f < r.figures.size(); ++f) {
    if (per_channel ? r.figures[f].channel == channel : r.figures[f].channel.empty()) {
      out.push_back(f);
    }
  }
  return out;
}

std::vector<std::size_t> headline_figures(const ComparisonReport& r) {
  std::vector<std::size_t> out = figures_where(r, false, "");
  for (std::size_t f = 0; f < r.figures.size(); ++f) {
    if (r.figures[f].key == "rmse_e" && !r.figures[f].channel.empty()) out.push_back(f);
  }
  return out;
}

// A row's 95 % bootstrap interval of the median held-out cost, or "n/a".
std::string interval_cell(const ComparisonRow& row) {
  if (std::isnan(row.cost_ci_low)) return "n/a";
  return readable_number(row.cost_ci_low) + "–" + readable_number(row.cost_ci_high);
}

bool any_interval(const ComparisonReport& r) {
  return std::any_of(r.rows.begin(), r.rows.end(),
                     [](const ComparisonRow& x) { return !std::isnan(x.cost_ci_low); });
}

constexpr const char* kIntervalTitle = "held-out cost, 95 % CI (seeds × scenarios)";

// A table of figures per row; with `interval`, the held-out cost's bootstrap interval
// follows figure 0.
ReportTable stats_table(const ComparisonReport& r, const std::string& id,
                        const std::string& caption, const std::vector<std::size_t>& figures,
                        bool interval = false) {
  ReportTable t{id, caption, {"variant"}, {}};
  for (std::size_t f : figures) {
    t.header.push_back(figure_title(r.figures[f]));
    if (interval && f == 0) t.header.push_back(kIntervalTitle);
  }
  for (const ComparisonRow& row : r.rows) {
    std::vector<std::string> cells{row_title(row)};
    for (std::size_t f : figures) {
      cells.push_back(cell(row.stats[f]));
      if (interval && f == 0) cells.push_back(interval_cell(row));
    }
    t.rows.push_back(std::move(cells));
  }
  return t;
}

// Per held-out scenario, each row's cost J_s: median [min–max] over the seeds. None when
// the runs carry no scenario costs.
std::optional<ReportTable> scenario_table(const ComparisonReport& r) {
  if (r.holdout.empty()) return std::nullopt;
  ReportTable t{"scenarios",
                "Each held-out scenario's cost J_s, median [min–max] over the seeds",
                {"variant"},
                {}};
  for (const std::string& h : r.holdout) t.header.push_back(h);
  bool any = false;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    std::vector<std::string> cells{row_title(r.rows[i])};
    for (std::size_t k = 0; k < r.holdout.size(); ++k) {
      std::vector<double> v;
      for (const ComparisonRun& run : r.runs)
        if (run.row == i && k < run.scenario_costs.size()) v.push_back(run.scenario_costs[k]);
      any = any || !v.empty();
      cells.push_back(cell(statistic(v)));
    }
    t.rows.push_back(std::move(cells));
  }
  if (!any) return std::nullopt;
  return t;
}

// What the top rung of a variant's ladder says: converged or not, overfitting or not.
std::string ladder_flags(const LadderCurve& c, long budget) {
  if (c.budgets.size() < 2 || c.budgets.back() != budget) return "ladder incomplete";
  std::string f = c.converged
                      ? "converged (training within 1 % of the rung below)"
                      : "not converged (training changes by more than 1 % from the rung below)";
  if (c.overfits)
    f += "; overfits (held-out cost above the best lower rung's by more than 1 %, training "
         "lower than there)";
  return f;
}

std::vector<ReportTable> all_tables(const ComparisonReport& r) {
  std::vector<ReportTable> tables;
  tables.push_back(stats_table(r, "headline",
                               "Held-out scenarios: median [min–max] over the seeds, and the 95 % "
                               "bootstrap interval of the median held-out cost over seeds and "
                               "held-out scenarios",
                               headline_figures(r), any_interval(r)));
  if (const std::optional<ReportTable> t = scenario_table(r)) tables.push_back(*t);
  for (std::size_t c = 0; c < r.channels.size(); ++c) {
    tables.push_back(stats_table(r, "channel-" + std::to_string(c + 1),
                                 "Channel " + r.channels[c] +
                                     ": held-out metrics (mean over the held-out scenarios), "
                                     "median [min–max] over the seeds",
                                 figures_where(r, true, r.channels[c])));
  }
  {
    ReportTable t{
        "winners",
        "Who wins each figure (lowest median among the tuned variants)",
        {"figure", "winner", "median", "runner-up", "median", "margin", "spread", "verdict"},
        {}};
    for (const ComparisonWinner& w : r.winners) {
      const ComparisonFigure& f = r.figures[w.figure];
      const ComparisonRow& win = r.rows[w.row];
      std::vector<std::string> cells{figure_title(f), w.tie() ? "tie" : row_title(win),
                                     readable_number(win.stats[w.figure].median)};
      if (w.has_runner_up) {
        const ComparisonRow& ru = r.rows[w.runner_up];
        cells.push_back(row_title(ru));
        cells.push_back(readable_number(ru.stats[w.figure].median));
        cells.push_back(
            readable_number(w.margin) +
            (std::isfinite(w.relative) ? " (" + readable_number(100 * w.relative) + " %)" : ""));
        cells.push_back(readable_number(w.spread));
        cells.push_back(to_string(w.verdict));
      } else {
        for (const char* s : {"-", "-", "-", "-", "only one"}) cells.push_back(s);
      }
      t.rows.push_back(std::move(cells));
    }
    tables.push_back(std::move(t));
  }
  {
    ReportTable t{
        "pairwise",
        "Pairs: median(A) − median(B) per figure; * beyond the noise (its 95 % bootstrap "
        "interval over seeds and scenarios excludes 0; without an interval: it exceeds the "
        "larger spread over the seeds), ~ within the noise, = a tie (within 0.1 %), ? no "
        "noise measured (nothing varied)",
        {"A", "B"},
        {}};
    for (const ComparisonFigure& f : r.figures) t.header.push_back(figure_title(f));
    const std::size_t nf = r.figures.size();
    for (std::size_t p = 0; p + nf <= r.pairs.size(); p += nf) {
      const ComparisonPair& first = r.pairs[p];
      std::vector<std::string> cells{row_title(r.rows[first.a]), row_title(r.rows[first.b])};
      for (std::size_t f = 0; f < nf; ++f) {
        const ComparisonPair& q = r.pairs[p + f];
        cells.push_back(std::isnan(q.difference)
                            ? "n/a"
                            : readable_number(q.difference) + " " + pair_mark(q.verdict));
      }
      t.rows.push_back(std::move(cells));
    }
    tables.push_back(std::move(t));
  }
  if (!r.ladder.empty()) {
    ReportTable t{"ladder",
                  "The budget ladder: training and held-out cost, median [min–max] over the "
                  "seeds, at each budget (the anytime curves)",
                  {"variant", "budget", "training cost", "held-out cost", "at the top rung"},
                  {}};
    for (const LadderCurve& c : r.ladder) {
      for (std::size_t k = 0; k < c.budgets.size(); ++k) {
        const bool top = k + 1 == c.budgets.size();
        t.rows.push_back({row_title(r.rows[c.row]), std::to_string(c.budgets[k]),
                          cell(c.training[k]), cell(c.holdout[k]),
                          top ? ladder_flags(c, r.budget) : std::string()});
      }
    }
    tables.push_back(std::move(t));
  }
  {
    ReportTable t{"runs", "Every run: the held-out figures of each seed", {"variant", "seed"}, {}};
    t.header.push_back("training cost");
    t.header.push_back("simulations");
    for (const ComparisonFigure& f : r.figures) t.header.push_back(figure_title(f));
    for (const ComparisonRun& run : r.runs) {
      std::vector<std::string> cells{
          row_title(r.rows[run.row]), run.seed == 0 ? "-" : std::to_string(run.seed),
          readable_number(run.training_cost), std::to_string(run.simulations)};
      for (double v : run.values) cells.push_back(readable_number(v));
      t.rows.push_back(std::move(cells));
    }
    tables.push_back(std::move(t));
  }
  return tables;
}

// What every figure the report shows is (metrics.hpp has the formulas).
std::vector<std::string> figure_definitions() {
  return {
      "held-out cost: each variant's own cost (its tuning file's `cost`) of its tuned gains, "
      "aggregated over the held-out scenarios; a diverged scenario costs the divergence "
      "penalty",
      "held-out divergences: the number of held-out scenarios on which the run diverged",
      "RMSE e: sqrt(mean e²) of the tracking error e = y − y_ref over the run; NMSE: 100 Σe² / "
      "Σ(y_ref − mean y_ref)², in %",
      "TV(u): Σ|u_k − u_(k−1)| from chatter_from on; HF share: the share of the power of u "
      "above the high-frequency cut-off, in %",
      "ripple RMS and peak-to-peak of u: of r = u − lowpass(u) from chatter_from on, in u's "
      "unit: a chattering or sample-rate limit cycle shows here even when its power share is "
      "small",
      "max|u|: the largest |u|; effort: ∫u² dt; convergence time: when |e| enters its band for "
      "good (not reached: never)",
      "per channel, the figures are the weighted means over the held-out scenarios that did "
      "not diverge; the median and [min–max] are over the seeds; the 95 % CI of the held-out "
      "cost is a bootstrap over seeds × held-out scenarios"};
}

std::string settings_line(const ComparisonReport& r) {
  std::ostringstream s;
  s << "budget " << r.budget << " simulations per variant and seed, seeds 1.." << r.seeds;
  if (r.smoke) s << "; SMOKE MODE: " << r.smoke_note;
  s << "; held out: ";
  for (std::size_t i = 0; i < r.holdout.size(); ++i) s << (i ? ", " : "") << r.holdout[i];
  return s.str();
}

std::string seconds_line(double seconds) {
  std::ostringstream s;
  s << "wall time " << std::fixed << std::setprecision(1) << seconds << " s";
  return s.str();
}

}  // namespace

std::vector<std::string> comparison_verdict(const ComparisonReport& r) {
  std::vector<std::string> lines;
  std::vector<bool> wins(r.rows.size(), false), clear_wins(r.rows.size(), false);
  for (const ComparisonWinner& w : r.winners) {
    const ComparisonFigure& f = r.figures[w.figure];
    const std::string what = figure_title(f);
    const ComparisonRow& win = r.rows[w.row];
    const double m = win.stats[w.figure].median;
    std::ostringstream s;
    if (!w.has_runner_up) {
      s << what << ": only " << row_title(win) << " has a value (" << readable_number(m) << ").";
    } else if (w.tie()) {
      // every tuned row whose median ties with the winner's, not only the runner-up
      std::vector<std::string> tied;
      for (const ComparisonRow& x : r.rows) {
        if (!x.tuned || !x.stats[w.figure].available()) continue;
        const double v = x.stats[w.figure].median;
        const double scale = std::max(std::abs(v), std::abs(m));
        if (v == m || (std::isfinite(scale) && std::abs(v - m) <= kTieTolerance * scale))
          tied.push_back(row_title(x));
      }
      if (tied.size() < 2) tied = {row_title(win), row_title(r.rows[w.runner_up])};
      const std::string last = tied.back();
      tied.pop_back();
      s << what << ": " << (tied.size() + 1 == 2 ? "" : "all of ") << join(tied, ", ") << " and "
        << last << " tie at " << readable_number(m) << " (median, within "
        << readable_number(100 * kTieTolerance) << " %"
        << (std::isnan(w.ci_low)
                ? std::string()
                : ", the whole 95 % bootstrap interval of the difference, [" +
                      readable_number(w.ci_low) + ", " + readable_number(w.ci_high) + "]")
        << "): no winner.";
    } else {
      const ComparisonRow& ru = r.rows[w.runner_up];
      wins[w.row] = true;
      if (std::isinf(ru.stats[w.figure].median)) {  // "against not reached" reads wrongly
        s << what << ": " << row_title(win) << " is the only one whose median reaches it ("
          << readable_number(m) << "); the runner-up, " << row_title(ru)
          << ", does not reach it in at least half of its runs";
      } else {
        s << what << ": " << row_title(win) << " wins with a median of " << readable_number(m)
          << " against " << readable_number(ru.stats[w.figure].median) << " for " << row_title(ru)
          << " (the runner-up)";
      }
      if (std::isfinite(w.margin)) s << ", " << readable_number(w.margin) << " lower";
      if (std::isfinite(w.relative)) s << " (" << readable_number(100 * w.relative) << " %)";
      const bool ci = !std::isnan(w.ci_low);
      const std::string interval =
          ci ? "[" + readable_number(w.ci_low) + ", " + readable_number(w.ci_high) + "]" : "";
      if (ci && w.verdict == NoiseVerdict::beyond) {
        clear_wins[w.row] = true;
        s << "; the 95 % bootstrap interval of the difference over seeds and held-out "
             "scenarios, "
          << interval << ", excludes 0.";
      } else if (ci && w.verdict == NoiseVerdict::within) {
        s << "; this is within the noise: the 95 % bootstrap interval of the difference over "
             "seeds and held-out scenarios, "
          << interval << ", holds 0.";
      } else if (ci && w.verdict == NoiseVerdict::unmeasured) {
        s << "; neither the seeds nor the held-out scenarios changed either result, so no noise "
             "is measured and the difference is not evidence of a better law.";
      } else if (w.verdict == NoiseVerdict::beyond) {
        clear_wins[w.row] = true;
        s << "; the difference exceeds the spread over the seeds (" << readable_number(w.spread)
          << ").";
      } else if (w.verdict == NoiseVerdict::unmeasured) {
        s << "; the seeds did not change either result (spread 0), so the tuning's noise is "
             "not measured and the difference is not evidence of a better law.";
      } else {
        s << "; this is within the noise: the spread over the seeds is "
          << (std::isinf(w.spread) ? std::string("unbounded (some runs never reach it)")
                                   : readable_number(w.spread))
          << ".";
      }
    }
    lines.push_back(s.str());
  }
  std::vector<std::string> none, unclear;
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    if (!r.rows[i].tuned) continue;
    if (!wins[i]) {
      none.push_back(r.rows[i].name);
    } else if (!clear_wins[i]) {
      unclear.push_back(r.rows[i].name);
    }
  }
  if (!none.empty()) lines.push_back("Win nothing: " + join(none, ", ") + ".");
  if (!r.ladder.empty()) {
    std::vector<std::string> unconverged, overfitting, incomplete;
    for (const LadderCurve& c : r.ladder) {
      if (c.budgets.size() < 2 || c.budgets.back() != r.budget) {
        incomplete.push_back(r.rows[c.row].name);
        continue;
      }
      if (!c.converged) unconverged.push_back(r.rows[c.row].name);
      if (c.overfits) overfitting.push_back(r.rows[c.row].name);
    }
    std::ostringstream s;
    s << "The verdict is at the top rung of the budget ladder (" << r.budget << " simulations). ";
    if (!incomplete.empty())
      s << "The ladder is incomplete for " << join(incomplete, ", ")
        << " (interrupted): no flag for them. ";
    s << (unconverged.empty()
              ? std::string("Every other variant has converged there (training within "
                            "1 % of the rung below).")
              : "Not converged there (training changes by more than 1 % from the rung below): " +
                    join(unconverged, ", ") + "; a larger budget may reorder them.");
    if (!overfitting.empty())
      s << " Overfits (held-out cost rises with the budget while training falls): "
        << join(overfitting, ", ") << ".";
    lines.push_back(s.str());
  }
  if (!unclear.empty()) {
    lines.push_back("Win only within the noise: " + join(unclear, ", ") + ".");
  }
  return lines;
}

std::string comparison_headline(const ComparisonReport& r) {
  const std::vector<std::size_t> figures = headline_figures(r);
  std::vector<std::vector<std::string>> cells;
  const bool interval = any_interval(r);
  std::vector<std::string> header{"variant"};
  for (std::size_t f : figures) {
    header.push_back(terminal_safe_line(figure_title(r.figures[f])));  // a unit from the plant
    if (interval && f == 0) header.push_back("95 % CI");
  }
  cells.push_back(header);
  for (const ComparisonRow& row : r.rows) {
    // a name as it is shown: a line break cannot add a row, and an escape sequence counts
    // for the columns it takes once shown (the CLI's terminal_safe leaves it as it is)
    std::vector<std::string> line{terminal_safe_line(row_title(row))};
    for (std::size_t f : figures) {
      line.push_back(cell(row.stats[f]));
      if (interval && f == 0) line.push_back(interval_cell(row));
    }
    cells.push_back(std::move(line));
  }
  // widths in code points, so the en dash counts as one column
  const auto width = [](const std::string& s) {
    std::size_t n = 0;
    for (unsigned char c : s) n += (c & 0xC0) != 0x80;
    return n;
  };
  std::vector<std::size_t> widths(header.size(), 0);
  for (const auto& line : cells) {
    for (std::size_t i = 0; i < line.size(); ++i) widths[i] = std::max(widths[i], width(line[i]));
  }
  std::ostringstream out;
  for (const auto& line : cells) {
    for (std::size_t i = 0; i < line.size(); ++i) {
      const std::string pad(widths[i] - width(line[i]), ' ');
      out << (i == 0 ? line[i] + pad : "  " + pad + line[i]);
    }
    out << "\n";
  }
  return out.str();
}

namespace {

// report.md: the settings, the verdict, the notes, every table and every plot.
std::string comparison_markdown(const ComparisonReport& r, const std::vector<ReportTable>& tables,
                                const std::vector<std::string>& verdict, const fs::path& out_dir) {
  std::ostringstream m;
  m << "# Comparison: " << markdown_escape(r.name) << "\n\n";
  if (!r.description.empty()) m << markdown_escape(r.description) << "\n\n";
  m << markdown_escape(settings_line(r)) << "; " << seconds_line(r.seconds) << ".\n\n";
  m << "## Verdict\n\n" << report_format::bullet_list_markdown(verdict);
  m << report_format::notes_markdown(r.notes);
  m << "## Tables\n\n";
  for (const ReportTable& t : tables) m << table_markdown(t);
  m << "## The figures\n\n" << report_format::bullet_list_markdown(figure_definitions());
  m << "## Plots\n\n";
  for (const ComparisonPlot& p : r.plots)
    m << report_format::plot_markdown(p.title, p.file, out_dir);
  return m.str();
}

// report.html: the same as report.md, with every image embedded so the page opens offline.
std::string comparison_html(const ComparisonReport& r, const std::vector<ReportTable>& tables,
                            const std::vector<std::string>& verdict, const fs::path& out_dir) {
  std::ostringstream h;
  h << report_format::html_page_start("syntune compare: " + r.name, report_format::kReportStyle)
    << "<h1>" << html_escape("Comparison: " + r.name) << "</h1>\n";
  if (!r.description.empty()) h << "<p>" << html_escape(r.description) << "</p>\n";
  h << "<p>" << html_escape(settings_line(r) + "; " + seconds_line(r.seconds)) << ".</p>\n";
  h << "<h2>Verdict</h2>\n" << report_format::bullet_list_html(verdict);
  h << report_format::notes_html(r.notes);
  h << "<h2>Tables</h2>\n";
  for (const ReportTable& t : tables) h << table_html(t);
  h << "<h2>The figures</h2>\n" << report_format::bullet_list_html(figure_definitions());
  h << "<h2>Plots</h2>\n";
  for (const ComparisonPlot& p : r.plots) h << report_format::plot_html(p.title, p.file, out_dir);
  h << "</body>\n</html>\n";
  return h.str();
}

// summary.csv: per row and figure the median, min, max and count of its runs.
std::string summary_csv(const ComparisonReport& r) {
  std::ostringstream s;
  s << "variant,tuned,figure,channel,median,min,max,count\n";
  for (const ComparisonRow& row : r.rows) {
    for (std::size_t f = 0; f < r.figures.size(); ++f) {
      const ComparisonStat& st = row.stats[f];
      s << csv_text(row.name) << "," << (row.tuned ? 1 : 0) << "," << r.figures[f].key << ","
        << csv_text(r.figures[f].channel) << "," << (st.available() ? csv_number(st.median) : "")
        << "," << (st.available() ? csv_number(st.min) : "") << ","
        << (st.available() ? csv_number(st.max) : "") << "," << st.count << "\n";
    }
  }
  return s.str();
}

// runs.csv: every run with its training cost, simulations and held-out figures.
std::string runs_csv(const ComparisonReport& r) {
  std::ostringstream s;
  s << "variant,tuned,seed,training_cost,simulations";
  for (const ComparisonFigure& f : r.figures) {
    s << "," << csv_text(f.channel.empty() ? f.key : f.key + "[" + f.channel + "]");
  }
  s << "\n";
  for (const ComparisonRun& run : r.runs) {
    const ComparisonRow& row = r.rows[run.row];
    s << csv_text(row.name) << "," << (row.tuned ? 1 : 0) << "," << run.seed << ","
      << csv_number(run.training_cost) << "," << run.simulations;
    for (double v : run.values) s << "," << csv_number(v);
    s << "\n";
  }
  return s.str();
}

// ladder.csv: every run of the budget ladder.
std::string ladder_csv(const ComparisonReport& r) {
  std::ostringstream s;
  s << "variant,budget,seed,training_cost,holdout_cost\n";
  for (const LadderRun& x : r.ladder_runs)
    s << csv_text(r.rows[x.row].name) << "," << x.budget << "," << x.seed << ","
      << csv_number(x.training_cost) << "," << csv_number(x.holdout_cost) << "\n";
  return s.str();
}

// pairwise.csv: every pair of rows and figure, the difference of medians against the spread.
std::string pairwise_csv(const ComparisonReport& r) {
  std::ostringstream s;
  s << "a,a_tuned,b,b_tuned,figure,channel,difference,spread,exceeds,verdict,outcome,ci_low,"
       "ci_high\n";
  for (const ComparisonPair& p : r.pairs) {
    const ComparisonRow& a = r.rows[p.a];
    const ComparisonRow& b = r.rows[p.b];
    s << csv_text(a.name) << "," << (a.tuned ? 1 : 0) << "," << csv_text(b.name) << ","
      << (b.tuned ? 1 : 0) << "," << r.figures[p.figure].key << ","
      << csv_text(r.figures[p.figure].channel) << "," << csv_number(p.difference) << ","
      << csv_number(p.spread) << "," << (p.verdict == NoiseVerdict::beyond ? 1 : 0) << ","
      << to_string(p.verdict) << "," << to_string(outcome_of(p)) << "," << csv_number(p.ci_low)
      << "," << csv_number(p.ci_high) << "\n";
  }
  return s.str();
}

}  // namespace

void write_comparison_report(const ComparisonReport& r, const fs::path& out_dir) {
  const std::vector<ReportTable> tables = all_tables(r);
  const std::vector<std::string> verdict = comparison_verdict(r);
  write_file_atomically(out_dir / "report.md", comparison_markdown(r, tables, verdict, out_dir));
  write_file_atomically(out_dir / "report.html", comparison_html(r, tables, verdict, out_dir));
  // the tables as CSV (no timing: byte-identical for the same comparison)
  write_file_atomically(out_dir / "summary.csv", summary_csv(r));
  write_file_atomically(out_dir / "runs.csv", runs_csv(r));
  write_file_atomically(out_dir / "pairwise.csv", pairwise_csv(r));
  if (!r.ladder_runs.empty()) write_file_atomically(out_dir / "ladder.csv", ladder_csv(r));
}

}  // namespace syntune::studies
