// Stress: random gain vectors drawn from each law's whole allowed range, its extremes
// included, through every controller on every plant. Every run must either complete with
// finite metrics and a finite cost, or stop as diverged with a reason; nothing may crash
// or throw. The loader refuses a value only with an InputError that names its key.
//
// The allowed ranges are those of the validate() functions (core/src/controllers.cpp,
// core/src/fintsc_nth.cpp): a range unbounded above is drawn log-uniformly, half the time
// over the plausible decades [1e-6, 1e6] and half over the whole double range
// [1e-300, 1e300]; one key in eight takes an extreme instead (a closed bound itself, the
// double next to an open bound, the smallest subnormal, the largest finite double).
// Fixed seeds: every run of this test draws the same vectors.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/tuner/cost.hpp"
#include "test_support.hpp"

using namespace syntune;
using nlohmann::json;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// An allowed range, as validate() states it, and a nominal value inside it.
struct Key {
  std::string name;  ///< the key of the controller section ("mu.value": of its mu)
  double lo, hi;
  bool lo_open, hi_open;
  double nominal;
};

Key positive(const std::string& k, double v) {
  return {k, 0.0, kInf, true, true, v};
}
Key non_negative(const std::string& k, double v) {
  return {k, 0.0, kInf, false, true, v};
}
Key open_unit(const std::string& k, double v) {
  return {k, 1.0, 2.0, true, true, v};
}  // (1, 2)
Key any_finite(const std::string& k, double v) {
  return {k, -kInf, kInf, true, true, v};
}

class Draw {
 public:
  explicit Draw(std::uint64_t seed) : rng_(seed) {}

  double uniform() { return static_cast<double>(rng_() >> 11) * 0x1.0p-53; }  // [0, 1)
  std::size_t below(std::size_t n) { return static_cast<std::size_t>(uniform() * n); }

  /// The extremes of a range: its bounds, or the doubles next to open bounds.
  static std::vector<double> extremes(const Key& k) {
    std::vector<double> out;
    if (std::isinf(k.lo)) {
      out.push_back(std::numeric_limits<double>::lowest());
    } else if (k.lo_open) {
      out.push_back(std::nextafter(k.lo, kInf));
      if (k.lo == 0.0) out.push_back(std::numeric_limits<double>::denorm_min());
    } else {
      out.push_back(k.lo);
    }
    if (std::isinf(k.hi)) {
      out.push_back(std::numeric_limits<double>::max());
    } else {
      out.push_back(k.hi_open ? std::nextafter(k.hi, -kInf) : k.hi);
    }
    return out;
  }

  /// A value in k's range. Wild: the whole range, one draw in eight an extreme; tame:
  /// within three decades of the nominal value (bounded ranges: uniform either way).
  double value(const Key& k, bool wild) {
    if (wild && below(8) == 0) {
      const std::vector<double> e = extremes(k);
      return e[below(e.size())];
    }
    if (std::isfinite(k.lo) && std::isfinite(k.hi)) {
      const double v = k.lo + (k.hi - k.lo) * uniform();
      return v == k.lo && k.lo_open ? std::nextafter(k.lo, kInf) : v;
    }
    // log-uniform magnitude: the plausible decades or the whole double range
    const double decades = !wild ? 3.0 : below(2) == 0 ? 6.0 : 300.0;
    const double centre = wild || k.nominal == 0.0 ? 1.0 : std::abs(k.nominal);
    const double magnitude = centre * std::pow(10.0, decades * (2.0 * uniform() - 1.0));
    if (std::isinf(k.lo)) return below(2) == 0 ? magnitude : -magnitude;
    return k.lo + magnitude;
  }

 private:
  std::mt19937_64 rng_;
};

// ---- the plants, each with a short scenario (0.5 s)

json scenario(double offset = 0.0, double amplitude = 1.0, int substeps = 1) {
  return {{"horizon", 0.5},
          {"Ts", 1e-3},
          {"integrator", {{"type", "rk4"}, {"substeps", substeps}}},
          {"reference", {{"offset", offset}, {"sines", {{{"amplitude", amplitude}}}}}}};
}

