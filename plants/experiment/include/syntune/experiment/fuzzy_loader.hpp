#pragma once
// The "mu" section of a FINTSC controller: a manual µ, or a type-1 / interval type-2
// fuzzy schedule.
//
//   {"type": "manual", "value": 0.002}
//   {"type": "it2" | "type1", "gamma": 0.003, "reducer": "km", "t_norm": "product",
//    "inputs": {"e":  {"scale": 0.5, "universe_max": 1.0,
//                      "sets": [{"name": "S", "shape": "gaussian_uncertain_sigma",
//                                "mean": 0.0, "sigma": [0.15, 0.25], "height": 1.0}, …]},
//               "de": {"scale": 2.0, …}},
//    "consequents": [{"name": "S", "interval": [0.05, 0.15]}, …],   (× gamma)
//    "rules": [["B", "B", "M"], ["B", "M", "S"], ["M", "S", "S"]],  (rows: e sets)
//    "fallback": 0.5}                                                 (× gamma)
//
// Set shapes: gaussian_uncertain_sigma {mean, sigma: [lo, hi]}, gaussian_uncertain_mean
// {mean: [lo, hi], sigma}, triangular {points: [a, b, c], lower_scale, lower_lag: [l, r]},
// trapezoidal {points: [a, b, c, d], lower_scale, lower_lag}; all with optional height.
// Every key is optional; the defaults are the paper's Table 1 and eq. (21)
// (FuzzyRuleBase::paper_default).
#include <memory>

#include "syntune/core/controllers/mu_schedule.hpp"
#include "syntune/core/fuzzy/fuzzy_system.hpp"
#include "syntune/io/json_reader.hpp"

namespace syntune {

/// The rule base of a fuzzy "mu" section (consequents and fallback already × gamma).
FuzzyRuleBase load_rule_base(JsonObject& mu);

/// A µ schedule; `mu` is consumed and finished.
std::shared_ptr<const MuSchedule> load_mu_schedule(JsonObject& mu);

}  // namespace syntune
