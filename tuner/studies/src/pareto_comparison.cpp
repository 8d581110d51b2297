#include "syntune/studies/pareto_comparison.hpp"

#include <tbb/global_control.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <limits>
#include <sstream>

#include "syntune/core/errors.hpp"
#include "syntune/core/trace.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/tuner/pareto_job.hpp"
#include "syntune/tuner/pareto_objective.hpp"
#include "syntune/tuner/tuning_job.hpp"

namespace syntune::studies {

using namespace syntune::optimisers;
using namespace syntune::tuner;
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string num(double v, int digits = 6) {
  if (!std::isfinite(v)) return v > 0 ? "none" : "-";
  std::ostringstream os;
  os << std::setprecision(digits) << v;
  return os.str();
}

std::string one_line(const std::string& s) {
  std::string out;
  for (char c : s) out += (c == '\n' || c == '\r') ? ' ' : c;
  return out;
}

// The level range every variant reaches: [max_v min f2, min_v max f2] over its seeds' fronts.
std::vector<double> levels_from_fronts(ParetoComparison& c, int count) {
  // per variant, the median over its seeds of each front's smallest and largest f2: the
  // range its median seed reaches
  double lo = -kInf, hi = kInf;
  for (std::size_t v = 0; v < c.variants.size(); ++v) {
    std::vector<double> mins, maxs;
    for (const FrontRun& r : c.runs) {
      if (r.variant != v || r.seed == 0 || r.holdout_front.empty()) continue;
      double a = kInf, b = -kInf;
      for (const ObjectiveVector& f : r.holdout_front) {
        a = std::min(a, f[1]);
        b = std::max(b, f[1]);
      }
      mins.push_back(a);
      maxs.push_back(b);
    }
    if (mins.empty()) {  // no front on the held-out set: it reaches no level
      c.notes.push_back(c.variants[v] +
                        " has no front on the held-out set; the levels span the others'");
      continue;
    }
    lo = std::max(lo, statistic(mins).median);
    hi = std::min(hi, statistic(maxs).median);
  }
  if (!std::isfinite(lo) || !std::isfinite(hi)) return {};
  if (lo > hi) {  // the ranges do not overlap: span the gap between them
    std::swap(lo, hi);
    c.notes.push_back("the variants' fronts reach no common range of " + c.objectives[1] +
                      ": the levels span the gap between them");
  }
  std::vector<double> out;
  for (int k = 0; k < count; ++k)
    out.push_back(count == 1 ? hi : lo + (hi - lo) * k / static_cast<double>(count - 1));
  out.erase(std::unique(out.begin(), out.end()), out.end());  // a range of one value
  return out;
}

LevelVerdict judge(const ParetoComparison& c, double level) {
  LevelVerdict out;
  out.level = level;
  for (std::size_t v = 0; v < c.variants.size(); ++v) {
    std::vector<double> t;
    for (const FrontRun& r : c.runs) {
      if (r.variant == v && r.seed != 0) t.push_back(objective_at_level(r.holdout_front, level));
    }
    out.tracking.push_back(statistic(t));
  }
  std::vector<std::size_t> order(c.variants.size());
  for (std::size_t v = 0; v < order.size(); ++v) order[v] = v;
  // a variant without a finished run sorts last (its statistic is empty, not 0)
  const auto key = [&](std::size_t v) {
    return out.tracking[v].available() ? out.tracking[v].median : kInf;
  };
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  out.best = order.front();
  const ComparisonStat& best = out.tracking[out.best];
  if (!best.available() || !std::isfinite(best.median)) {
    out.verdict = "no variant reaches it";
    out.has_best = false;
    return out;
  }
  if (order.size() < 2) {
    out.verdict = "only one variant";
    return out;
  }
  const ComparisonStat& second = out.tracking[order[1]];
  if (std::isfinite(second.median) && second.median - best.median < 1e-3 * std::abs(best.median)) {
    out.verdict = "tie";
    return out;
  }
  bool clear = true;
  for (std::size_t v = 0; v < c.variants.size(); ++v) {
    if (v != out.best && out.tracking[v].available()) clear &= best.max < out.tracking[v].min;
  }
  out.verdict = clear ? "clear" : "by median only";
  return out;
}

void plot_fronts(const fs::path& out, const ParetoComparison& c) {
  static const char* colours[] = {"#1b9e77", "#d95f02", "#7570b3", "#e7298a",
                                  "#66a61e", "#e6ab02", "#a6761d", "#666666"};
  std::ostringstream gp;
  gp << embedded_png_terminal(1000, 700) << "set output 'fronts.png'\n"
     << "set title " << gnuplot_string("Held-out fronts of " + c.name + " (every seed)")
     << " noenhanced\n"
     << "set grid\nset key outside top center horizontal noenhanced\n"
     << "set xlabel " << gnuplot_string(c.objectives[0] + " (held-out)") << " noenhanced\n"
     << "set ylabel " << gnuplot_string(c.objectives[1] + " (held-out)") << " noenhanced\n"
     << "set format x '%g'\nset format y '%g'\n";
  std::string clauses;
  char buf[192];
  int block = 0;
  for (std::size_t v = 0; v < c.variants.size(); ++v) {
    bool titled = false;
    for (const FrontRun& r : c.runs) {
      if (r.variant != v || r.holdout_front.empty()) continue;
      const std::string name = "$run" + std::to_string(++block);
      gp << name << " << EOD\n";
      for (const ObjectiveVector& f : r.holdout_front) {
        std::snprintf(buf, sizeof buf, "%.17g %.17g\n", f[0], f[1]);
        gp << buf;
      }
      gp << "EOD\n";
      const std::string colour = std::string("lc rgb '") + colours[v % 8] + "'";
      const std::string style =
          r.seed == 0 ? "with points pt 2 ps 2 lw 2 " : "with linespoints pt 7 ps 0.6 lw 1 ";
      const std::string title = r.seed == 0 ? c.variants[v] + " (untuned)" : c.variants[v];
      clauses += (clauses.empty() ? "" : ", ") + name + " using 1:2 " + style + colour +
                 (r.seed == 0 || !titled ? " title " + gnuplot_string(title) + " noenhanced"
                                         : std::string(" notitle"));
      titled |= r.seed != 0;
    }
  }
  for (const LevelVerdict& l : c.levels) {
    std::snprintf(buf, sizeof buf,
                  "set arrow from graph 0, first %.17g to graph 1, first %.17g "
                  "nohead dt 3 lc rgb '#909090'\n",
                  l.level, l.level);
    gp << buf;
  }
  if (clauses.empty()) throw std::runtime_error("fronts.png: no front on the held-out set");
  gp << "plot " << clauses << "\nset output\n";
  run_gnuplot(out / "fronts.gnuplot", gp.str());
}

}  // namespace

