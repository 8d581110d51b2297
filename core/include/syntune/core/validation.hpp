#pragma once
// Range checks whose error messages name the key and the allowed range, e.g.
//   "fintsc.json: controller.alpha1 = 2.5 is outside the allowed range (1, 2)".
#include <limits>
#include <string>
#include <string_view>

#include "syntune/core/errors.hpp"

namespace syntune {

struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = true;
  bool hi_open = true;

  static Range open(double lo, double hi) { return {lo, hi, true, true}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range positive() { return {0.0, std::numeric_limits<double>::infinity(), true, true}; }
  static Range non_negative() {
    return {0.0, std::numeric_limits<double>::infinity(), false, true};
  }
  static Range at_least(double lo) {
    return {lo, std::numeric_limits<double>::infinity(), false, true};
  }

  bool contains(double v) const;
  std::string text() const;  ///< "(1, 2)", "> 0", "≥ 0", "[0, 1]"
};

/// `v` as messages show a value: 6 significant digits ("-1e+308", not 309 digits).
std::string message_number(double v);

/// @throws InputError "<context>.<key> = <value> is outside the allowed range <range>".
void require_in(double value, const Range& range, const Location& context, std::string_view key);

}  // namespace syntune
