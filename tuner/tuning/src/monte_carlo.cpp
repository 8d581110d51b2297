#include "syntune/tuner/monte_carlo.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "syntune/core/errors.hpp"
#include "syntune/core/validation.hpp"

namespace syntune::tuner {

using nlohmann::json;

namespace {

std::vector<std::string> split_path(const std::string& path) {
  std::vector<std::string> keys;
  std::size_t start = 0;
  for (;;) {
    const std::size_t dot = path.find('.', start);
    keys.push_back(path.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return keys;
}

std::pair<double, double> two_numbers(JsonObject& d, const std::string& key) {
  const json& v = d.require(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number())
    throw InputError(d.where(key), "expected an array of two numbers");
  const double a = v[0].get<double>(), b = v[1].get<double>();
  if (!std::isfinite(a) || !std::isfinite(b))
    throw InputError(d.where(key), "expected finite numbers");
  return {a, b};
}

MonteCarloDraw load_draw(JsonObject& d, const std::string& path) {
  MonteCarloDraw out;
  out.path = path;
  const int kinds = d.has("uniform") + d.has("normal") + d.has("choice");
  if (kinds != 1)
    throw InputError(d.where(),
                     "give exactly one of \"uniform\": [a, b], \"normal\": [mean, sd] "
                     "and \"choice\": [values]");
  if (d.has("uniform")) {
    out.kind = MonteCarloDraw::Kind::uniform;
    std::tie(out.a, out.b) = two_numbers(d, "uniform");
    if (!(out.a < out.b)) throw InputError(d.where("uniform"), "expected [a, b] with a < b");
  } else if (d.has("normal")) {
    out.kind = MonteCarloDraw::Kind::normal;
    std::tie(out.a, out.b) = two_numbers(d, "normal");
    if (!(out.b >= 0.0)) throw InputError(d.where("normal"), "expected [mean, sd] with sd >= 0");
  } else {
    out.kind = MonteCarloDraw::Kind::choice;
    const json& v = d.require("choice");
    if (!v.is_array() || v.empty())
      throw InputError(d.where("choice"), "expected a non-empty array of values");
    out.values.assign(v.begin(), v.end());
  }
  if (d.has("clip")) {
    if (out.kind == MonteCarloDraw::Kind::choice)
      throw InputError(d.where("clip"), "a choice is not clipped");
    out.clipped = true;
    std::tie(out.lo, out.hi) = two_numbers(d, "clip");
    if (!(out.lo <= out.hi)) throw InputError(d.where("clip"), "expected [lo, hi] with lo <= hi");
  }
  d.finish();
  return out;
}

double unit(std::mt19937_64& rng) {
  return static_cast<double>(rng() >> 11) * 0x1.0p-53;
}

json draw_value(const MonteCarloDraw& d, std::mt19937_64& rng) {
  double v = 0.0;
  switch (d.kind) {
    case MonteCarloDraw::Kind::uniform:
      v = d.a + (d.b - d.a) * unit(rng);
      break;
    case MonteCarloDraw::Kind::normal: {
      const double u1 = unit(rng), u2 = unit(rng);
      v = d.a + d.b * std::sqrt(-2.0 * std::log(1.0 - u1)) * std::cos(2.0 * std::numbers::pi * u2);
      break;
    }
    case MonteCarloDraw::Kind::choice: {
      const auto n = static_cast<double>(d.values.size());
      const auto i = std::min(d.values.size() - 1, static_cast<std::size_t>(n * unit(rng)));
      return d.values[i];
    }
  }
  return d.clipped ? std::clamp(v, d.lo, d.hi) : v;
}

void write_at(json& patch, const std::string& path, json value) {
  json* node = &patch;
  for (const std::string& k : split_path(path)) {
    if (!node->is_object()) *node = json::object();
    node = &(*node)[k];
  }
  *node = std::move(value);
}

}  // namespace

MonteCarloSpec load_monte_carlo(JsonObject& mc) {
  MonteCarloSpec out;
  out.count = mc.integer("count", 1, 1, 1000);
  out.seed = static_cast<std::uint64_t>(mc.integer("seed", 1, 0, 9000000000000000L));
  const json* draws = mc.get("draws");
  if (!draws || !draws->is_object() || draws->empty())
    throw InputError(mc.where("draws"), "expected an object of paths and distributions");
  for (auto it = draws->begin(); it != draws->end(); ++it) {  // sorted keys
    for (const std::string& k : split_path(it.key())) {
      if (k.empty()) {
        throw InputError(mc.where("draws"),
                         "'" + it.key() +
                             "': a draw's path is keys of the scenario section joined by '.', "
                             "none of them empty (array entries cannot be drawn)");
      }
    }
    JsonObject d(*it, mc.source(), mc.child_path("draws") + "." + it.key());
    out.draws.push_back(load_draw(d, it.key()));
  }
  mc.finish();
  return out;
}

std::vector<json> monte_carlo_patches(const MonteCarloSpec& spec, const json& common) {
  std::mt19937_64 rng(spec.seed);
  const bool seeded = common.contains("seed") ||
                      std::any_of(spec.draws.begin(), spec.draws.end(),
                                  [](const MonteCarloDraw& d) { return d.path == "seed"; });
  std::vector<json> out;
  for (long k = 0; k < spec.count; ++k) {
    json patch = common;
    for (const MonteCarloDraw& d : spec.draws) write_at(patch, d.path, draw_value(d, rng));
    const std::uint64_t noise_seed = rng() % 9000000000000000ULL;  // always drawn: see above
    if (!seeded) patch["seed"] = noise_seed;
    out.push_back(std::move(patch));
  }
  return out;
}

}  // namespace syntune::tuner