double objective_at_level(const std::vector<ObjectiveVector>& front, double level) {
  double best = kInf;
  for (const ObjectiveVector& f : front) {
    if (f[1] <= level) best = std::min(best, f[0]);
  }
  return best;
}

ParetoComparison run_pareto_comparison(const ComparisonSpec& spec,
                                       const ComparisonOptions& options) {
  const auto t0 = std::chrono::steady_clock::now();
  if (!spec.pareto) throw InputError(Location(spec.source, "pareto"), "not a comparison of fronts");
  ParetoComparison c;
  c.name = spec.name;
  for (const ObjectiveSpec& f : spec.variants.front().spec.objectives)
    c.objectives.push_back(f.name);
  c.seeds = spec.seeds;
  c.budget = spec.budget;
  c.notes = spec.notes;
  c.levels_given = !spec.pareto_levels.empty();
  c.smoke = spec.smoke;
  for (const ComparisonVariant& v : spec.variants) c.variants.push_back(v.name);
  const std::vector<std::string> folders = plot_file_names("", c.variants, "");

  const fs::path out = options.out_dir;
  refuse_file_as_folder(out);
  prepare_output_folder(out);  // its errors name the folder and the reason
  FolderLock lock(out);
  refuse_taken_output_names(out, {"fronts.csv", "levels.csv", "summary.json", "manifest.json",
                                  "runs/", "*.png", "*.gnuplot"});
  ResultSet set(out, "manifest.json");  // the earlier set's files go; none of it stays

  const int total = static_cast<int>(spec.variants.size()) * spec.seeds;
  int done = 0;
  for (std::size_t v = 0; v < spec.variants.size() && !c.interrupted; ++v) {
    for (int k = 1; k <= spec.seeds; ++k) {
      if (options.stop && options.stop->load()) {
        c.interrupted = true;
        break;
      }
      TuningSpec job = spec.variants[v].spec;
      job.holdout = spec.holdout;
      job.optimiser.portfolio.seed = static_cast<std::uint64_t>(k);
      const fs::path rel = fs::path("runs") / folders[v] / ("seed" + std::to_string(k));
      TuningJobOptions jo;
      jo.out_dir = out / rel;
      jo.stop = options.stop;
      jo.plots = false;
      jo.syntune_version = options.syntune_version;
      jo.evaluator_for = options.evaluator_for;  // each job its own problem broadcast
      jo.min_threads = options.min_threads;
      const ParetoJobResult r = run_pareto_job(job, jo);
      if (r.outcome != TuningOutcome::completed) {
        c.interrupted = true;
        break;
      }
      FrontRun run;
      run.variant = v;
      run.seed = static_cast<std::uint64_t>(k);
      for (const ParetoPoint& p : r.summary.front) {
        if (p.on_holdout_front) run.holdout_front.push_back(p.holdout);
      }
      std::sort(run.holdout_front.begin(), run.holdout_front.end());
      run.simulations = r.summary.simulations;
      run.folder = rel.generic_string();
      c.runs.push_back(std::move(run));
      ++done;
      if (options.progress) options.progress(spec.variants[v].name, run.seed, done, total);
    }
  }
  for (std::size_t v = 0; v < spec.variants.size(); ++v) {
    if (!spec.variants[v].untuned) continue;
    TuningSpec job = spec.variants[v].spec;
    job.holdout = spec.holdout;
    // on the threads a job of this variant runs on (the comparison's --threads)
    const tbb::global_control limit(
        tbb::global_control::max_allowed_parallelism,
        static_cast<std::size_t>(tuning_job_threads(job, options.min_threads)));
    const ParetoObjective holdout(job, job.holdout);
    const VectorEvaluation e = holdout.values_of(job.space.start_values()).evaluation;
    FrontRun run;
    run.variant = v;
    run.seed = 0;
    if (e.feasible) run.holdout_front.push_back(e.values);
    c.runs.push_back(std::move(run));
  }

  // one reference for every front; hypervolumes; the levels and their verdicts
  std::vector<ObjectiveVector> all;
  for (const FrontRun& r : c.runs)
    all.insert(all.end(), r.holdout_front.begin(), r.holdout_front.end());
  const std::vector<ObjectiveSpec>& objectives = spec.variants.front().spec.objectives;
  if (objectives.front().reference) {  // the file's reference (for all or none)
    for (const ObjectiveSpec& f : objectives) c.reference.push_back(*f.reference);
    c.reference_given = true;
  } else if (!all.empty()) {
    c.reference = reference_point(all);
  }
  for (FrontRun& r : c.runs) {
    r.hypervolume = r.holdout_front.empty() || c.reference.empty()
                        ? 0.0
                        : hypervolume(r.holdout_front, c.reference);
  }
  for (std::size_t v = 0; v < c.variants.size(); ++v) {
    std::vector<double> hv;
    for (const FrontRun& r : c.runs) {
      if (r.variant == v && r.seed != 0) hv.push_back(r.hypervolume);
    }
    c.hypervolume.push_back(statistic(hv));
  }
  const std::vector<double> levels =
      c.levels_given ? spec.pareto_levels : levels_from_fronts(c, spec.pareto_level_count);
  for (double level : levels) c.levels.push_back(judge(c, level));
  if (c.interrupted) c.notes.push_back("interrupted: the tables cover the runs that finished");

  // the files; summary.json last
  std::ostringstream fronts, table;
  fronts << "variant,seed," << csv_text(c.objectives[0]) << "," << csv_text(c.objectives[1])
         << "\n";
  for (const FrontRun& r : c.runs) {
    for (const ObjectiveVector& f : r.holdout_front) {
      fronts << csv_text(c.variants[r.variant]) << "," << r.seed << "," << num(f[0], 17) << ","
             << num(f[1], 17) << "\n";
    }
  }
  set.write("fronts.csv", fronts.str());
  table << "level,variant,median,min,max,seeds_reaching,best,verdict\n";
  json levels_json = json::array();
  for (const LevelVerdict& l : c.levels) {
    json row = {{"level", l.level},
                {"best", l.has_best ? json(c.variants[l.best]) : json()},
                {"verdict", l.verdict}};
    json per = json::array();
    for (std::size_t v = 0; v < c.variants.size(); ++v) {
      const ComparisonStat& s = l.tracking[v];
      int reaching = 0;
      for (const FrontRun& r : c.runs) {
        if (r.variant == v && r.seed != 0 &&
            std::isfinite(objective_at_level(r.holdout_front, l.level)))
          ++reaching;
      }
      table << num(l.level, 17) << "," << csv_text(c.variants[v]) << "," << num(s.median, 17) << ","
            << num(s.min, 17) << "," << num(s.max, 17) << "," << reaching << ","
            << (l.has_best && v == l.best ? 1 : 0) << "," << l.verdict << "\n";
      const auto finite = [&](double x) {
        return s.available() && std::isfinite(x) ? json(x) : json();
      };
      per.push_back({{"variant", c.variants[v]},
                     {"median", finite(s.median)},
                     {"min", finite(s.min)},
                     {"max", finite(s.max)},
                     {"seeds_reaching", reaching}});
    }
    row["variants"] = per;
    levels_json.push_back(row);
  }
  set.write("levels.csv", table.str());
  json plots = json::array();
  if (options.plots) {
    try {
      plot_fronts(out, c);
      plots.push_back((out / "fronts.png").string());
    } catch (const std::exception& e) {
      plots.push_back(std::string("plots skipped: ") + e.what());
    }
  }
  json runs = json::array();
  for (const FrontRun& r : c.runs) {
    runs.push_back({{"variant", c.variants[r.variant]},
                    {"seed", r.seed},
                    {"holdout_front", r.holdout_front},
                    {"hypervolume", r.hypervolume},
                    {"simulations", r.simulations},
                    {"folder", r.folder}});
  }
  json hv = json::array();
  for (std::size_t v = 0; v < c.variants.size(); ++v) {
    hv.push_back({{"variant", c.variants[v]},
                  {"median", c.hypervolume[v].median},
                  {"min", c.hypervolume[v].min},
                  {"max", c.hypervolume[v].max},
                  {"seeds", c.hypervolume[v].count}});
  }
  c.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const json summary = {{"kind", "pareto_comparison"},
                        {"name", c.name},
                        {"objectives", c.objectives},
                        {"budget", c.budget},
                        {"seeds", c.seeds},
                        {"smoke", c.smoke},
                        {"reference", c.reference},
                        {"reference_given", c.reference_given},
                        {"hypervolume", hv},
                        {"levels", levels_json},
                        {"levels_given", c.levels_given},
                        {"runs", runs},
                        {"plots", plots},
                        {"notes", c.notes},
                        {"interrupted", c.interrupted},
                        {"seconds", c.seconds}};
  set.write("summary.json", summary.dump(2) + "\n");
  set.adopt_new_files();  // the plot and every Pareto job under runs/
  set.finish({{"syntune_results", 1}, {"command", "compare"}, {"interrupted", c.interrupted}});
  return c;
}

