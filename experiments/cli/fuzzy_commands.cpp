#include "fuzzy_commands.hpp"

#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/core/fuzzy/fuzzy_system.hpp"
#include "syntune/core/fuzzy/wu_mendel.hpp"
#include "syntune/core/validation.hpp"
#include "syntune/experiment/fuzzy_loader.hpp"
#include "syntune/experiment/json_reader.hpp"
#include "syntune/experiment/report.hpp"

namespace fs = std::filesystem;

namespace syntune::cli {

namespace {

struct LoadedFuzzy {
  FuzzyRuleBase rules;
  std::string kind;     ///< it2 or type1
  std::string reducer;  ///< configured reducer (it2)
};

// The mu section of FILE: controller.mu (or its [channel − 1] entry), or the root itself.
LoadedFuzzy load(const FuzzyArgs& a) {
  const nlohmann::json doc = read_json_file(a.file);
  const std::string source = fs::path(a.file).filename().string();
  const nlohmann::json* mu = &doc;
  std::string path;
  if (doc.is_object() && doc.contains("controller")) {
    const nlohmann::json& c = doc["controller"];
    if (!c.is_object() || !c.contains("mu"))
      throw InputError(source + ": controller.mu is missing");
    mu = &c["mu"];
    path = "controller.mu";
    if (mu->is_array()) {
      if (a.channel < 1 || a.channel > static_cast<int>(mu->size())) {
        throw InputError("--channel " + std::to_string(a.channel) + ": " + source + " has " +
                         std::to_string(mu->size()) + " channels");
      }
      mu = &(*mu)[a.channel - 1];
      path += "[" + std::to_string(a.channel - 1) + "]";
    }
  }
  JsonObject obj(*mu, source, path);
  LoadedFuzzy out;
  out.kind = obj.choice("type", "it2", {"manual", "it2", "type1"});
  if (out.kind == "manual") {
    throw InputError(obj.where("type") + " is 'manual': fuzzy commands need 'it2' or 'type1'");
  }
  out.reducer = obj.choice("reducer", "km", type_reducer_names());
  out.rules = load_rule_base(obj);
  obj.finish();
  return out;
}

const char* consequent_name(const FuzzyRuleBase& rb, int rule) {
  const std::size_t n2 = rb.inputs[1].sets.size();
  return rb.consequents[rb.table[rule / n2][rule % n2]].name.c_str();
}

}  // namespace

int fuzzy_eval(const FuzzyArgs& a) {
  require_in(a.e, Range::non_negative(), "", "--e");
  require_in(a.de, Range::non_negative(), "", "--de");
  const LoadedFuzzy f = load(a);
  const FuzzyRuleBase& rb = f.rules;
  const IntervalType2FuzzySystem it2(rb, make_type_reducer(f.reducer));
  const Type1FuzzySystem t1(rb);
  const FuzzyEvaluation ev = it2.evaluate_detail(a.e, a.de);
  std::cout << std::setprecision(6);
  std::cout << "fuzzy system: " << f.kind << " (" << ev.rules << " rules, t-norm "
            << (rb.t_norm == TNorm::product ? "product" : "minimum") << ")\n";
  std::cout << "inputs: |e| = " << a.e << " -> x1 = " << ev.x1 << ", |de| = " << a.de
            << " -> x2 = " << ev.x2 << "\n\n";
  std::cout << std::left << std::setw(6) << "rule" << std::setw(6) << "e" << std::setw(6) << "de"
            << std::setw(6) << "then" << std::right << std::setw(13) << "f_lower" << std::setw(13)
            << "f_upper" << std::setw(13) << "y_lower" << std::setw(13) << "y_upper"
            << "\n";
  const std::size_t n2 = rb.inputs[1].sets.size();
  for (int r = 0; r < ev.rules; ++r) {
    const ConsequentSet& c = rb.consequents[rb.table[r / n2][r % n2]];
    std::cout << std::left << std::setw(6) << r + 1 << std::setw(6)
              << rb.inputs[0].set_names[r / n2] << std::setw(6) << rb.inputs[1].set_names[r % n2]
              << std::setw(6) << consequent_name(rb, r) << std::right << std::setw(13)
              << ev.lower[r] << std::setw(13) << ev.upper[r] << std::setw(13) << c.lower
              << std::setw(13) << c.upper << "\n";
  }
  std::cout << "\n"
            << std::left << std::setw(12) << "reducer" << std::right << std::setw(14) << "yl"
            << std::setw(14) << "yr" << std::setw(14) << "mu"
            << "\n";
  for (const std::string& name : type_reducer_names()) {
    const IntervalType2FuzzySystem sys(rb, make_type_reducer(name));
    const FuzzyEvaluation e = sys.evaluate_detail(a.e, a.de);
    std::cout << std::left << std::setw(12) << name << std::right << std::setw(14) << e.reduced.yl
              << std::setw(14) << e.reduced.yr << std::setw(14) << e.output
              << (e.fallback ? "  (no rule fired: fallback)" : "")
              << (name == f.reducer && f.kind == "it2" ? "  <- configured" : "") << "\n";
  }
  const FuzzyEvaluation e1 = t1.evaluate_detail(a.e, a.de);
  std::cout << std::left << std::setw(12) << "type1" << std::right << std::setw(14) << "-"
            << std::setw(14) << "-" << std::setw(14) << e1.output
            << (f.kind == "type1" ? "  <- configured" : "") << "\n";
  return 0;
}

int fuzzy_surface(const FuzzyArgs& a) {
  require_in(a.grid, Range::closed(2, 1000), "", "--grid");
  const LoadedFuzzy f = load(a);
  const FuzzyRuleBase& rb = f.rules;
  const IntervalType2FuzzySystem it2(rb, make_type_reducer(f.reducer));
  const Type1FuzzySystem t1(rb);
  const fs::path out(a.out_dir);
  if (fs::exists(out) && !fs::is_directory(out)) {
    throw InputError("-o " + a.out_dir + ": exists and is not a folder");
  }
  fs::create_directories(out);

  // µ over the raw inputs |e| ∈ [0, scale·universe], |ė| likewise; gnuplot grid format
  const double e_max = rb.inputs[0].scale * rb.inputs[0].universe_max;
  const double de_max = rb.inputs[1].scale * rb.inputs[1].universe_max;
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
      csv << e << "," << de << "," << m2 << "," << m1 << "\n";
      grid_it2 << e << " " << de << " " << m2 << "\n";
      grid_t1 << e << " " << de << " " << m1 << "\n";
    }
    grid_it2 << "\n";
    grid_t1 << "\n";
  }
  write_file_atomically(out / "surface.csv", csv.str());
  std::cout << "wrote " << (out / "surface.csv").string() << "\n";
  if (!a.plot) return 0;

  write_file_atomically(out / "surface_it2.dat", grid_it2.str());
  write_file_atomically(out / "surface_type1.dat", grid_t1.str());
  // The script runs in `out` and names only files there; text goes through gnuplot_string.
  const std::vector<std::string> input_names{rb.inputs[0].name, rb.inputs[1].name};
  const std::vector<std::string> mf_dat = plot_file_names("membership_", input_names, ".dat");
  const std::vector<std::string> mf_png = plot_file_names("membership_", input_names, ".png");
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
    std::ostringstream mf;
    mf << std::setprecision(10);
    for (int q = 0; q <= 400; ++q) {
      const double x = in.universe_max * q / 400.0;
      mf << x * in.scale;
      for (const IntervalMembership& m : in.sets) {
        const MembershipInterval v = m(x);
        mf << " " << v.lower << " " << v.upper << " " << m.principal()(x);
      }
      mf << "\n";
    }
    write_file_atomically(out / mf_dat[k], mf.str());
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