struct PlantCase {
  std::string name;
  int channels;
  int order;  ///< relative degree of every channel
  json plant;
  json scenario;
};

PlantCase robot2dof() {
  return {"robot2dof",
          2,
          2,
          {{"type", "robot2dof"}, {"initial_state", {0.6, 0.2, 0.0, 0.0}}},
          scenario()};
}
PlantCase servo_hydraulic() {
  return {"servo_hydraulic",
          1,
          3,
          {{"type", "servo_hydraulic"}, {"initial_outputs", {0.3, 0.78, 0.0}}},
          scenario(0.5, 0.2, 4)};
}
PlantCase integrator_chain(int n) {
  return {"integrator_chain(n=" + std::to_string(n) + ")",
          1,
          n,
          {{"type", "integrator_chain"},
           {"parameters", {{"n", n}, {"a1", 0.5}, {"b", 2.0}}},
           {"initial_state", std::vector<double>(static_cast<std::size_t>(n), 0.0)}},
          scenario()};
}
PlantCase pendulum() {
  return {"pendulum", 1, 2, {{"type", "pendulum"}, {"initial_state", {0.5, 0.0}}}, scenario()};
}
PlantCase duffing_expression() {
  return {
      "expression(duffing)",
      1,
      2,
      {{"type", "expression"},
       {"parameters", {{"delta", 0.3}, {"alpha", -1.0}, {"beta", 1.0}}},
       {"channels",
        {{{"output", "x"}, {"order", 2}, {"f", "-delta*x_d1 - alpha*x - beta*x^3"}, {"b", "1"}}}},
       {"initial_state", {1.0, 0.0}}},
      scenario(0.0, 0.5)};
}

// ---- the laws: the keys each draws, and how they enter the controller section

enum class Law { fintsc_manual, fintsc_it2, fintsc_type1, ntsmc, synergetic };

const char* name_of(Law law) {
  switch (law) {
    case Law::fintsc_manual:
      return "fintsc/manual";
    case Law::fintsc_it2:
      return "fintsc/it2";
    case Law::fintsc_type1:
      return "fintsc/type1";
    case Law::ntsmc:
      return "ntsmc";
    case Law::synergetic:
      return "synergetic";
  }
  return "?";
}

// For n ≥ 3 every αi of the chain αi = α(i−1)/(2 − α(i−1)) must lie in (1, 2), so α1
// lies in (1, b1): bn = 2, b(i−1) = 2·bi/(1 + bi), the inverse of the chain map (n = 3:
// 8/7).
double alpha1_bound(int order) {
  double b = 2.0;
  for (int i = order; i > 1; --i) b = 2.0 * b / (1.0 + b);
  return b;
}

std::vector<Key> keys_of(Law law, int order) {
  std::vector<Key> k;
  switch (law) {
    case Law::fintsc_manual:
    case Law::fintsc_it2:
    case Law::fintsc_type1: {
      // c1..c(n-1) >= 0, cn > 0; nominal: the paper's (n = 2, 3) or (r + 1)^4's
      const std::vector<double> c = order == 2   ? std::vector<double>{11.0, 10.1}
                                    : order == 3 ? std::vector<double>{2.72, 0.24, 0.10}
                                                 : std::vector<double>{4.0, 6.0, 4.0, 1.0};
      for (int i = 1; i < order; ++i) k.push_back(non_negative("c" + std::to_string(i), c[i - 1]));
      k.push_back(positive("c" + std::to_string(order), c.back()));
      k.push_back(order == 2 ? open_unit("alpha1", 1.1064)
                             : Key{"alpha1", 1.0, alpha1_bound(order), true, true, 1.01});
      k.push_back(open_unit("nu_over_rho", 1.2));
      k.push_back(any_finite("eta_d", 0.0));
      k.push_back(non_negative("epsilon_s", 1e-6));
      if (order > 2) k.push_back(positive("epsilon_g", 1e-3));
      if (law == Law::fintsc_manual) {
        k.push_back(positive("mu.value", 0.002));
      } else {
        k.push_back(positive("mu.gamma", 0.003));
        k.push_back(positive("mu.inputs.e.scale", 0.5));
        k.push_back(positive("mu.inputs.de.scale", 2.0));
      }
      break;
    }
    case Law::ntsmc:
      if (order == 2) {
        k = {positive("beta", 4.0), open_unit("p_over_q", 1.5)};
      } else {
        k = {positive("beta2", 0.21), open_unit("p2_over_q2", 1.25), positive("beta3", 0.66),
             open_unit("p3_over_q3", 1.1), positive("epsilon", 1e-3)};
      }
      k.push_back(non_negative("eta", 1.0));
      k.push_back(non_negative("eta_d", 0.0));
      k.push_back(positive("phi", 0.05));
      break;
    case Law::synergetic:
      k = {positive("lambda", 5.0), positive("T", 0.05)};
      break;
  }
  return k;
}

