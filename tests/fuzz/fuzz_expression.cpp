// libFuzzer target: the expression-plant parser (ExpressionPlant compiles muParser
// expressions), then its evaluation at ordinary and extreme states.
//
// The input is text, one item per line (a trailing newline is ignored):
//   params: a=0.5 b=2      optional: the parameters (default a = 0.5, b = 2, k = -1, w = 1.2)
//   states: x x_d1         optional: channel 1's state names; their count is its order
//   f1                     channel 1 (default states y, y_d1: order 2)
//   b1                     a b line with '|' is a row of B ("b11|b12")
//   f2                     optional: channel 2, y2 of order 3 (y2, y2_d1, y2_d2); with it
//   b2                     channel 1's default states are y1, y1_d1
// A rejected plant must be an InputError naming its context ("fuzz: plant"); any other
// exception escaping, a crash, a sanitizer report or a hang is a finding.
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

// A rejection must say where: its message names the input ("fuzz: plant"), as every
// InputError names its file (and key). SYNTUNE_FUZZ_VERBOSE=1 prints each rejection, to
// check that the seeds load.
void rejected(const syntune::InputError& e) {
  static const bool verbose = std::getenv("SYNTUNE_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "rejected: %s\n", e.what());
  if (std::string(e.what()).find("fuzz: plant") == std::string::npos) {
    std::fprintf(stderr, "fuzz_expression: an InputError that does not name the input: %s\n",
                 e.what());
    std::abort();
  }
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

struct Input {
  syntune::ParameterTable parameters;
  std::vector<syntune::ExpressionChannel> channels;
};

Input input_of(const std::string& text) {
  std::vector<std::string> lines = split(text, '\n');
  if (lines.size() > 1 && lines.back().empty()) lines.pop_back();
  std::vector<syntune::Parameter> parameters;
  std::vector<std::string> states;
  std::size_t first = 0;
  if (first < lines.size() && lines[first].rfind("params:", 0) == 0) {
    for (const std::string& item : split(lines[first].substr(7), ' ')) {
      if (item.empty()) continue;
      const std::size_t eq = item.find('=');
      const std::string value = eq == std::string::npos ? "" : item.substr(eq + 1);
      parameters.push_back(
          {item.substr(0, eq), std::strtod(value.c_str(), nullptr), "", "", -INFINITY, INFINITY});
    }
    ++first;
  } else {
    parameters = {{"a", 0.5, "", "", -INFINITY, INFINITY},
                  {"b", 2.0, "", "", -INFINITY, INFINITY},
                  {"k", -1.0, "", "", -INFINITY, INFINITY},
                  {"w", 1.2, "", "", -INFINITY, INFINITY}};
  }
  if (first < lines.size() && lines[first].rfind("states:", 0) == 0) {
    for (const std::string& name : split(lines[first].substr(7), ' '))
      if (!name.empty()) states.push_back(name);
    ++first;
  }
  lines.erase(lines.begin(), lines.begin() + static_cast<std::ptrdiff_t>(first));
  const bool two = lines.size() >= 3;
  lines.resize(4);
  Input in{syntune::ParameterTable(std::move(parameters)), {}};
  for (int j = 0; j < (two ? 2 : 1); ++j) {
    syntune::ExpressionChannel c;
    c.output = two ? "y" + std::to_string(j + 1) : "y";
    c.input = two ? "u" + std::to_string(j + 1) : "u";
    c.order = two && j == 1 ? 3 : 2;
    if (j == 0 && !states.empty()) {
      c.states = states;
      c.output = states[0];
      c.order = static_cast<int>(states.size());
    }
    c.f = lines[2 * j];
    c.b = split(lines[2 * j + 1], '|');
    in.channels.push_back(c);
  }
  return in;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const Input in = input_of(text);
  try {
    const syntune::ExpressionPlant plant("fuzz", in.channels, in.parameters, "fuzz: plant");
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
