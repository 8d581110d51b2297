#pragma once
// A plant users define in JSON, without recompiling: one or more channels, each a chain
// of integrators in normal form whose drift f and input gains b are expressions
// (muParser syntax) in the states, t and named parameters.
//
//   channel j with output y_j of order n_j has states y_j, y_j_d1, …, y_j_d(n_j−1)
//   (or the n_j names the channel gives in "states"):
//     d/dt y_j_d(k) = y_j_d(k+1),   d/dt y_j_d(n_j−1) = f_j + Σ_k B_jk·u_k + d_j
//   b_j is one expression (B diagonal) or an array of m expressions (row j of B).
//
// Expressions may use every state name, t, every parameter, the muParser functions
// (sin, cos, tan, exp, log, sqrt, abs, sign, min, max, …), ^ for powers, and _pi, _e.
// Parsing errors, unknown symbols and values that are not finite at the initial state
// are InputErrors naming the file, the key and the position in the expression.
//
// muParser's evaluator keeps a private stack, so each thread gets its own compiled
// copy (created on first use): the plant object itself stays const and shareable.
#include <cstdint>
#include <set>
#include <string>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/core/plant.hpp"

namespace syntune {

struct ExpressionChannel {
  std::string output = "y";
  std::string input = "u";
  std::string output_unit, input_unit;  ///< for axis labels; empty: not given
  int order = 2;
  std::string f = "0";
  std::vector<std::string> b{"1"};  ///< 1 entry: B_jj; m entries: row j of B
  /// Names of y, y', …, y^(n−1); empty: output, output_d1, …, output_d(n−1).
  std::vector<std::string> states;
};

class ExpressionPlant final : public Plant {
 public:
  /// @throws InputError (prefixed by `context`, e.g. "file.json: plant") for a malformed
  /// expression, an unknown symbol, or inconsistent channels.
  ExpressionPlant(std::string name, std::vector<ExpressionChannel> channels,
                  const ParameterTable& parameters, const Location& context);
  ~ExpressionPlant() override;

  std::string_view type_name() const override { return "expression"; }
  const std::string& name() const { return name_; }
  PlantLimits default_limits() const override;
  void dynamics(double t, const StateVector& x, const ChannelVector& u, const ChannelVector& d,
                StateVector& xdot) const override;
  void output_derivatives(const StateVector& x, OutputDerivatives& y) const override;
  void normal_form(double t, const StateVector& x, NormalForm& nf) const override;

  /// The parameters that at least one of its expressions (f or b) reads.
  std::set<std::string> parameters_read() const;

  /// @throws InputError naming the expression whose value at (t, x) is not finite.
  void check_finite(double t, const StateVector& x) const;

 private:
  struct Compiled;
  const Compiled& compiled() const;
  void evaluate(double t, const StateVector& x, NormalForm& nf) const;

  std::string name_;
  Location context_;
  std::vector<ExpressionChannel> channels_;
  std::vector<int> offset_;  ///< first state of each channel
  std::uint64_t id_;         ///< key of the per-thread compiled copies
};

}  // namespace syntune
