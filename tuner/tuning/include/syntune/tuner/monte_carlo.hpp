#pragma once
// A Monte-Carlo scenario set: one entry of a tuning file's "scenarios" or "holdout" that
// stands for `count` scenarios drawn from stated distributions.
//
//   {"name": "mc", "weight": 1, "disturbance": {"type": "switched_sine"},   // common patch
//    "monte_carlo": {"count": 50, "seed": 7,
//                    "draws": {"mismatch.m2": {"uniform": [0.8, 1.2]},
//                              "disturbance.zeta": {"normal": [5, 1], "clip": [0, 20]},
//                              "disturbance.frequency": {"choice": [1, 3, 5]}}}}
//
// Draw k (1 … count) is the scenario "mc#k" of weight weight/count: the common patch with
// each drawn value written at its path (dot-separated keys of the `scenario` section,
// taken in the keys' sorted order; object keys only, a path cannot enter an array), and its own
// noise seed (the scenario's "seed", unless the common patch or the draws set it). The draws are
// made once, when the file is read, so every candidate of a job meets the same scenarios (common
// random numbers) and the set does not depend on the thread count.
//
// Random numbers: std::mt19937_64 (fully specified by the standard) seeded with `seed`;
// u = (x >> 11)·2⁻⁵³ ∈ [0, 1); uniform [a, b): a + (b − a)·u; normal (m, s): Box–Muller,
// m + s·sqrt(−2 ln(1 − u1))·cos(2π·u2); choice: entry ⌊n·u⌋; then clip to [lo, hi] if
// given. Each draw consumes its values in the same order, so draw k is the same for every
// count ≥ k.
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/io/json_reader.hpp"

namespace syntune::tuner {

struct MonteCarloDraw {
  enum class Kind { uniform, normal, choice };
  std::string path;  ///< "mismatch.m2"
  Kind kind = Kind::uniform;
  double a = 0.0, b = 1.0;             ///< uniform [a, b), normal (mean a, sd b)
  std::vector<nlohmann::json> values;  ///< choice
  bool clipped = false;
  double lo = 0.0, hi = 0.0;
};

struct MonteCarloSpec {
  long count = 1;
  std::uint64_t seed = 1;
  std::vector<MonteCarloDraw> draws;  ///< sorted by path
};

/// The "monte_carlo" object. @throws InputError naming the key and the allowed range.
MonteCarloSpec load_monte_carlo(JsonObject& section);

/// The patches of draws 1 … count: `common` with every drawn value (and a noise seed
/// unless `common` or the draws give "seed") written in.
std::vector<nlohmann::json> monte_carlo_patches(const MonteCarloSpec& spec,
                                                const nlohmann::json& common);

}  // namespace syntune::tuner
