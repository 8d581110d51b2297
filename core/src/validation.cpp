#include "syntune/core/validation.hpp"

#include <cmath>
#include <iomanip>
#include <sstream>

#include "syntune/core/errors.hpp"

namespace syntune {

bool Range::contains(double v) const {
  if (std::isnan(v)) return false;
  const bool above = lo_open ? v > lo : v >= lo;
  const bool below = hi_open ? v < hi : v <= hi;
  return above && below;
}

std::string Range::text() const {
  std::ostringstream os;
  const bool lo_inf = std::isinf(lo), hi_inf = std::isinf(hi);
  if (lo_inf && hi_inf) return "any finite number";
  if (hi_inf) {
    os << (lo_open ? "> " : ">= ") << lo;
  } else if (lo_inf) {
    os << (hi_open ? "< " : "<= ") << hi;
  } else {
    os << (lo_open ? "(" : "[") << lo << ", " << hi << (hi_open ? ")" : "]");
  }
  return os.str();
}

std::string message_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

void require_in(double value, const Range& range, const Location& context, std::string_view key) {
  if (range.contains(value) && std::isfinite(value)) return;
  std::ostringstream os;
  os << value;
  // a value that rounds to a bound's text (1e12 + 1 against 1e+12) is shown in full, so
  // the message never contradicts itself
  for (double bound : {range.lo, range.hi}) {
    std::ostringstream b;
    b << bound;
    if (b.str() == os.str() && bound != value) {
      os.str("");
      os << std::setprecision(17) << value;
    }
  }
  os << " is outside the allowed range " << range.text();
  throw InputError(context.key(key), os.str(), InputError::Form::equals);
}

}  // namespace syntune
