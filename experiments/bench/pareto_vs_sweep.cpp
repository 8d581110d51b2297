// A Pareto job's NSGA-II front (pareto_job.hpp) against the front the single-objective
// tuner makes by sweeping the weight of the second objective (weight_sweep.hpp), at the
// same total budget: B simulations for NSGA-II, B/n for each of the n weights.
//
//   syntune_pareto_vs_sweep FILE [--budget 2000] [--weights 8] [--lo 1e-4] [--hi 0.1]
//                           [--seeds 1,2,3] [-o DIR]
//
// Both fronts are judged with one reference point per set (training, held-out): per
// objective, the maximum over both fronts and the start plus 10 % of the range
// (pareto_front.hpp's reference_point). Writes DIR/pareto_vs_sweep.csv (one row per seed and
// method: hypervolumes and front sizes) and DIR/points.csv (every point of both fronts),
// and prints the table. Every figure is deterministic for a given file, budget and seed.
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "syntune/core/trace.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/optimisers/pareto_front.hpp"
#include "syntune/studies/weight_sweep.hpp"
#include "syntune/tuner/pareto_job.hpp"
#include "syntune/tuner/pareto_objective.hpp"

namespace fs = std::filesystem;
using namespace syntune;
using namespace syntune::optimisers;
using namespace syntune::tuner;

namespace {

std::vector<ObjectiveVector> front_of(const std::vector<ObjectiveVector>& points) {
  std::vector<ObjectiveVector> out;
  for (std::size_t i : non_dominated(points)) out.push_back(points[i]);
  return out;
}

std::string number(double v) {
  std::ostringstream os;
  os << std::setprecision(10) << v;
  return os.str();
}

}  // namespace

