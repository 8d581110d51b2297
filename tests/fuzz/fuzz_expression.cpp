// libFuzzer target: the expression-plant parser (ExpressionPlant compiles muParser
// expressions), then its evaluation at ordinary and extreme states.
//
// The input is text, one expression per line:
//   f1 \n b1 [\n f2 \n b2]
// One or two lines give one channel of order 2 (states y, y_d1); three or more give two
// channels, y1 of order 2 (y1, y1_d1) and y2 of order 3 (y2, y2_d1, y2_d2). A b line
// with '|' is a row of B ("b11|b12"). The parameters a = 0.5, b = 2, k = -1 and w = 1.2
// are defined. A rejected expression must be an InputError; any other exception
// escaping, a crash, a sanitizer report or a hang is a finding.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <string>
#include <vector>

#include "syntune/core/errors.hpp"
#include "syntune/plants/expression_plant.hpp"

namespace {

// SYNTUNE_FUZZ_VERBOSE=1 prints each rejection (to check that seeds load).
void rejected(const syntune::InputError& e) {
  static const bool verbose = std::getenv("SYNTUNE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
}

std::vector<std::string> split(const std::string& text, char sep) {
  std::vector<std::string> out(1);
  for (const char ch : text) {
    if (ch == sep) {
      out.emplace_back();
    } else {
      out.back() += ch;
    }
  }
  return out;
}

std::vector<syntune::ExpressionChannel> channels_of(const std::string& text) {
  std::vector<std::string> lines = split(text, '\n');
  const bool two = lines.size() >= 3;
  lines.resize(4);
  std::vector<syntune::ExpressionChannel> out;
  for (int j = 0; j < (two ? 2 : 1); ++j) {
    syntune::ExpressionChannel c;
    c.output = two ? "y" + std::to_string(j + 1) : "y";
    c.input = two ? "u" + std::to_string(j + 1) : "u";
    c.order = two && j == 1 ? 3 : 2;
    c.f = lines[2 * j];
    c.b = split(lines[2 * j + 1], '|');
    out.push_back(c);
  }
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const syntune::ParameterTable parameters({{"a", 0.5, "", "", -INFINITY, INFINITY},
                                            {"b", 2.0, "", "", -INFINITY, INFINITY},
                                            {"k", -1.0, "", "", -INFINITY, INFINITY},
                                            {"w", 1.2, "", "", -INFINITY, INFINITY}});
  try {
    const syntune::ExpressionPlant plant("fuzz", channels_of(text), parameters, "fuzz: plant");
    const int nx = plant.state_dim(), m = plant.channel_count();
    const double inf = std::numeric_limits<double>::infinity();
    for (const double v : {0.0, 0.5, -1.0, 1e300, -1e300, inf, std::nan("")}) {
      syntune::StateVector x = syntune::StateVector::Constant(nx, v);
      syntune::ChannelVector u = syntune::ChannelVector::Constant(m, v);
      syntune::ChannelVector d = syntune::ChannelVector::Zero(m);
      syntune::StateVector xdot;
      syntune::NormalForm nf;
      syntune::OutputDerivatives y;
      plant.dynamics(v, x, u, d, xdot);
      plant.normal_form(v, x, nf);
      plant.output_derivatives(x, y);
      try {
        plant.check_finite(v, x);
      } catch (const syntune::InputError&) {
        // not finite here: what check_finite is for
      }
    }
  } catch (const syntune::InputError& e) {
    rejected(e);
    // rejected, as it should be
  }
  return 0;
}
