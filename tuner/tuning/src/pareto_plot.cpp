#include "syntune/tuner/pareto_plot.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <stdexcept>

#include "syntune/io/gnuplot.hpp"

namespace syntune::tuner {

namespace fs = std::filesystem;

namespace {

void block(std::ostringstream& gp, const std::string& name,
           const std::vector<optimisers::ObjectiveVector>& points) {
  char buf[80];
  gp << name << " << EOD\n";
  for (const optimisers::ObjectiveVector& p : points) {
    std::snprintf(buf, sizeof buf, "%.17g %.17g\n", p[0], p[1]);
    gp << buf;
  }
  gp << "EOD\n";
}

}  // namespace

fs::path plot_pareto_front(const fs::path& out_dir, const ParetoSummary& s,
                           const std::vector<optimisers::ObjectiveVector>& feasible) {
  if (s.front.empty()) throw std::runtime_error("pareto.png: no front to draw");
  const fs::path folder = out_dir.empty() ? fs::path(".") : out_dir;
  std::vector<optimisers::ObjectiveVector> front, holdout, knee;
  for (const ParetoPoint& p : s.front) {
    front.push_back(p.training);
    if (!p.holdout.empty()) holdout.push_back(p.holdout);
  }
  knee.push_back(s.front[s.knee].training);
  // the axes span the front, its held-out values and the start (evaluations far off are
  // clipped: they would squeeze the front into a corner)
  std::vector<optimisers::ObjectiveVector> shown = front;
  shown.insert(shown.end(), holdout.begin(), holdout.end());
  if (!s.start_training.empty()) shown.push_back(s.start_training);
  char range[160];
  double lo[2], hi[2];
  for (int k = 0; k < 2; ++k) {
    lo[k] = hi[k] = shown.front()[static_cast<std::size_t>(k)];
    for (const optimisers::ObjectiveVector& p : shown) {
      lo[k] = std::min(lo[k], p[static_cast<std::size_t>(k)]);
      hi[k] = std::max(hi[k], p[static_cast<std::size_t>(k)]);
    }
    const double pad = hi[k] > lo[k] ? 0.08 * (hi[k] - lo[k]) : 0.1 * std::abs(hi[k]) + 1e-12;
    lo[k] -= pad;
    hi[k] += pad;
  }
  std::snprintf(range, sizeof range, "set xrange [%.17g:%.17g]\nset yrange [%.17g:%.17g]\n", lo[0],
                hi[0], lo[1], hi[1]);
  std::ostringstream gp;
  gp << "set terminal pngcairo size 1000,700 noenhanced font 'Sans,10'\n"
     << "set output 'pareto.png'\n"
     << "set title "
     << gnuplot_string(
            "Pareto front of " + s.name +
            (s.objectives.size() > 2 ? " (objectives 1 and 2; the third is in pareto.csv)" : ""))
     << " noenhanced\n"
     << "set grid\nset key outside top center horizontal noenhanced\n"
     << "set xlabel "
     << gnuplot_string(s.objectives[0].name + " (" + objective_definition(s.objectives[0]) + ")")
     << " noenhanced\n"
     << "set ylabel "
     << gnuplot_string(s.objectives[1].name + " (" + objective_definition(s.objectives[1]) + ")")
     << " noenhanced\n"
     << "set format x '%g'\nset format y '%g'\n"
     << range;
  block(gp, "$evaluated", feasible);
  block(gp, "$front", front);
  block(gp, "$knee", knee);
  std::string plot =
      "plot $evaluated using 1:2 with points pt 7 ps 0.4 lc rgb '#c0c0c0' "
      "title 'feasible evaluations (training)', "
      "$front using 1:2 with linespoints lw 1.5 pt 7 ps 0.8 lc rgb '#1b9e77' "
      "title 'front (training)'";
  if (!holdout.empty()) {
    block(gp, "$holdout", holdout);
    plot +=
        ", $holdout using 1:2 with points pt 9 ps 0.9 lc rgb '#d95f02' "
        "title 'front points on the held-out set'";
  }
  if (!s.start_training.empty()) {
    block(gp, "$start", {s.start_training});
    plot += ", $start using 1:2 with points pt 2 ps 2 lw 2 lc rgb '#000000' title 'start'";
  }
  plot += ", $knee using 1:2 with points pt 6 ps 2.5 lw 2 lc rgb '#e7298a' title 'knee'";
  gp << plot << "\nset output\n";
  run_gnuplot(folder / "pareto.gnuplot", gp.str());
  return out_dir / "pareto.png";
}

}  // namespace syntune::tuner
