// libFuzzer target: comparison files (parse_json, then studies::load_comparison).
//
// Tuning files named by a variant resolve against experiments/compare/ of the source tree,
// as the shipped comparisons do; the loader only reads them. Bad input must be an
// InputError naming the comparison file (a variant's own file is named after it); any
// other exception escaping, a crash, a sanitizer report or a hang is a finding. An accepted
// file must have variants, each with a tuning spec and the comparison's held-out scenarios.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/studies/comparison.hpp"

namespace {

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_comparison: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir =
      std::filesystem::path(SYNTUNE_SOURCE_DIR) / "experiments" / "compare";
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json doc = syntune::parse_json(text, "fuzz_compare.json");
    const syntune::studies::ComparisonSpec spec =
        syntune::studies::load_comparison(doc, "fuzz_compare.json", dir);
    if (spec.variants.empty()) finding("an accepted comparison without variants", text);
    for (const syntune::studies::ComparisonVariant& v : spec.variants) {
      if (v.spec.holdout.size() != spec.holdout.size()) {
        finding("a variant without the comparison's held-out scenarios", v.name);
      }
    }
  } catch (const syntune::InputError& e) {
    if (std::string(e.what()).find("fuzz_compare.json") == std::string::npos) {
      finding("an InputError that does not name the input", e.what());
    }
  }
  return 0;
}
