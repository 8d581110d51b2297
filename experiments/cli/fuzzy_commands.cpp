// `syntune fuzzy eval` and `syntune fuzzy surface` (fuzzy_commands.hpp).
#include "fuzzy_commands.hpp"

#include <CLI/CLI.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_support.hpp"
#include "syntune/core/errors.hpp"
#include "syntune/core/fuzzy/fuzzy_system.hpp"
#include "syntune/core/fuzzy/wu_mendel.hpp"
#include "syntune/core/validation.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/experiment/fuzzy_loader.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/io/result_set.hpp"

namespace fs = std::filesystem;

namespace syntune::cli {

namespace {

struct LoadedFuzzy {
  FuzzyRuleBase rules;
  std::string kind;     ///< it2 or type1
  std::string reducer;  ///< configured reducer (it2); "km" stands in for type-1's comparison
  std::string source;   ///< the file name, for messages
  std::string path;     ///< "controller.mu", "controller.mu[1]" or "" (a bare mu object)
  std::string where;    ///< "file: controller.mu", for messages
};

// "file: controller.mu.key", as JsonObject::where gives it
std::string where_of(const LoadedFuzzy& f, const std::string& key) {
  return f.source + ": " + (f.path.empty() ? key : f.path + "." + key);
}

// The mu section of FILE: controller.mu (or its [channel − 1] entry), or the root itself.
// Read with the keys and defaults of the experiment loader (fuzzy_loader.cpp,
// load_mu_schedule), so a section means the same here as in `simulate`: in an experiment
// `type` defaults to "manual", and `reducer` belongs to it2 alone (on a type-1 µ it is an
// unknown key, refused with the loader's message). A bare mu object defaults to "it2".
LoadedFuzzy load(const FuzzyArgs& a) {
  const nlohmann::json doc = read_json_file(a.file);
  record_input_file(a.file);
  const std::string source = fs::path(a.file).filename().string();
  const nlohmann::json* mu = &doc;
  std::string path;
  std::string default_type = "it2";
  if (a.channel < 1)
    throw InputError("--channel " + std::to_string(a.channel) + ": channels count from 1");
  if (doc.is_object() && doc.contains("controller")) {
    const nlohmann::json& c = doc["controller"];
    if (!c.is_object() || !c.contains("mu"))
      throw InputError(source + ": controller.mu is missing");
    mu = &c["mu"];
    path = "controller.mu";
    default_type = "manual";
    if (mu->is_array()) {
      if (a.channel < 1 || a.channel > static_cast<int>(mu->size())) {
        throw InputError("--channel " + std::to_string(a.channel) + ": " + source + " has " +
                         std::to_string(mu->size()) + " channels");
      }
      mu = &(*mu)[a.channel - 1];
      path += "[" + std::to_string(a.channel - 1) + "]";
    } else if (a.channel > 1) {  // one mu for every channel: the plant's count bounds it
      std::size_t channels = 0;
      try {
        channels = load_experiment(doc, source).plant->shape().output_names.size();
      } catch (const std::exception&) {
        // an experiment that does not load: its mu section is still read, and judged, below
      }
      if (channels > 0 && a.channel > static_cast<int>(channels)) {
        throw InputError("--channel " + std::to_string(a.channel) + ": " + source +
                         "'s plant has " + std::to_string(channels) + " channel" +
                         (channels == 1 ? "" : "s"));
      }
    }
  } else if (a.channel > 1) {
    throw InputError("--channel " + std::to_string(a.channel) + ": " + source +
                     " is a mu object alone, for one channel");
  }
  JsonObject obj(*mu, source, path);
  LoadedFuzzy out;
  out.source = source;
  out.path = path;
  out.where = obj.where().text();
  out.kind = obj.choice("type", default_type, {"manual", "it2", "type1"});
  if (out.kind == "manual") {
    throw InputError(obj.where("type"), "is 'manual': fuzzy commands need 'it2' or 'type1'",
                     InputError::Form::phrase);
  }
  out.rules = load_rule_base(obj);
  out.reducer = out.kind == "it2" ? obj.choice("reducer", "km", type_reducer_names()) : "km";
  obj.finish();
  return out;
}

const char* consequent_name(const FuzzyRuleBase& rb, int rule) {
  const std::size_t n2 = rb.inputs[1].sets.size();
  return rb.consequents[rb.table[rule / n2][rule % n2]].name.c_str();
}

// Nothing non-finite is printed or written: a value that overflowed (a huge gamma, scale
// or universe) is bad input, named with where it came from.
void require_finite(double value, const std::string& what) {
  if (std::isfinite(value)) return;
  std::ostringstream os;
  os << what << " = " << value << " is not a finite number";
  throw InputError(os.str());
}

std::string at_point(const LoadedFuzzy& f, double e, double de) {
  std::ostringstream os;
  os << std::setprecision(10) << f.where << ": at |e| = " << e << ", |de| = " << de;
  return os.str();
}

void require_finite(const FuzzyEvaluation& ev, const std::string& where, const std::string& who) {
  for (int r = 0; r < ev.rules; ++r) {
    require_finite(ev.lower[r], where + ", " + who + " rule " + std::to_string(r + 1) + " f_lower");
    require_finite(ev.upper[r], where + ", " + who + " rule " + std::to_string(r + 1) + " f_upper");
  }
  require_finite(ev.reduced.yl, where + ", " + who + " yl");
  require_finite(ev.reduced.yr, where + ", " + who + " yr");
  require_finite(ev.output, where + ", " + who + " mu");
}

// The largest raw input of an axis, scale · universe_max, checked before any use.
double axis_max(const LoadedFuzzy& f, int k) {
  const FuzzyInput& in = f.rules.inputs[k];
  const double v = in.scale * in.universe_max;
  require_finite(v, where_of(f, k == 0 ? "inputs.e" : "inputs.de") + ": scale * universe_max");
  return v;
}

}  // namespace

CLI::App* add_fuzzy_subcommand(CLI::App& app, FuzzyArgs& args) {
  CLI::App* fuzzy = app.add_subcommand("fuzzy", "inspect a fuzzy mu schedule");
  fuzzy->require_subcommand(1);
  CLI::App* eval = fuzzy->add_subcommand(
      "eval", "print each rule's firing interval, yl, yr and mu for every type reducer");
  CLI::App* surface =
      fuzzy->add_subcommand("surface", "write mu(|e|, |de|) for IT2 and type-1; --plot for PNGs");
  for (CLI::App* cmd : {eval, surface}) {
    cmd->add_option("file", args.file, "experiment file with a fuzzy controller.mu, or a mu object")
        ->required();
    cmd->add_option("--channel", args.channel, "channel whose mu to use (per-channel mu arrays)")
        ->capture_default_str();
  }
  eval->add_option("--e", args.e, "|e|, in the channel's output units")->capture_default_str();
  eval->add_option("--de", args.de, "|de|, in output units per second")->capture_default_str();
  add_output_option(*surface, args.out_dir);
  surface->add_option("--grid", args.grid, "points per axis")->capture_default_str();
  surface->add_flag("--plot", args.plot, "render PNGs with gnuplot");
  return fuzzy;
}

int fuzzy_command(const CLI::App& fuzzy, const FuzzyArgs& args) {
  return fuzzy.got_subcommand("eval") ? fuzzy_eval(args) : fuzzy_surface(args);
}

int fuzzy_eval(const FuzzyArgs& a) {
  require_in(a.e, Range::non_negative(), "", "--e");
  require_in(a.de, Range::non_negative(), "", "--de");
  const LoadedFuzzy f = load(a);
  const FuzzyRuleBase& rb = f.rules;
  const bool type1 = f.kind == "type1";
  const IntervalType2FuzzySystem it2(rb, make_type_reducer(f.reducer));
  const Type1FuzzySystem t1(rb);
  const std::string where = at_point(f, a.e, a.de) + " (--e, --de)";
  // every value first, so that nothing is printed when one of them is not finite
  const FuzzyEvaluation ev = it2.evaluate_detail(a.e, a.de);
  require_finite(ev, where, "it2");
  const FuzzyEvaluation e1 = t1.evaluate_detail(a.e, a.de);
  require_finite(e1, where, "type1");
  std::vector<FuzzyEvaluation> reduced;
  for (const std::string& name : type_reducer_names()) {
    const IntervalType2FuzzySystem sys(rb, make_type_reducer(name));
    reduced.push_back(sys.evaluate_detail(a.e, a.de));
    require_finite(reduced.back(), where, "reducer " + name);
  }
  for (const ConsequentSet& c : rb.consequents) {
    require_finite(c.lower, where_of(f, "consequents") + " " + c.name + ": gamma * interval[0]");
    require_finite(c.upper, where_of(f, "consequents") + " " + c.name + ": gamma * interval[1]");
  }

  std::cout << std::setprecision(6);
  std::cout << "fuzzy system: " << f.kind << " (" << ev.rules << " rules, t-norm "
            << (rb.t_norm == TNorm::product ? "product" : "minimum") << ")\n";
  std::cout << "inputs: |e| = " << a.e << " -> x1 = " << ev.x1 << ", |de| = " << a.de
            << " -> x2 = " << ev.x2 << "\n";
  if (type1) {
    std::cout << "type-1: each rule fires f = t-norm of the principal MFs' grades, its"
                 " consequent is the interval's midpoint c; mu = sum f c / sum f\n"
                 "(f_lower, f_upper: the IT2 firing interval of the same sets, for comparison)\n";
  }
  std::cout << "\n";
  std::cout << std::left << std::setw(6) << "rule" << std::setw(6) << "e" << std::setw(6) << "de"
            << std::setw(6) << "then" << std::right;
  if (type1) std::cout << std::setw(13) << "f_type1" << std::setw(13) << "c";
  std::cout << std::setw(13) << "f_lower" << std::setw(13) << "f_upper" << std::setw(13)
            << "y_lower" << std::setw(13) << "y_upper"
            << "\n";
  const std::size_t n2 = rb.inputs[1].sets.size();
  for (int r = 0; r < ev.rules; ++r) {
    const ConsequentSet& c = rb.consequents[rb.table[r / n2][r % n2]];
    std::cout << std::left << std::setw(6) << r + 1 << std::setw(6)
              << rb.inputs[0].set_names[r / n2] << std::setw(6) << rb.inputs[1].set_names[r % n2]
              << std::setw(6) << consequent_name(rb, r) << std::right;
    if (type1)
      std::cout << std::setw(13) << e1.lower[r] << std::setw(13) << 0.5 * (c.lower + c.upper);
    std::cout << std::setw(13) << ev.lower[r] << std::setw(13) << ev.upper[r] << std::setw(13)
              << c.lower << std::setw(13) << c.upper << "\n";
  }
  std::cout << "\n"
            << std::left << std::setw(12) << "reducer" << std::right << std::setw(14) << "yl"
            << std::setw(14) << "yr" << std::setw(14) << "mu"
            << "\n";
  const std::vector<std::string> names = type_reducer_names();
  for (std::size_t k = 0; k < names.size(); ++k) {
    const FuzzyEvaluation& e = reduced[k];
    std::cout << std::left << std::setw(12) << names[k] << std::right << std::setw(14)
              << e.reduced.yl << std::setw(14) << e.reduced.yr << std::setw(14) << e.output
              << (e.fallback ? "  (no rule fired: fallback)" : "")
              << (names[k] == f.reducer && !type1 ? "  <- configured" : "") << "\n";
  }
  std::cout << std::left << std::setw(12) << "type1" << std::right << std::setw(14) << "-"
            << std::setw(14) << "-" << std::setw(14) << e1.output
            << (e1.fallback ? "  (no rule fired: fallback)" : "")
            << (type1 ? "  <- configured" : "") << "\n";
  return 0;
}

int fuzzy_surface(const FuzzyArgs& a) {
  require_in(a.grid, Range::closed(2, 1000), "", "--grid");
  const LoadedFuzzy f = load(a);
  const FuzzyRuleBase& rb = f.rules;
  const IntervalType2FuzzySystem it2(rb, make_type_reducer(f.reducer));
  const Type1FuzzySystem t1(rb);
  const fs::path out(a.out_dir);
  refuse_file_as_folder(out);

  // Every file's text first, each value checked: a non-finite one is an error, and
  // nothing is written.
  // µ over the raw inputs |e| ∈ [0, scale·universe], |ė| likewise; gnuplot grid format
  const double e_max = axis_max(f, 0), de_max = axis_max(f, 1);
  std::ostringstream csv, grid_it2, grid_t1;
  csv << "abs_e,abs_de,mu_it2,mu_type1\n" << std::setprecision(10);
  grid_it2 << std::setprecision(10);
  grid_t1 << std::setprecision(10);
  for (int i = 0; i < a.grid; ++i) {
    const double e = e_max * i / (a.grid - 1);
    for (int j = 0; j < a.grid; ++j) {
      const double de = de_max * j / (a.grid - 1);
      bool fb = false;
      const double m2 = it2.evaluate(e, de, fb), m1 = t1.evaluate(e, de, fb);
      require_finite(m2, at_point(f, e, de) + ", it2 mu");
      require_finite(m1, at_point(f, e, de) + ", type1 mu");
      csv << e << "," << de << "," << m2 << "," << m1 << "\n";
      grid_it2 << e << " " << de << " " << m2 << "\n";
      grid_t1 << e << " " << de << " " << m1 << "\n";
    }
    grid_it2 << "\n";
    grid_t1 << "\n";
  }
  const std::vector<std::string> input_names{rb.inputs[0].name, rb.inputs[1].name};
  const std::vector<std::string> mf_dat = plot_file_names("membership_", input_names, ".dat");
  const std::vector<std::string> mf_png = plot_file_names("membership_", input_names, ".png");
  std::vector<std::string> mf_text;
  if (a.plot) {
    for (int k = 0; k < 2; ++k) {
      const FuzzyInput& in = rb.inputs[k];
      const std::string axis = where_of(f, k == 0 ? "inputs.e" : "inputs.de");
      std::ostringstream mf;
      mf << std::setprecision(10);
      for (int q = 0; q <= 400; ++q) {
        const double x = in.universe_max * q / 400.0;
        mf << x * in.scale;
        for (std::size_t s = 0; s < in.sets.size(); ++s) {
          const IntervalMembership& m = in.sets[s];
          const MembershipInterval v = m(x);
          const double p = m.principal()(x);
          for (const double g : {v.lower, v.upper, p})
            require_finite(g, axis + ".sets." + in.set_names[s] + ": membership grade");
          mf << " " << v.lower << " " << v.upper << " " << p;
        }
        mf << "\n";
      }
      mf_text.push_back(mf.str());
    }
  }

  prepare_output_folder(out);
  refuse_taken_output_names(out, {"surface.csv", "*.dat", "*.png", "*.gnuplot"});
  write_file_atomically(out / "surface.csv", csv.str());
  std::cout << "wrote " << (out / "surface.csv").string() << "\n";
  if (!a.plot) return 0;

  write_file_atomically(out / "surface_it2.dat", grid_it2.str());
  write_file_atomically(out / "surface_type1.dat", grid_t1.str());
  // The script runs in `out` and names only files there; text goes through gnuplot_string.
  std::ostringstream gp;
  gp << "set terminal pngcairo size 900,700 noenhanced font 'Sans,10'\n"
     << "set xlabel '|e|'\nset ylabel '|de|'\nset zlabel 'mu' rotate\nset pm3d\nset hidden3d\n"
     << "set view 60,135\n";
  const std::pair<const char*, const char*> surfaces[] = {{"it2", "surface_it2"},
                                                          {"type1", "surface_type1"}};
  for (const auto& [kind, name] : surfaces) {
    gp << "set output " << gnuplot_string(std::string(name) + ".png") << "\n"
       << "set title "
       << gnuplot_string(std::string("mu(|e|, |de|), ") + kind +
                         (std::string(kind) == "it2" ? " (" + f.reducer + ")" : ""))
       << " noenhanced\n"
       << "splot " << gnuplot_string(std::string(name) + ".dat")
       << " using 1:2:3 with pm3d notitle\n";
  }
  gp << "unset pm3d\nunset hidden3d\nset key outside right noenhanced\nset yrange [0:1.05]\n";
  for (int k = 0; k < 2; ++k) {
    const FuzzyInput& in = rb.inputs[k];
    write_file_atomically(out / mf_dat[k], mf_text[static_cast<std::size_t>(k)]);
    const std::string dat = gnuplot_string(mf_dat[k]);
    gp << "set output " << gnuplot_string(mf_png[k]) << "\n"
       << "set title " << gnuplot_string("input |" + in.name + "|: footprints of uncertainty")
       << " noenhanced\n"
       << "set xlabel " << gnuplot_string("|" + in.name + "|")
       << " noenhanced\nset ylabel 'membership'\n"
       << "plot ";
    for (std::size_t s = 0; s < in.sets.size(); ++s) {
      const int c = 2 + 3 * static_cast<int>(s);
      gp << (s ? ", " : "") << dat << " using 1:" << c << ":" << c + 1
         << " with filledcurves fs transparent solid 0.3 lc " << s + 1 << " title "
         << gnuplot_string(in.set_names[s] + " FOU") << " noenhanced, " << dat
         << " using 1:" << c + 2 << " with lines lw 1.5 dt 2 lc " << s + 1 << " title "
         << gnuplot_string(in.set_names[s] + " principal") << " noenhanced";
    }
    gp << "\n";
  }
  gp << "set output\n";
  run_gnuplot(out / "fuzzy.gnuplot", gp.str());
  for (const char* png : {"surface_it2.png", "surface_type1.png"})
    std::cout << "plot " << (out / png).string() << "\n";
  for (const std::string& png : mf_png) std::cout << "plot " << (out / png).string() << "\n";
  return 0;
}

}  // namespace syntune::cli