std::string pareto_comparison_text(const ParetoComparison& c) {
  std::ostringstream rep;
  rep << "syntune compare: " << one_line(c.name) << ": held-out fronts of "
      << one_line(c.objectives[0]) << " against " << one_line(c.objectives[1]) << ", "
      << c.variants.size() << " variant(s) x " << c.seeds << " seed(s), budget " << c.budget
      << " simulations each\n";
  if (c.smoke) rep << "smoke mode: a check that the comparison runs, not a result\n";
  rep << "hypervolume on the held-out set (reference "
      << num(c.reference.empty() ? NAN : c.reference[0]) << ", "
      << num(c.reference.empty() ? NAN : c.reference[1])
      << "), median [min, max] over the seeds:\n";
  for (std::size_t v = 0; v < c.variants.size(); ++v) {
    const ComparisonStat& s = c.hypervolume[v];
    if (!s.available()) continue;
    rep << "  " << std::left << std::setw(24) << one_line(c.variants[v]) << std::right
        << std::setw(12) << num(s.median) << "  [" << num(s.min) << ", " << num(s.max) << "]\n";
  }
  if (c.levels.empty()) {
    rep << "no level to compare at: no variant has a front on the held-out set\n";
    return rep.str();
  }
  rep << "at equal " << one_line(c.objectives[1]) << " (held-out), the lowest "
      << one_line(c.objectives[0]) << " each variant's front reaches, median [min, max] over "
      << "the seeds ("
      << (c.levels_given ? "levels from the file"
                         : "levels spanning the range every variant reaches")
      << "):\n";
  rep << std::setw(12) << one_line(c.objectives[1]).substr(0, 11);
  for (const std::string& v : c.variants) rep << std::setw(30) << one_line(v).substr(0, 29);
  rep << "  verdict\n";
  for (const LevelVerdict& l : c.levels) {
    rep << std::setw(12) << num(l.level);
    for (const ComparisonStat& s : l.tracking) {
      const std::string cell =
          s.available() ? num(s.median) + " [" + num(s.min, 4) + ", " + num(s.max, 4) + "]" : "-";
      rep << std::setw(30) << cell;
    }
    rep << "  " << (l.has_best ? one_line(c.variants[l.best]) + ": " : std::string()) << l.verdict
        << "\n";
  }
  rep << "(\"none\": a seed whose front is not that smooth, and as the median, half the seeds "
         "or more; the noise is the seed, a tie is within 0.1 %, \"clear\" means the best "
         "variant's worst seed beats every other seed)\n";
  for (const std::string& n : c.notes) rep << "note: " << one_line(n) << "\n";
  return rep.str();
}

}  // namespace syntune::studies