// One controller section: `values[i][j]` is key i on channel j (one entry: every channel).
json controller_of(Law law, const std::vector<Key>& keys,
                   const std::vector<std::vector<double>>& values, const std::string& choice,
                   const std::string& surface = "") {
  json c;
  c["type"] = law == Law::ntsmc ? "ntsmc" : law == Law::synergetic ? "synergetic" : "fintsc";
  if (law == Law::fintsc_it2 || law == Law::fintsc_type1) {
    c["mu"] = {{"type", law == Law::fintsc_it2 ? "it2" : "type1"}};
    if (law == Law::fintsc_it2) c["mu"]["reducer"] = choice;
  }
  if (law == Law::ntsmc) c["switch"] = choice;
  if (!surface.empty()) c["surface"] = surface;
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const std::string& k = keys[i].name;
    if (k.rfind("mu.", 0) == 0) {
      json* at = &c["mu"];
      std::string rest = k.substr(3);
      for (std::size_t dot; (dot = rest.find('.')) != std::string::npos;
           rest = rest.substr(dot + 1))
        at = &(*at)[rest.substr(0, dot)];
      (*at)[rest] = values[i][0];  // a mu object applies to every channel
    } else {
      c[k] = values[i].size() == 1 ? json(values[i][0]) : json(values[i]);
    }
  }
  return c;
}

// Every key at its nominal value but key `i`, which is `v`.
json controller_with(Law law, const std::vector<Key>& keys, std::size_t i, double v,
                     const std::string& choice) {
  std::vector<std::vector<double>> values;
  for (std::size_t k = 0; k < keys.size(); ++k) values.push_back({k == i ? v : keys[k].nominal});
  return controller_of(law, keys, values, choice);
}

// The discrete choice drawn with each vector: NTSMC's switch function or the IT2 type
// reducer ("" for none); and the nth-order FINTSC surface.
std::vector<std::string> choices_of(Law law) {
  if (law == Law::ntsmc) return {"sign", "sat", "tanh"};
  if (law == Law::fintsc_it2) return {"km", "ekm", "eiasc", "exhaustive", "nie_tan", "wu_mendel"};
  return {""};
}
std::vector<std::string> surfaces_of(Law law, int order) {
  if (law <= Law::fintsc_type1 && order > 2) return {"exact", "paper", "nonsingular"};
  return {""};
}

struct Tally {
  int runs = 0, completed = 0, diverged = 0, rejected = 0;
  std::map<std::string, int> reasons;  ///< divergence reasons, numbers stripped
};

// The reason with each number replaced by '#', so that alike divergences group.
std::string reason_kind(const std::string& reason) {
  std::string out;
  for (std::size_t i = 0; i < reason.size(); ++i) {
    const auto digit = [&](std::size_t k) {
      return k < reason.size() && std::isdigit(static_cast<unsigned char>(reason[k]));
    };
    if (digit(i) || ((reason[i] == '-' || reason[i] == '.') && digit(i + 1))) {
      while (i + 1 < reason.size() && (digit(i + 1) || std::strchr(".eE+-", reason[i + 1]))) ++i;
      out += '#';
    } else {
      out += reason[i];
    }
  }
  return out.substr(0, 70);
}

