#pragma once
// Text helpers the tuning layer's printed reports share (private to syntune::tuner).
#include <iomanip>
#include <sstream>
#include <string>

namespace syntune::tuner::report_text {

/// A figure with 17 significant digits: it reads back as the same double (CSV files).
inline std::string exact_number(double v) {
  std::ostringstream os;
  os << std::setprecision(17) << v;
  return os.str();
}

/// A figure with 6 significant digits.
inline std::string short_number(double v) {
  std::ostringstream os;
  os << std::setprecision(6) << v;
  return os.str();
}

/// A name from an input file on one line of the report: a line break in it would forge
/// report lines (the CLI escapes the other control characters).
inline std::string one_line(const std::string& name) {
  std::string out;
  for (char ch : name) {
    if (ch == '\n')
      out += "\\n";
    else if (ch == '\r')
      out += "\\r";
    else
      out += ch;
  }
  return out;
}

}  // namespace syntune::tuner::report_text
