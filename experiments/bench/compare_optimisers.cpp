// The default pipeline (run_portfolio, options built as tuning_job.cpp builds them) against
// each NLopt algorithm alone (run_single_algorithm, same options), at several budgets and
// seeds, on tuning files.
//
//   syntune_compare_optimisers FILE... [--budgets 100,400,1600] [--seeds 5] [--jobs 2]
//                              [--methods portfolio,GN_DIRECT_L,...] [-o DIR]
//
// PAGMO_CMAES is pagmo2's CMA-ES (optimisers/cmaes_search.hpp), run as the NLopt ones are.
//
// Several FILEs are compared one after another, each into DIR/<file's stem>/ (or
// DIR/<folder>_<stem>/ where two FILEs share a stem).
// Writes DIR/compare.csv (file, method, budget, seed, best_cost, simulations, seconds,
// best_stage: where the portfolio's best came from, 2 a polish),
// DIR/compare_medians.csv and DIR/compare.png (median best cost against budget, log-log,
// one line per method), and prints the table of medians. Runs go concurrently on --jobs
// threads; each run is confined to a TBB arena of ONE thread, so every result is a pure
// function of (method, budget, seed) whatever the scheduling.
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <tbb/task_arena.h>

#include "syntune/core/trace.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/optimisers/local_backend.hpp"
#include "syntune/optimisers/portfolio.hpp"
#include "syntune/tuner/experiment_objective.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace fs = std::filesystem;
using namespace syntune;
using namespace syntune::optimisers;
using namespace syntune::tuner;