std::string text(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

bool all_finite(const ChannelMetrics& m) {
  for (double v : {m.rmse_e, m.rmse_de, m.iae, m.itae, m.effort, m.total_variation,
                   m.hf_power_share, m.max_abs_u, m.time_saturated})
    if (!std::isfinite(v)) return false;
  return true;
}

// Loads and runs one document; records the outcome and fails the test on any other.
void run_one(const json& doc, const std::vector<Key>& keys, const std::string& what, Tally& tally) {
  ++tally.runs;
  Experiment ex;
  try {
    ex = load_experiment(doc, "stress");
  } catch (const InputError& e) {
    // only a constraint between keys may refuse in-range values: the αi chain of n ≥ 3
    // (alpha1 too close to 2), or a γ so small or large that γ·fallback leaves (0, ∞)
    const std::string msg = e.what();
    bool names_a_key = false;
    for (const Key& k : keys) {
      const std::string leaf = k.name.substr(k.name.rfind('.') + 1);
      names_a_key |= msg.find(leaf + " = ") != std::string::npos;
    }
    EXPECT_TRUE(names_a_key) << what << ": a refusal that names no key: " << msg;
    const bool chain = msg.find("alpha1 = ") != std::string::npos &&
                       msg.find("outside (1, 2)") != std::string::npos;
    const bool gamma = msg.find("gamma = ") != std::string::npos &&
                       msg.find("gamma * fallback") != std::string::npos;
    EXPECT_TRUE(chain || gamma) << what << ": in-range values refused: " << msg << "\n"
                                << doc["controller"].dump();
    ++tally.rejected;
    return;
  }
  SimulationResult r;
  try {
    r = syntune::testing::run(ex, false);
  } catch (const std::exception& e) {
    ADD_FAILURE() << what << ": simulate threw: " << e.what() << "\n" << doc["controller"].dump();
    return;
  }
  tuner::CostSpec cost;
  cost.channels.assign(r.channels.size(), tuner::ChannelCostWeights{1.0, 0.0, 0.0, 1.0, 0.0});
  cost.effort = 1e-6;
  cost.total_variation = 1e-6;
  const double J = cost.scenario_cost(r, ex.scenario.horizon);
  ASSERT_TRUE(std::isfinite(J)) << what << ": cost " << J;
  if (r.diverged()) {
    ++tally.diverged;
    EXPECT_FALSE(r.reason.empty()) << what << ": diverged without a reason";
    EXPECT_GE(J, cost.divergence_penalty) << what;
    ++tally.reasons[reason_kind(r.reason)];
    return;
  }
  ASSERT_EQ(r.status, RunStatus::completed) << what;
  ++tally.completed;
  for (std::size_t j = 0; j < r.channels.size(); ++j) {
    EXPECT_TRUE(all_finite(r.channels[j]))
        << what << ": completed with non-finite metrics on channel " << j << "\n"
        << doc["controller"].dump();
  }
  EXPECT_LT(J, cost.failed_cost()) << what << ": a completed run costs as a failed one";
}

// Random vectors, then every extreme of every key with the others at their defaults.
void stress(const PlantCase& plant, std::uint64_t seed, int vectors) {
  Draw draw(seed);
  int runs = 0, diverged = 0;
  for (Law law :
       {Law::fintsc_manual, Law::fintsc_it2, Law::fintsc_type1, Law::ntsmc, Law::synergetic}) {
    if (law == Law::ntsmc && plant.order > 3) continue;  // NTSMC is defined for n = 2, 3
    const std::vector<Key> keys = keys_of(law, plant.order);
    const std::vector<std::string> choices = choices_of(law);
    const std::vector<std::string> surfaces = surfaces_of(law, plant.order);
    const std::string label = plant.name + " " + name_of(law);
    Tally tally;
    const auto document = [&](const json& controller) {
      return json{{"plant", plant.plant}, {"controller", controller}, {"scenario", plant.scenario}};
    };
    for (int k = 0; k < vectors; ++k) {
      std::vector<std::vector<double>> values;
      for (const Key& key : keys) {
        const bool per_channel = key.name.rfind("mu.", 0) != 0;
        std::vector<double> v;
        for (int j = 0; j < (per_channel ? plant.channels : 1); ++j)
          v.push_back(draw.value(key, k % 2 == 1));
        values.push_back(v);
      }
      const std::string choice = choices[draw.below(choices.size())];
      const std::string surface = surfaces[draw.below(surfaces.size())];
      const json c = controller_of(law, keys, values, choice, surface);
      run_one(document(c), keys, label + " vector " + std::to_string(k), tally);
    }
    // the extremes, one key at a time, the others at their nominal values
    for (std::size_t i = 0; i < keys.size(); ++i) {
      for (double e : Draw::extremes(keys[i])) {
        const json c = controller_with(law, keys, i, e, choices[0]);
        run_one(document(c), keys, label + " " + keys[i].name + " = " + text(e), tally);
      }
    }
    std::printf("%-34s runs %4d  completed %4d  diverged %4d  refused %3d\n", label.c_str(),
                tally.runs, tally.completed, tally.diverged, tally.rejected);
    for (const auto& [reason, count] : tally.reasons)
      std::printf("    %4d x diverged: %s\n", count, reason.c_str());
    runs += tally.runs;
    diverged += tally.diverged;
  }
  std::printf("%s: %d runs, %d diverged, each with its reason\n", plant.name.c_str(), runs,
              diverged);
}

constexpr int kVectors = 128;

}  // namespace

