// libFuzzer target: reproduction files (parse_json, then studies::load_reproduction).
//
// Rows name experiments and gains files relative to experiments/paper/ of the source tree,
// as the shipped files do; the loader only reads them (and loads each row's experiment
// with its patches). Bad input must be an InputError naming the reproduction file; any
// other exception escaping, a crash, a sanitizer report or a hang is a finding. An accepted
// file must have rows, and its plots and checks must name rows it has.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/studies/reproduction.hpp"

namespace {

[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "fuzz_reproduction: %s: %s\n", what, detail.c_str());
  std::abort();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir =
      std::filesystem::path(SYNTUNE_SOURCE_DIR) / "experiments" / "paper";
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json doc = syntune::parse_json(text, "fuzz_reproduce.json");
    const syntune::studies::ReproductionSpec spec =
        syntune::studies::load_reproduction(doc, "fuzz_reproduce.json", dir);
    const std::size_t rows = spec.rows.size();
    if (rows == 0) finding("an accepted file without rows", text);
    for (const auto& p : spec.plots) {
      for (std::size_t r : p.rows) {
        if (r >= rows) finding("a plot naming a row the file does not have", text);
      }
    }
    for (const auto& c : spec.checks) {
      for (const auto* list : {&c.rows, &c.than}) {
        for (std::size_t r : *list) {
          if (r >= rows) finding("a check naming a row the file does not have", text);
        }
      }
    }
  } catch (const syntune::InputError& e) {
    if (std::string(e.what()).find("fuzz_reproduce.json") == std::string::npos) {
      finding("an InputError that does not name the input", e.what());
    }
  }
  return 0;
}
