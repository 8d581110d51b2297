// `syntune tune` (tune_command.hpp): the command-line overrides, the progress line, the job.
#include "tune_command.hpp"

#include <CLI/CLI.hpp>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <iomanip>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string_view>

#include "backend_option.hpp"
#include "cli_support.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/tuner/pareto_job.hpp"
#include "syntune/tuner/tuning_job.hpp"
#include "syntune/tuner/tuning_spec.hpp"

namespace fs = std::filesystem;

namespace syntune::cli {

namespace {

using namespace syntune::optimisers;
using namespace syntune::tuner;

std::string format_seconds(double s) {
  std::ostringstream os;
  if (!std::isfinite(s) || s < 0) return "-";
  if (s < 60) {
    os << std::fixed << std::setprecision(0) << s << " s";
  } else {
    os << static_cast<long>(s) / 60 << " min " << static_cast<long>(s) % 60 << " s";
  }
  return os.str();
}

// The tuning file (or the embedded default job) with --budget, --time, --threads and
// --seed applied, each checked.
TuningSpec load_for_tune(const TuneArgs& a) {
  TuningSpec spec = a.file.empty() ? load_default_tuning() : load_tuning_file(a.file);
  if (a.budget) {
    // the tuning file's own range (optimiser.budget)
    if (*a.budget < 1 || *a.budget > 100000000)
      throw InputError("--budget " + std::to_string(*a.budget) + ": must be in [1, 100000000]");
    spec.optimiser.portfolio.budget = *a.budget;
  }
  if (a.time_limit) {
    if (!(*a.time_limit >= 0 && *a.time_limit <= 1e7))  // optimiser.time_limit's range
      throw InputError("--time: must be a number of seconds in [0, 1e7] (0: no limit)");
    spec.optimiser.time_limit = *a.time_limit;
  }
  if (a.threads) {
    if (*a.threads < 0 || *a.threads > 1024) throw InputError("--threads: must be in [0, 1024]");
    spec.optimiser.threads = *a.threads;
  }
  if (a.seed) {
    if (*a.seed < 0 || *a.seed > 9000000000000000L)  // optimiser.seed's range
      throw InputError("--seed: must be an integer in [0, 9000000000000000]");
    spec.optimiser.portfolio.seed = static_cast<std::uint64_t>(*a.seed);
  }
  if (!spec.objectives.empty()) {
    check_pareto_budget(
        spec, a.budget ? Location("--budget", "") : Location(spec.source, "optimiser.budget"));
  }
  return spec;
}

// The progress callback: on a terminal a bar redrawn in place, otherwise a plain line
// every 5 s and at the report (the time of the last one shared by every copy).
std::function<void(const TuningProgress&)> progress_printer() {
  const bool tty = stderr_is_terminal();
  auto last_plain = std::make_shared<double>(-1e9);
  return [tty, last_plain](const TuningProgress& p) {
    const double rate = p.elapsed > 0 ? p.simulations / p.elapsed : 0.0;
    const double eta = rate > 0 ? (p.budget - p.simulations) / rate : NAN;
    std::ostringstream line;
    line << "tune [" << p.stage << "] " << p.simulations << "/" << p.budget << " simulations";
    if (std::isfinite(p.best_cost)) line << ", best " << std::setprecision(6) << p.best_cost;
    line << ", " << std::fixed << std::setprecision(1) << rate << "/s";
    if (p.stage != "report") line << ", ETA " << format_seconds(eta);
    if (tty) {
      const int width = 20;
      const int done =
          p.budget > 0 ? static_cast<int>(width * std::min(1.0, double(p.simulations) / p.budget))
                       : 0;
      std::cerr << "\r\033[K[" << std::string(done, '#') << std::string(width - done, '.') << "] "
                << line.str() << std::flush;
      if (p.stage == "report") std::cerr << "\n";
    } else if (p.elapsed - *last_plain >= 5.0 || p.stage == "report") {
      *last_plain = p.elapsed;
      std::cerr << line.str() << "\n";
    }
  };
}

}  // namespace

CLI::App* add_tune_subcommand(CLI::App& app, TuneArgs& args) {
  CLI::App* cmd = app.add_subcommand(
      "tune", "tune a controller's gains (a tuning file); write gains.json and a report");
  cmd->add_option("file", args.file, "tuning file (JSON, \"syntune_tuning\": 1)");
  cmd->add_flag("--default", args.use_default,
                "the embedded default job (experiments/robot2dof/tune_fintsc.json)");
  add_output_option(*cmd, args.out_dir);
  cmd->add_option("--budget", args.budget, "evaluation budget, in simulations");
  cmd->add_option(
      "--time", args.time_limit,
      "wall-time limit of the searches, s (0: none); the report's simulations follow it");
  cmd->add_option("--threads", args.threads,
                  "worker threads (0: every core); from 2 on, gnuplot draws the plots beside them");
  cmd->add_option("--seed", args.seed, "job seed");
  cmd->add_option("--resume", args.resume, "continue the interrupted job of this folder");
  cmd->add_flag("--no-plot", args.no_plot, "do not render PNGs");
  add_backend_option(*cmd, args.backend);
  return cmd;
}

namespace {

// The command that continues a stopped job: the same file and the overrides its checkpoint
// is bound to (--budget and --seed enter the job's identity; a resume without them is refused
// as another job's), the same backend, and the folder.
std::string continue_command(const TuneArgs& a, const fs::path& out, bool time_limit) {
  // a path as a POSIX shell reads it back: quoted unless every character is plain
  const auto word = [](const std::string& w) {
    const bool plain = !w.empty() && std::all_of(w.begin(), w.end(), [](unsigned char ch) {
      return std::isalnum(ch) ||
             std::string_view("_./-+,:@%=").find(static_cast<char>(ch)) != std::string_view::npos;
    });
    if (plain) return w;
    std::string q = "'";
    for (const char ch : w) q += ch == '\'' ? std::string("'\\''") : std::string(1, ch);
    return q + "'";
  };
  std::string c = "syntune tune " + (a.file.empty() ? std::string("--default") : word(a.file));
  if (a.budget) c += " --budget " + std::to_string(*a.budget);
  if (a.seed) c += " --seed " + std::to_string(*a.seed);
  if (a.backend != "local") c += " --backend " + a.backend;
  c += " --resume " + word(out.string());
  if (time_limit) c += " (with a longer --time)";
  return terminal_safe_line(c);
}

// The job of `spec`, its evaluations where `evaluators` makes them (empty: this
// machine), and what the command prints and returns.
int run_tune(const TuneArgs& a, const TuningSpec& spec, const EvaluatorFactory& evaluators,
             int min_threads) {
  TuningJobOptions options;
  options.out_dir = a.out_dir;
  if (!a.resume.empty()) {
    options.resume_dir = a.resume;
    if (a.out_dir == "out") options.out_dir = a.resume;
  }
  options.stop = &stop_flag();
  options.plots = !a.no_plot;
  options.progress = progress_printer();
  options.evaluator_for = evaluators;
  options.min_threads = min_threads;
  install_stop_handlers();
  if (!spec.objectives.empty()) {
    const ParetoJobResult p = run_pareto_job(spec, options);
    std::cout << terminal_safe(p.report);
    const fs::path out = options.out_dir;
    if (p.summary.front.empty()) {
      std::cout << "wrote " << (out / "pareto.csv").string()
                << " (no point), base_experiment.json, evaluations.csv, summary.json\n";
    } else {
      std::cout << "wrote " << (out / "pareto.csv").string() << ", gains.json (the knee), "
                << "gains_point_1.json to gains_point_" << p.summary.front.size()
                << ".json, tuned_experiment.json, base_experiment.json, evaluations.csv, "
                   "summary.json"
                << (p.summary.plotted ? ", pareto.png" : "") << "\n";
    }
    if (p.outcome != TuningOutcome::completed) {
      const bool interrupted = p.outcome == TuningOutcome::interrupted;
      std::cerr << "syntune: " << (interrupted ? "interrupted" : "stopped at the time limit")
                << "; the front so far is written. Continue with: "
                << continue_command(a, out, !interrupted) << "\n";
      return p.outcome == TuningOutcome::interrupted ? kExitInterrupted : kExitTimeLimit;
    }
    if (p.summary.front.empty()) {
      std::cerr << "syntune: no feasible point: every evaluation diverged or broke a hard "
                   "requirement\n";
      return kExitDiverged;
    }
    return 0;
  }
  const TuningJobResult r = run_tuning_job(spec, options);
  std::cout << terminal_safe(r.report);
  std::cout << "wrote " << (fs::path(options.out_dir) / "gains.json").string() << ", "
            << "tuned_experiment.json, base_experiment.json, evaluations.csv, summary.json\n";
  if (r.outcome != TuningOutcome::completed) {
    const bool interrupted = r.outcome == TuningOutcome::interrupted;
    std::cerr << "syntune: " << (interrupted ? "interrupted" : "stopped at optimiser.time_limit")
              << "; the best so far is written. Continue with: "
              << continue_command(a, options.out_dir, !interrupted) << "\n";
    return interrupted ? kExitInterrupted : kExitTimeLimit;
  }
  return 0;
}

}  // namespace

int tune_command(const TuneArgs& a) {
  require_file_or_default("tune", "a tuning", a.file, a.use_default);
  return run_with_backend(a.backend, [&](const EvaluatorFactory& evaluators, int min_threads) {
    return run_tune(a, load_for_tune(a), evaluators, min_threads);
  });
}

}  // namespace syntune::cli
