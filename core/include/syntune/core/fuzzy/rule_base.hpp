#pragma once
// A two-input rule base with interval consequents, as the AFINTSC µ schedule uses it
// (paper section 2.3, Table 1, eq. (21)).
//
//   inputs:  x_k = clamp(|input_k| / scale_k, 0, universe_max_k), k = 1, 2 (|e|, |ė|)
//   rule (i, j):  IF x_1 is A_i AND x_2 is B_j THEN y ∈ [y̲, ȳ] of consequent table[i][j]
//   firing (eq. (18)): f̲ = T(µ̲_Ai(x_1), µ̲_Bj(x_2)),  f̄ = T(µ̄_Ai(x_1), µ̄_Bj(x_2)),
//                      T = product (default) or minimum
//   consequents: γ·[0.05, 0.15] (S), γ·[0.45, 0.55] (M), γ·[0.85, 0.95] (B), eq. (21)
//
// paper_default(γ) is Table 1 (rows |e| = S, M, B; columns |ė| = S, M, B):
//           |ė| S  M  B
//   |e| S       B  B  M
//   |e| M       B  M  S
//   |e| B       M  S  S
// with Gaussian sets of uncertain σ ∈ [0.15, 0.25] centred at 0, 0.5, 1 on [0, 1].
#include <array>
#include <string>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/core/fuzzy/membership.hpp"

namespace syntune {

enum class TNorm { product, minimum };

struct FuzzyInput {
  std::string name;
  double scale = 1.0;         ///< input units per normalised unit, > 0
  double universe_max = 1.0;  ///< inputs are clamped to [0, universe_max]
  std::vector<std::string> set_names;
  std::vector<IntervalMembership> sets;

  double normalise(double value) const;
};

struct ConsequentSet {
  std::string name;
  double lower = 0.0;  ///< y̲ (already multiplied by γ)
  double upper = 0.0;  ///< ȳ
};

struct FuzzyRuleBase {
  std::array<FuzzyInput, 2> inputs;
  std::vector<ConsequentSet> consequents;
  std::vector<std::vector<int>> table;  ///< [set of input 1][set of input 2] → consequent
  TNorm t_norm = TNorm::product;
  /// Output when no rule fires (every upper firing 0), in output units.
  double fallback = 0.0;

  int rule_count() const;
  /// @throws InputError naming `context` if sizes disagree or an index is out of range.
  void validate(const Location& context) const;

  /// Table 1 with the consequents of eq. (21) scaled by γ; fallback = the M centre, γ/2.
  static FuzzyRuleBase paper_default(double gamma);
};

}  // namespace syntune
