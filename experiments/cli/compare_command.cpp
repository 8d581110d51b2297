// `syntune compare` (compare_command.hpp).
#include "compare_command.hpp"

#include <CLI/CLI.hpp>
#include <iostream>

#include "backend_option.hpp"
#include "cli_support.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/studies/comparison.hpp"
#include "syntune/studies/comparison_report.hpp"
#include "syntune/studies/pareto_comparison.hpp"

namespace syntune::cli {

CLI::App* add_compare_subcommand(CLI::App& app, CompareArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "compare", "tune several variants over seeds, compare them on held-out scenarios");
  cmd->add_option("file", args.file, "comparison file (JSON, \"syntune_compare\": 1)")->required();
  add_output_option(*cmd, args.out_dir);
  cmd->add_option("--budget", args.budget, "simulations per variant and seed");
  cmd->add_option("--seeds", args.seeds, "tuning runs per variant (seeds 1..K)");
  cmd->add_option("--threads", args.threads, "worker threads per tuning job (0: every core)");
  cmd->add_flag("--smoke", args.smoke,
                "smoke mode: the file's \"smoke\" settings (by default horizon 1 s, budget 20, "
                "2 seeds)");
  cmd->add_flag("--no-plot", args.no_plot, "do not render PNGs");
  add_backend_option(*cmd, args.backend);
  return cmd;
}

namespace {

int run_compare(const CompareArgs& args, const std::atomic<bool>* stop,
                const tuner::EvaluatorFactory& evaluators, int min_threads) {
  using namespace syntune::optimisers;
  using namespace syntune::tuner;
  using namespace syntune::studies;
  ComparisonOverrides overrides;
  overrides.budget = args.budget;
  overrides.seeds = args.seeds;
  overrides.threads = args.threads;
  overrides.smoke = args.smoke;
  const ComparisonSpec spec = load_comparison_file(args.file, overrides);
  refuse_file_as_folder(args.out_dir);  // before the banner
  std::cerr << "syntune compare: " << terminal_safe_line(spec.name) << ": " << spec.variants.size()
            << " variant(s) x " << spec.seeds << " seed(s), budget " << spec.budget
            << " simulations each" << (spec.smoke ? " (smoke mode)" : "") << "\n";
  ComparisonOptions options;
  options.out_dir = args.out_dir;
  options.plots = !args.no_plot;
  options.stop = stop;
  options.evaluator_for = evaluators;
  options.min_threads = min_threads;
  options.progress = [](const std::string& variant, std::uint64_t seed, int done, int total) {
    std::cerr << "compare: " << done << "/" << total << " tuning runs ("
              << terminal_safe_line(variant) << ", seed " << seed << ")\n";
  };
  if (spec.pareto) {
    const ParetoComparison c = run_pareto_comparison(spec, options);
    std::cout << terminal_safe(pareto_comparison_text(c));
    std::cout << "wall time " << c.seconds << " s\n";
    std::cout << "wrote " << (std::filesystem::path(args.out_dir) / "levels.csv").string()
              << ", fronts.csv" << (args.no_plot ? "" : ", fronts.png")
              << ", summary.json, manifest.json, runs/\n";
    if (c.interrupted) {
      std::cerr << "syntune: interrupted; the tables cover the runs that finished\n";
      return kExitInterrupted;
    }
    return 0;
  }
  const ComparisonResult r = run_comparison(spec, options);
  std::cout << terminal_safe(comparison_headline(r.report));  // its rows are one line each
  for (const std::string& line : comparison_verdict(r.report))
    std::cout << "- " << terminal_safe_line(line) << "\n";
  for (const std::string& n : r.report.notes)
    std::cout << "note: " << terminal_safe_line(n) << "\n";
  std::cout << "wall time " << r.report.seconds << " s\n";
  std::cout << "wrote " << (std::filesystem::path(args.out_dir) / "report.html").string()
            << ", report.md, summary.csv, runs.csv, pairwise.csv\n";
  if (r.interrupted) {
    std::cerr << "syntune: interrupted; the report covers the runs that finished\n";
    return kExitInterrupted;
  }
  return 0;
}

}  // namespace

int compare_command(const CompareArgs& args, const std::atomic<bool>* stop) {
  return run_with_backend(args.backend, [&](const tuner::EvaluatorFactory& e, int threads) {
    return run_compare(args, stop, e, threads);
  });
}

}  // namespace syntune::cli