namespace {

const std::vector<std::string> kAllMethods = {
    "portfolio", "GN_DIRECT_L", "GN_CRS2_LM",    "GN_ISRES",  "GN_ESCH",    "G_MLSL_LDS",
    "LN_BOBYQA", "LN_SBPLX",    "LN_NELDERMEAD", "LN_COBYLA", "PAGMO_CMAES"};

/// The methods compared (--methods; set once, before any run starts).
std::vector<std::string> kMethods = kAllMethods;

struct Run {
  std::size_t method = 0;
  long budget = 0;
  int seed = 0;
  double best_cost = NAN;
  long simulations = 0;
  double seconds = 0.0;
  std::string error;
  /// The portfolio: where its best came from (0 the start, 1 a search, 2 a polish).
  int best_stage = -1;
};

std::vector<long> parse_budgets(const std::string& s) {
  std::vector<long> out;
  std::stringstream in(s);
  std::string item;
  while (std::getline(in, item, ',')) {
    std::size_t used = 0;
    const long b = std::stol(item, &used);
    if (used != item.size() || b <= 0) throw std::invalid_argument("--budgets: bad '" + item + "'");
    out.push_back(b);
  }
  if (out.empty()) throw std::invalid_argument("--budgets: empty");
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::vector<std::string> parse_methods(const std::string& s) {
  std::vector<std::string> out;
  std::stringstream in(s);
  for (std::string item; std::getline(in, item, ',');) {
    if (item.find('+') == std::string::npos &&
        std::find(kAllMethods.begin(), kAllMethods.end(), item) == kAllMethods.end())
      throw std::invalid_argument("--methods: '" + item +
                                  "' is not portfolio or an algorithm name");
    out.push_back(item);
  }
  if (out.empty()) throw std::invalid_argument("--methods: empty");
  return out;
}

PortfolioOptions options_for(const TuningSpec& spec, long budget, int seed) {
  PortfolioOptions po = spec.optimiser.portfolio;  // the tuning file's own
  po.budget = budget;
  po.seed = static_cast<std::uint64_t>(seed);
  po.start = spec.space.to_internal(spec.warm_start ? *spec.warm_start : spec.space.start_values());
  return po;
}

double median(std::vector<double> v) {
  v.erase(std::remove_if(v.begin(), v.end(), [](double x) { return std::isnan(x); }), v.end());
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

std::string number(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

int usage() {
  std::cerr << "usage: syntune_compare_optimisers FILE... [--budgets 100,400,1600] [--seeds 5] "
               "[--jobs 2] [--methods portfolio,GN_DIRECT_L,...] [-o DIR]\n";
  return 2;
}

struct Arguments {
  std::string file;                ///< the one compared now
  std::vector<std::string> files;  ///< every FILE given
  std::vector<long> budgets = {100, 400, 1600};
  int seeds = 5, jobs = 2;
  fs::path out = "compare_out";
};

/// The arguments, or nothing when they ask for the usage (or are not understood).
std::optional<Arguments> parse_arguments(int argc, char** argv) {
  Arguments args;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&]() -> std::string {
      if (i + 1 >= argc) throw std::invalid_argument(a + ": needs a value");
      return argv[++i];
    };
    if (a == "--budgets") {
      args.budgets = parse_budgets(value());
    } else if (a == "--methods") {
      kMethods = parse_methods(value());
    } else if (a == "--seeds") {
      args.seeds = std::stoi(value());
    } else if (a == "--jobs") {
      args.jobs = std::stoi(value());
    } else if (a == "-o") {
      args.out = value();
    } else if (a == "-h" || a == "--help") {
      return std::nullopt;
    } else if (!a.starts_with("-")) {
      args.files.push_back(a);
    } else {
      std::cerr << "unknown argument: " << a << "\n";
      return std::nullopt;
    }
  }
  if (args.files.empty() || args.seeds < 1 || args.jobs < 1) return std::nullopt;
  return args;
}

/// Every (method, budget, seed), in that order.
std::vector<Run> plan_runs(const Arguments& args) {
  std::vector<Run> runs;
  for (std::size_t m = 0; m < kMethods.size(); ++m)
    for (long b : args.budgets)
      for (int s = 1; s <= args.seeds; ++s) {
        Run r;
        r.method = m;
        r.budget = b;
        r.seed = s;
        runs.push_back(r);
      }
  return runs;
}

/// One run, in `arena` (one thread): its best cost, simulations and seconds, or its error.
void execute(Run& r, const TuningSpec& spec, const ExperimentObjective& objective,
             LocalBackend& backend, tbb::task_arena& arena) {
  const PortfolioOptions po = options_for(spec, r.budget, r.seed);
  const auto t0 = std::chrono::steady_clock::now();
  try {
    arena.execute([&] {
      if (kMethods[r.method] == "portfolio") {
        const PortfolioResult res = run_portfolio(objective, backend, po);
        r.best_stage = res.best_stage;
        r.best_cost = res.best_cost;
        r.simulations = static_cast<long>(res.simulations);
      } else if (const auto plus = kMethods[r.method].find('+'); plus != std::string::npos) {
        // A+B@f: A with the share f of the budget, then B from A's best with the rest
        const std::string& m = kMethods[r.method];
        const auto at = m.find('@');
        const std::string a = m.substr(0, plus), b = m.substr(plus + 1, at - plus - 1);
        const double f = at == std::string::npos ? 0.5 : std::stod(m.substr(at + 1));
        PortfolioOptions first = po;
        first.budget = static_cast<std::int64_t>(f * static_cast<double>(po.budget));
        const NloptSearchResult ra = run_single_algorithm(objective, backend, a, first);
        PortfolioOptions second = po;
        second.budget = po.budget - ra.simulations;
        second.start = ra.best_z;
        const NloptSearchResult rb = run_single_algorithm(objective, backend, b, second);
        r.best_cost = std::min(ra.best_cost, rb.best_cost);
        r.simulations = static_cast<long>(ra.simulations + rb.simulations);
      } else {
        const NloptSearchResult res =
            run_single_algorithm(objective, backend, kMethods[r.method], po);
        r.best_cost = res.best_cost;
        r.simulations = static_cast<long>(res.simulations);
      }
    });
  } catch (const std::exception& e) {
    r.error = e.what();
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

/// Runs them all on `jobs` threads, largest budgets first so the last to finish are short
/// ones; returns the wall time, s.
double execute_all(std::vector<Run>& runs, const TuningSpec& spec, int jobs) {
  const ExperimentObjective objective(spec, spec.scenarios);
  std::vector<std::size_t> order(runs.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return runs[a].budget > runs[b].budget; });

  std::atomic<std::size_t> next{0};
  std::atomic<std::size_t> done{0};
  const auto t_all = std::chrono::steady_clock::now();
  const auto worker = [&] {
    tbb::task_arena arena(1);  // this run's searches, polishes and batches: one thread
    LocalBackend backend;
    for (std::size_t k; (k = next.fetch_add(1)) < order.size();) {
      execute(runs[order[k]], spec, objective, backend, arena);
      const std::size_t d = ++done;
      if (d % 10 == 0 || d == runs.size())
        std::cerr << "\r" << d << "/" << runs.size() << " runs" << std::flush;
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < jobs; ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  std::cerr << "\n";
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t_all).count();
}

void write_runs_csv(const Arguments& args, const std::vector<Run>& runs) {
  std::ofstream csv(args.out / "compare.csv");
  csv << "file,method,budget,seed,best_cost,simulations,seconds,best_stage\n";
  for (const Run& r : runs) {
    csv << csv_text(args.file) << "," << kMethods[r.method] << "," << r.budget << "," << r.seed
        << "," << number(r.best_cost) << "," << r.simulations << "," << number(r.seconds) << ","
        << (r.best_stage < 0 ? std::string() : std::to_string(r.best_stage)) << "\n";
    if (!r.error.empty())
      std::cerr << kMethods[r.method] << " budget " << r.budget << " seed " << r.seed << ": "
                << r.error << "\n";
  }
}

/// Per (method, budget), the runs' figures.
struct Medians {
  std::map<std::pair<std::size_t, long>, std::vector<double>> costs, secs, sims;
  /// The portfolio's runs whose best came from a polish, and its runs.
  std::map<long, std::pair<int, int>> polished;
  double cost(std::size_t m, long b) const { return median(costs.at({m, b})); }
  double seconds(std::size_t m, long b) const { return median(secs.at({m, b})); }
  double simulations(std::size_t m, long b) const { return median(sims.at({m, b})); }
};

Medians medians_of(const std::vector<Run>& runs) {
  Medians m;
  for (const Run& r : runs) {
    m.costs[{r.method, r.budget}].push_back(r.best_cost);
    m.secs[{r.method, r.budget}].push_back(r.seconds);
    m.sims[{r.method, r.budget}].push_back(static_cast<double>(r.simulations));
    if (r.best_stage >= 0) {
      m.polished[r.budget].first += r.best_stage == 2;
      ++m.polished[r.budget].second;
    }
  }
  return m;
}

/// The table of medians on stdout, and compare_medians.csv.
void report_medians(const Arguments& args, const Medians& med) {
  std::map<long, double> best_of_budget;
  for (long b : args.budgets) {
    best_of_budget[b] = INFINITY;
    for (std::size_t m = 0; m < kMethods.size(); ++m)
      best_of_budget[b] = std::min(best_of_budget[b], med.cost(m, b));
  }
  std::cout << "median best cost (* = lowest median at that budget); [median seconds per run]\n";
  std::cout << std::left << std::setw(15) << "method" << std::right;
  for (long b : args.budgets) std::cout << std::setw(22) << ("budget " + std::to_string(b));
  std::cout << "\n";
  std::ofstream mcsv(args.out / "compare_medians.csv");
  mcsv << "method,budget,median_best_cost,median_simulations,median_seconds\n";
  for (std::size_t m = 0; m < kMethods.size(); ++m) {
    std::cout << std::left << std::setw(15) << kMethods[m] << std::right;
    for (long b : args.budgets) {
      const double c = med.cost(m, b);
      const double t = med.seconds(m, b);
      char cell[64];
      std::snprintf(cell, sizeof cell, "%.5g%s [%.2f]", c, c == best_of_budget[b] ? "*" : " ", t);
      std::cout << std::setw(22) << cell;
      mcsv << kMethods[m] << "," << b << "," << number(c) << "," << number(med.simulations(m, b))
           << "," << number(t) << "\n";
    }
    std::cout << "\n";
  }
  for (const auto& [budget, count] : med.polished)
    std::cout << "portfolio, budget " << budget << ": the polish improved on the searches in "
              << count.first << " of " << count.second << " runs\n";
}

/// compare.png: fixed file names, one inline data block per method, titles via gnuplot_string.
void plot_medians(const Arguments& args, const TuningSpec& spec, const Medians& med) {
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,700 noenhanced font 'Sans,10'\n"
     << "set output 'compare.png'\n"
     << "set title "
     << gnuplot_string(spec.name + ": median best cost over " + std::to_string(args.seeds) +
                       " seeds")
     << " noenhanced\n"
     << "set grid\nset key outside right top noenhanced\n"
     << "set xlabel 'budget (simulations)'\nset ylabel 'median best cost'\n"
     << "set logscale xy\nset format y '%g'\nset format x '%g'\n";
  std::string clauses;
  int drawn = 0;
  for (std::size_t m = 0; m < kMethods.size(); ++m) {
    std::string block = "$m" + std::to_string(m);
    std::string data;
    for (long b : args.budgets) {
      const double c = med.cost(m, b);
      if (std::isfinite(c) && c > 0) data += std::to_string(b) + " " + number(c) + "\n";
    }
    if (data.empty()) continue;
    ++drawn;
    gp << block << " << EOD\n" << data << "EOD\n";
    const bool pipeline = kMethods[m] == "portfolio";
    clauses += (clauses.empty() ? "" : ", ") + block + " using 1:2 with linespoints lt " +
               std::to_string(drawn) + (pipeline ? " lw 3 pt 7" : " lw 1.5 pt 7 ps 0.8") +
               " title " + gnuplot_string(pipeline ? "portfolio (default)" : kMethods[m]) +
               " noenhanced";
  }
  if (drawn == 0) return;
  gp << "plot " << clauses << "\nset output\n";
  try {
    run_gnuplot(args.out / "compare.gnuplot", gp.str());
    std::cout << "plot: " << (args.out / "compare.png").string() << "\n";
  } catch (const std::exception& e) {
    std::cerr << "plot: " << e.what() << "\n";
  }
}

/// One file's comparison into args.out.
void compare_file(const Arguments& args) {
  const TuningSpec spec = load_tuning_file(args.file);
  fs::create_directories(args.out);

  std::vector<Run> runs = plan_runs(args);
  const double wall = execute_all(runs, spec, args.jobs);
  write_runs_csv(args, runs);

  std::cout << spec.name << " (" << args.file << "): " << spec.space.size() << " parameters, "
            << spec.scenarios.size() << " training scenario(s); " << args.seeds << " seeds; "
            << runs.size() << " runs in " << std::fixed << std::setprecision(1) << wall << " s on "
            << args.jobs << " threads\n"
            << std::defaultfloat;
  const Medians med = medians_of(runs);
  report_medians(args, med);
  plot_medians(args, spec, med);
  std::cout << "csv: " << (args.out / "compare.csv").string() << ", "
            << (args.out / "compare_medians.csv").string() << "\n";
}

}  // namespace

int main(int argc, char** argv) try {
  const std::optional<Arguments> args = parse_arguments(argc, argv);
  if (!args) return usage();
  // several files: each into its own subfolder, named after the file, or after its folder
  // and the file where two files share a name (hydraulic/ and robot2dof/tune_afintsc.json)
  const auto subfolder = [&](const std::string& file) {
    const fs::path stem = fs::path(file).stem();
    const auto same = std::count_if(args->files.begin(), args->files.end(),
                                    [&](const auto& f) { return fs::path(f).stem() == stem; });
    if (same < 2) return stem;
    return fs::path(fs::absolute(file).parent_path().filename().string() + "_" + stem.string());
  };
  for (const std::string& file : args->files) {
    Arguments one = *args;
    one.file = file;
    if (args->files.size() > 1) one.out = args->out / subfolder(file);
    compare_file(one);
  }
  return 0;
} catch (const std::exception& e) {
  std::cerr << "syntune_compare_optimisers: " << e.what() << "\n";
  return 1;
}
