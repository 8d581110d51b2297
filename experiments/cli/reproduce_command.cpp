// `syntune reproduce` (reproduce_command.hpp).
#include "reproduce_command.hpp"

#include <CLI/CLI.hpp>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "backend_option.hpp"
#include "cli_support.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/studies/reproduction.hpp"

#ifndef SYNTUNE_PAPER_DIR
#define SYNTUNE_PAPER_DIR "experiments/paper"
#endif

namespace fs = std::filesystem;

namespace syntune::cli {

CLI::App* add_reproduce_subcommand(CLI::App& app, ReproduceArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "reproduce", "reproduce the paper's tables and figures; report with the paper's numbers");
  cmd->add_option("name", args.name,
                  "a reproduction file's name (experiments/paper/NAME.json), a path, or all")
      ->capture_default_str();
  add_output_option(*cmd, args.out_dir);
  cmd->add_option("--dir", args.folder,
                  "the folder of the reproduction files (default: the source tree's "
                  "experiments/paper)");
  cmd->add_flag("--retune", args.retune, "tune the gains again (gains/tune_*.json) and use them");
  cmd->add_flag("--smoke", args.smoke, "smoke mode: every run cut to the file's smoke horizon");
  cmd->add_flag("--no-plot", args.no_plot, "do not render PNGs");
  cmd->add_option("--threads", args.threads, "worker threads (0: every core)");
  add_backend_option(*cmd, args.backend);
  return cmd;
}

namespace {

int run_reproduce(const ReproduceArgs& args, const std::atomic<bool>* stop,
                  const tuner::EvaluatorFactory& evaluators, int min_threads) {
  using namespace syntune::studies;
  fs::path folder = args.folder.empty() ? fs::path(SYNTUNE_PAPER_DIR) : fs::path(args.folder);
  if (args.folder.empty() && !fs::is_directory(folder) && fs::is_directory("experiments/paper")) {
    folder = "experiments/paper";
  }
  std::vector<fs::path> files;
  if (!args.folder.empty() && !fs::is_directory(folder)) {
    throw InputError("--dir " + folder.string() +
                     (fs::exists(folder) ? ": not a folder" : ": no such folder"));
  }
  if (args.name == "all") {
    files = reproduction_files(folder);
    if (files.empty()) {
      throw InputError("reproduce: no reproduction files in " + folder.string() + " (use --dir)");
    }
  } else if (fs::is_regular_file(args.name)) {
    files = {args.name};
  } else {
    const fs::path f = folder / (args.name + ".json");
    if (!fs::is_regular_file(f)) {
      std::string known;
      for (const fs::path& p : reproduction_files(folder)) known += " " + p.stem().string();
      throw InputError("reproduce: " + args.name + ": no such reproduction in " + folder.string() +
                       " (known:" + (known.empty() ? " none" : known) +
                       "; or all, or a file's path)");
    }
    files = {f};
  }
  if (args.threads && (*args.threads < 0 || *args.threads > 1024)) {
    throw InputError("--threads: must be in [0, 1024]");
  }
  std::vector<ReproductionSpec> specs;
  for (const fs::path& f : files) specs.push_back(load_reproduction_file(f));
  ReproductionOptions options;
  options.out_dir = args.out_dir;
  options.smoke = args.smoke;
  options.retune = args.retune;
  options.plots = !args.no_plot;
  options.threads = args.threads.value_or(0);
  options.stop = stop;
  options.evaluator_for = evaluators;
  options.min_threads = min_threads;
  options.progress = [](const std::string& what) {
    std::cerr << "reproduce: " << terminal_safe_line(what) << "\n";
  };
  refuse_file_as_folder(args.out_dir);  // before the banner
  std::cerr << "syntune reproduce: " << specs.size() << " result(s) of the paper"
            << (args.smoke ? " (smoke mode)" : "") << (args.retune ? ", re-tuning the gains" : "")
            << "\n";
  const ReproductionResult r = run_reproduction(specs, options);
  if (r.interrupted) {
    std::cerr << "syntune: interrupted\n";
    return kExitInterrupted;
  }
  for (const ReproductionClaim& c : r.report.claims) {
    std::cout << "- "
              << terminal_safe_line(c.claim + ": " + to_string(c.verdict) +
                                    " with the paper's gains, " + to_string(c.tuned_verdict) +
                                    " with the tuned gains (" + c.summary + ")")
              << "\n";
  }
  for (const std::string& n : r.report.notes)
    std::cout << "note: " << terminal_safe_line(n) << "\n";
  std::cout << r.diverged_runs << " run(s) diverged (reported in their sections)\n";
  std::cout << "wall time " << std::fixed << std::setprecision(1) << r.report.seconds << " s\n";
  std::cout << "wrote " << (fs::path(args.out_dir) / "report.html").string()
            << ", report.md, claims.csv and one CSV per table\n";
  return 0;
}

}  // namespace

int reproduce_command(const ReproduceArgs& args, const std::atomic<bool>* stop) {
  return run_with_backend(args.backend, [&](const tuner::EvaluatorFactory& e, int threads) {
    return run_reproduce(args, stop, e, threads);
  });
}

}  // namespace syntune::cli