int main(int argc, char** argv) {
  std::string file;
  long budget = 2000;
  int n = 8;
  double lo = 1e-4, hi = 0.1;
  std::vector<std::uint64_t> seeds = {1};
  fs::path out = "pareto_vs_sweep";
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      const auto next = [&]() -> std::string {
        if (i + 1 >= argc) {
          std::cerr << a << ": needs a value\n";
          std::exit(2);
        }
        return argv[++i];
      };
      if (a == "--budget")
        budget = std::stol(next());
      else if (a == "--weights")
        n = std::stoi(next());
      else if (a == "--lo")
        lo = std::stod(next());
      else if (a == "--hi")
        hi = std::stod(next());
      else if (a == "-o")
        out = next();
      else if (a == "--seeds") {
        seeds.clear();
        std::stringstream list(next());
        for (std::string s; std::getline(list, s, ',');) seeds.push_back(std::stoull(s));
      } else
        file = a;
    }
  } catch (const std::exception&) {
    std::cerr << "syntune_pareto_vs_sweep: a number is expected after each option\n";
    return 2;
  }
  if (file.empty() || n < 2 || !(lo > 0 && hi > lo) || budget < n) {
    std::cerr << "usage: syntune_pareto_vs_sweep FILE [--budget B] [--weights n] [--lo w] "
                 "[--hi w] [--seeds 1,2] [-o DIR]\n";
    return 2;
  }
  try {
    fs::create_directories(out);
    const TuningSpec base = load_tuning_file(file);
    if (base.objectives.size() != 2 || base.holdout.empty() || seeds.empty())
      throw std::invalid_argument(file + ": needs 2 objectives, a held-out set and a seed");
    const std::vector<double> weights = studies::log_spaced(lo, hi, n);
    std::ostringstream table, points;
    table << "seed,method,budget,hypervolume_training,hypervolume_holdout,front_training,"
             "front_holdout,reference_training,reference_holdout\n";
    points << "seed,method,weight,set," << base.objectives[0].name << "," << base.objectives[1].name
           << "\n";
    std::cout << "file " << file << ", budget " << budget << " simulations per method, " << n
              << " weights in [" << lo << ", " << hi << "]\n";
    std::cout << std::setw(6) << "seed" << std::setw(12) << "method" << std::setw(16)
              << "HV training" << std::setw(16) << "HV held-out" << std::setw(10) << "points"
              << "\n";
    // every seed's fronts, for one reference over all of them at the end
    struct Fronts {
      std::uint64_t seed;
      std::vector<ObjectiveVector> nsga_train, nsga_hold, sweep_train, sweep_hold;
      ObjectiveVector start_train, start_hold;
    };
    std::vector<Fronts> all;
    for (std::uint64_t seed : seeds) {
      TuningSpec spec = base;
      spec.optimiser.portfolio.budget = budget;
      spec.optimiser.portfolio.seed = seed;
      TuningJobOptions options;
      options.out_dir = out / ("nsga2_seed" + std::to_string(seed));
      options.plots = false;
      const ParetoJobResult pareto = run_pareto_job(spec, options);
      std::vector<ObjectiveVector> nsga_train, nsga_hold, sweep_train, sweep_hold;
      for (const ParetoPoint& p : pareto.summary.front) {
        nsga_train.push_back(p.training);
        if (!p.holdout.empty()) nsga_hold.push_back(p.holdout);
      }
      const std::vector<studies::SweepPoint> sweep = studies::sweep_weights(
          spec, weights, budget / n, seed, out / ("sweep_seed" + std::to_string(seed)));
      for (const studies::SweepPoint& p : sweep) {
        if (!p.training.empty()) sweep_train.push_back(p.training);
        if (!p.holdout.empty()) sweep_hold.push_back(p.holdout);
        for (const auto& [set, v] :
             {std::pair{"training", &p.training}, std::pair{"holdout", &p.holdout}}) {
          if (!v->empty())
            points << seed << ",sweep," << p.weight << "," << set << "," << number((*v)[0]) << ","
                   << number((*v)[1]) << "\n";
        }
      }
      for (const ParetoPoint& p : pareto.summary.front) {
        points << seed << ",nsga2,,"
               << "training," << number(p.training[0]) << "," << number(p.training[1]) << "\n";
        if (!p.holdout.empty())
          points << seed << ",nsga2,,holdout," << number(p.holdout[0]) << ","
                 << number(p.holdout[1]) << "\n";
      }
      nsga_hold = front_of(nsga_hold);
      sweep_train = front_of(sweep_train);
      sweep_hold = front_of(sweep_hold);
      const auto common = [](std::vector<ObjectiveVector> a, const std::vector<ObjectiveVector>& b,
                             const ObjectiveVector& start) {
        a.insert(a.end(), b.begin(), b.end());
        if (!start.empty()) a.push_back(start);
        return reference_point(a);
      };
      const ObjectiveVector ref_train =
          common(nsga_train, sweep_train, pareto.summary.start_training);
      const ObjectiveVector ref_hold = common(nsga_hold, sweep_hold, pareto.summary.start_holdout);
      const auto row = [&](const char* method, const std::vector<ObjectiveVector>& train,
                           const std::vector<ObjectiveVector>& hold) {
        const double hv_t = train.empty() ? 0.0 : hypervolume(train, ref_train);
        const double hv_h = hold.empty() || ref_hold.empty() ? 0.0 : hypervolume(hold, ref_hold);
        table << seed << "," << method << "," << budget << "," << number(hv_t) << ","
              << number(hv_h) << "," << train.size() << "," << hold.size() << ",\""
              << number(ref_train[0]) << " " << number(ref_train[1]) << "\",\""
              << (ref_hold.empty() ? std::string()
                                   : number(ref_hold[0]) + " " + number(ref_hold[1]))
              << "\"\n";
        std::cout << std::setw(6) << seed << std::setw(12) << method << std::setw(16)
                  << number(hv_t) << std::setw(16) << number(hv_h) << std::setw(5) << train.size()
                  << "/" << hold.size() << "\n";
        return hv_h;
      };
      all.push_back({seed, nsga_train, nsga_hold, sweep_train, sweep_hold,
                     pareto.summary.start_training, pareto.summary.start_holdout});
      const double a = row("nsga2", nsga_train, nsga_hold);
      const double b = row("sweep", sweep_train, sweep_hold);
      std::cout << "       held-out hypervolume nsga2/sweep = " << number(b > 0 ? a / b : INFINITY)
                << " (reference " << number(ref_hold[0]) << ", " << number(ref_hold[1]) << ")\n";
    }
    // one reference per set over every seed, both methods and the start: the hypervolumes
    // of different seeds are then on one scale, and their medians can be compared
    std::vector<ObjectiveVector> pool_t, pool_h;
    for (const Fronts& f : all) {
      for (const auto* v : {&f.nsga_train, &f.sweep_train})
        pool_t.insert(pool_t.end(), v->begin(), v->end());
      for (const auto* v : {&f.nsga_hold, &f.sweep_hold})
        pool_h.insert(pool_h.end(), v->begin(), v->end());
      if (!f.start_train.empty()) pool_t.push_back(f.start_train);
      if (!f.start_hold.empty()) pool_h.push_back(f.start_hold);
    }
    const ObjectiveVector ref_t = reference_point(pool_t), ref_h = reference_point(pool_h);
    const auto pooled = [&](const char* what, const ObjectiveVector& rt,
                            const ObjectiveVector& rh) {
      std::vector<double> hv[4];
      int ahead_t = 0, ahead_h = 0;
      std::cout << what << " reference, the same for every seed: training (" << number(rt[0])
                << ", " << number(rt[1]) << "), held-out (" << number(rh[0]) << ", "
                << number(rh[1]) << ")\n";
      for (const Fronts& f : all) {
        const auto hv_of = [](const std::vector<ObjectiveVector>& F, const ObjectiveVector& r) {
          return F.empty() ? 0.0 : hypervolume(F, r);
        };
        const double v[4] = {hv_of(f.nsga_train, rt), hv_of(f.sweep_train, rt),
                             hv_of(f.nsga_hold, rh), hv_of(f.sweep_hold, rh)};
        for (int k = 0; k < 4; ++k) hv[k].push_back(v[k]);
        ahead_t += v[0] >= v[1];
        ahead_h += v[2] >= v[3];
        table << f.seed << ",nsga2-" << what << "," << budget << "," << number(v[0]) << ","
              << number(v[2]) << ",,,,\n"
              << f.seed << ",sweep-" << what << "," << budget << "," << number(v[1]) << ","
              << number(v[3]) << ",,,,\n";
        std::cout << "  seed " << f.seed << ": training nsga2 " << number(v[0]) << " sweep "
                  << number(v[1]) << "; held-out nsga2 " << number(v[2]) << " sweep "
                  << number(v[3]) << "\n";
      }
      const auto median = [](std::vector<double> x) {
        std::sort(x.begin(), x.end());
        const std::size_t m = x.size();
        return m % 2 ? x[m / 2] : 0.5 * (x[m / 2 - 1] + x[m / 2]);
      };
      std::cout << "median over " << all.size() << " seeds: training nsga2 "
                << number(median(hv[0])) << " sweep " << number(median(hv[1])) << " (ratio "
                << number(median(hv[0]) / median(hv[1])) << ", nsga2 >= sweep on " << ahead_t
                << " seeds); held-out nsga2 " << number(median(hv[2])) << " sweep "
                << number(median(hv[3])) << " (ratio " << number(median(hv[2]) / median(hv[3]))
                << ", nsga2 >= sweep on " << ahead_h << " seeds)\n";
    };
    pooled("pooled", ref_t, ref_h);
    // the start's own values as the reference: the area of trade-offs that improve on the
    // start in both objectives (the same for every seed and method)
    if (!all.empty() && !all.front().start_train.empty() && !all.front().start_hold.empty())
      pooled("vs-start", all.front().start_train, all.front().start_hold);
    write_file_atomically(out / "pareto_vs_sweep.csv", table.str());
    write_file_atomically(out / "points.csv", points.str());
  } catch (const std::exception& e) {
    std::cerr << "syntune_pareto_vs_sweep: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