TEST(Stress, Robot2dof) {
  stress(robot2dof(), 1, kVectors);
}
TEST(Stress, ServoHydraulic) {
  stress(servo_hydraulic(), 2, kVectors);
}
TEST(Stress, IntegratorChainOrder3) {
  stress(integrator_chain(3), 3, kVectors);
}
TEST(Stress, IntegratorChainOrder4) {
  stress(integrator_chain(4), 4, kVectors);
}
TEST(Stress, Pendulum) {
  stress(pendulum(), 5, kVectors);
}
TEST(Stress, ExpressionPlant) {
  stress(duffing_expression(), 6, kVectors);
}

// Out of range: every key, just outside each finite bound and at NaN and infinity, is an
// InputError naming that key.
TEST(Stress, OutOfRangeValuesAreRefusedNamingTheKey) {
  int refused = 0;
  for (const PlantCase& plant : {robot2dof(), servo_hydraulic(), integrator_chain(4)}) {
    for (Law law : {Law::fintsc_manual, Law::fintsc_it2, Law::ntsmc, Law::synergetic}) {
      if (law == Law::ntsmc && plant.order > 3) continue;
      const std::vector<Key> keys = keys_of(law, plant.order);
      for (std::size_t i = 0; i < keys.size(); ++i) {
        const Key& key = keys[i];
        std::vector<double> bad{std::nan(""), kInf, -kInf};
        if (std::isfinite(key.lo))
          bad.push_back(key.lo_open ? key.lo : std::nextafter(key.lo, -kInf));
        if (std::isfinite(key.hi)) {
          // α1's bound for n ≥ 3 is derived (rounded): step clearly past it
          const bool derived = key.name == "alpha1" && plant.order > 2;
          bad.push_back(derived       ? key.hi * (1.0 + 1e-9)
                        : key.hi_open ? key.hi
                                      : std::nextafter(key.hi, kInf));
        }
        for (double v : bad) {
          const json c = controller_with(law, keys, i, v, choices_of(law)[0]);
          const json doc{{"plant", plant.plant}, {"controller", c}, {"scenario", plant.scenario}};
          const std::string what =
              plant.name + " " + name_of(law) + " " + key.name + " = " + text(v);
          try {
            (void)load_experiment(doc, "stress.json");
            ADD_FAILURE() << what << " was accepted";
          } catch (const InputError& e) {
            ++refused;
            const std::string leaf = key.name.substr(key.name.rfind('.') + 1);
            EXPECT_NE(std::string(e.what()).find(leaf + " = "), std::string::npos)
                << what << ": the message does not name the key: " << e.what();
          }
        }
      }
    }
  }
  std::printf("out-of-range values refused: %d\n", refused);
}
