// Bad input that used to crash or misreport: deep nesting, numbers beyond a double,
// folders given as files, huge integers. Each must exit 2 naming the file and the key,
// quickly, without a crash and without writing anything.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "syntune/core/errors.hpp"
#include "syntune/experiment/experiment.hpp"
#include "syntune/io/json_reader.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace syntune;

namespace {

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("limits", name);
}

using syntune::testing::Outcome;

// The command line, its log kept in the test's folder.
Outcome run_cli(const std::string& args, const fs::path& dir) {
  return syntune::testing::run_command("'" + std::string(SYNTUNE_BINARY) + "' " + args,
                                       dir / "cli.log");
}

/// What parse_json says of `text` (as `source`): its error, or "parsed".
std::string parse_message(const std::string& text, const std::string& source) {
  try {
    (void)parse_json(text, source);
  } catch (const InputError& e) {
    return e.what();
  }
  return "parsed";
}

}  // namespace

// json_depth counts as the parser does: a document is read exactly when its depth is at
// most kMaxJsonDepth + 1, so "leave kEmbeddingDepth levels" is a real bound.
TEST(JsonDepth, CountsAsTheParserDoes) {
  for (int levels = 1; levels <= kMaxJsonDepth + 3; ++levels) {
    const std::string text = std::string(static_cast<std::size_t>(levels), '[') +
                             std::string(static_cast<std::size_t>(levels), ']');
    bool parsed = true;
    try {
      EXPECT_EQ(json_depth(parse_json(text, "nested")), levels);
    } catch (const InputError&) {
      parsed = false;
    }
    EXPECT_EQ(parsed, levels <= kMaxJsonDepth + 1) << levels;
  }
  EXPECT_EQ(json_depth(nlohmann::json(1.5)), 0);
  EXPECT_EQ(json_depth(nlohmann::json::object()), 1);
}

TEST(InputLimits, DeeplyNestedDocumentsAreRefusedWhileParsing) {
  const fs::path dir = fresh_dir("deep");
  // 100 000 nested objects under an unknown key, and 300 000 nested arrays
  std::string objects = "{\"syntune_experiment\": 1, \"junk\": ";
  for (int i = 0; i < 100000; ++i) objects += "{\"a\": ";
  objects += "1";
  for (int i = 0; i < 100000; ++i) objects += "}";
  objects += "}";
  std::ofstream(dir / "objects.json") << objects;
  std::string arrays(300000, '[');
  arrays += std::string(300000, ']');
  std::ofstream(dir / "arrays.json") << arrays;
  for (const char* file : {"objects.json", "arrays.json"}) {
    const Outcome r =
        run_cli("simulate " + (dir / file).string() + " -o " + (dir / "out").string(), dir);
    EXPECT_EQ(r.status, 2) << file << ": " << r.output;
    EXPECT_NE(r.output.find("nested deeper than"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(file), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(dir / "out"));
    for (const char* command : {"validate", "resolve"}) {
      EXPECT_EQ(run_cli(std::string(command) + " " + (dir / file).string(), dir).status, 2)
          << command << " " << file;
    }
  }
  // the limit itself: kMaxJsonDepth levels parse, one more does not
  std::string ok(kMaxJsonDepth, '['), too_deep(kMaxJsonDepth + 2, '[');
  ok += std::string(kMaxJsonDepth, ']');
  too_deep += std::string(kMaxJsonDepth + 2, ']');
  EXPECT_NO_THROW((void)parse_json(ok, "ok.json"));
  EXPECT_THROW((void)parse_json(too_deep, "deep.json"), InputError);
  fs::remove_all(dir);
}

// A syntax error says where and what: the line, the column and what the parser expected,
// without the library's tag, and bounded however long the offending token is.
TEST(InputLimits, ASyntaxErrorNamesTheLineTheColumnAndWhatWasExpected) {
  const auto message = [](const std::string& text) { return parse_message(text, "bad.json"); };
  const std::string comma = message("{\n  \"a\": [1, 2,, 3]\n}\n");
  EXPECT_NE(comma.find("bad.json"), std::string::npos) << comma;
  EXPECT_NE(comma.find("line 2, column 14"), std::string::npos) << comma;
  EXPECT_NE(comma.find("unexpected ','"), std::string::npos) << comma;
  EXPECT_NE(comma.find("expected '[', '{', or a literal"), std::string::npos) << comma;
  EXPECT_EQ(comma.find("json.exception"), std::string::npos) << comma;
  const std::string brace = message("{\"a\": 1\n");
  EXPECT_NE(brace.find("line 2, column 1"), std::string::npos) << brace;
  EXPECT_NE(brace.find("expected '}'"), std::string::npos) << brace;
  // an invalid literal of a million characters: the message stays short
  const std::string long_token = message("{\"a\": t" + std::string(1000000, 'x') + "}");
  EXPECT_NE(long_token.find("line 1"), std::string::npos) << long_token.substr(0, 400);
  EXPECT_LT(long_token.size(), 400u);
}

// A key given twice in one object is refused at its path (the JSON library would keep the
// last value without a word: "c1": -5, "c1": 11 read as 11); equal keys in different
// objects, and in an object inside a list, are each their object's own.
TEST(InputLimits, AKeyGivenTwiceInOneObjectIsRefusedAtItsPath) {
  const auto message = [](const std::string& text) { return parse_message(text, "dup.json"); };
  EXPECT_EQ(message(R"({"a": {"k": 1}, "b": {"k": 2}, "c": [{"k": 1}, {"k": 2}]})"), "parsed");
  const std::string twice = message(R"({"controller": {"c1": -5, "c2": 1, "c1": 11}})");
  EXPECT_NE(twice.find("dup.json: controller.c1: given twice"), std::string::npos) << twice;
  const std::string in_list = message(R"({"s": [{"k": 1}, {"k": 1, "k": 1}]})");
  EXPECT_NE(in_list.find("dup.json: s[1].k: given twice"), std::string::npos) << in_list;
  const std::string top = message(R"({"name": "a", "name": "a"})");
  EXPECT_NE(top.find("dup.json: name: given twice"), std::string::npos) << top;
  // through the command line: exit 2, the file and the key
  const fs::path dir = fresh_dir("duplicate_key");
  std::ofstream(dir / "x.json") << R"({"plant": {"type": "robot2dof"}, "plant": {}})";
  const Outcome r = run_cli("validate '" + (dir / "x.json").string() + "'", dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("x.json: plant: given twice"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// The JSON library takes a NUL byte for the end of its input: a document, a NUL, then
// anything parsed as the document alone (validate called such a file valid).
TEST(InputLimits, ANulByteIsRefusedWhereItIsNotTakenForTheEnd) {
  const auto message = [](const std::string& text) { return parse_message(text, "nul.json"); };
  const std::string after = message(std::string("{\"syntune_experiment\": 1}\0{garbage", 34));
  EXPECT_NE(after.find("nul.json: not valid JSON: a NUL byte at line 1, column 26"),
            std::string::npos)
      << after;
  const std::string inside = message(std::string("{\n  \"a\": \0 1}", 13));
  EXPECT_NE(inside.find("a NUL byte at line 2, column 8"), std::string::npos) << inside;
  const std::string first = message(std::string("\0{}", 3));
  EXPECT_NE(first.find("a NUL byte at line 1, column 1"), std::string::npos) << first;
  const fs::path dir = fresh_dir("nul_byte");
  std::ofstream(dir / "x.json", std::ios::binary)
      << std::string("{\"syntune_experiment\": 1}\0{garbage", 34);
  const Outcome r = run_cli("validate '" + (dir / "x.json").string() + "'", dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("not valid JSON: a NUL byte at line 1, column 26"), std::string::npos)
      << r.output;
  fs::remove_all(dir);
}

TEST(InputLimits, NumbersBeyondADoubleFoldersAndHugeIntegersExitTwoNamingTheKey) {
  const fs::path dir = fresh_dir("numbers");
  struct Case {
    std::string what, text, needle;
  };
  const std::string base = syntune::testing::default_document().dump();
  const auto with = [&](const std::string& section, const std::string& key,
                        const std::string& raw) {
    // the raw number text goes into the file as written (no double in between)
    nlohmann::json doc = syntune::testing::default_document();
    doc[section][key] = "@@";
    std::string t = doc.dump();
    t.replace(t.find("\"@@\""), 4, raw);
    return t;
  };
  const std::vector<Case> cases = {
      {"1e309", with("scenario", "horizon", "1e309"), "scenario.horizon"},
      {"-1e309 in a list", with("controller", "c", "[1, -1e309]"), "controller.c[1]"},
      {"1e309 after a nested list",
       "{\"plant\": {\"type\": \"robot2dof\", \"initial_outputs\": [[0], [1e400]]}}",
       "plant.initial_outputs[1][0]"},
      {"huge trace_every", with("outputs", "trace_every", "100000000000000000000"),
       "outputs.trace_every"},
      {"negative huge seed", with("scenario", "seed", "-9223372036854775809"), "scenario.seed"},
      {"uint64 seed", with("scenario", "seed", "18446744073709551615"), "scenario.seed"},
      {"fractional trace_every", with("outputs", "trace_every", "2.5"), "outputs.trace_every"},
      {"huge version", "{\"syntune_experiment\": 99999999999999999999}", "syntune_experiment"},
  };
  for (const Case& c : cases) {
    std::ofstream(dir / "experiments.json") << c.text;
    const Outcome r = run_cli(
        "simulate " + (dir / "experiments.json").string() + " -o " + (dir / "out").string(), dir);
    EXPECT_EQ(r.status, 2) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find(c.needle), std::string::npos) << c.what << ": " << r.output;
    EXPECT_NE(r.output.find("experiments.json"), std::string::npos) << c.what << ": " << r.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << c.what;
    EXPECT_LT(r.output.size(), 2000u) << c.what << ": the message quotes a bounded excerpt";
    EXPECT_EQ(r.output.find("json.exception"), std::string::npos) << c.what << ": " << r.output;
    // validate names the same key, not the document
    const Outcome v = run_cli("validate " + (dir / "experiments.json").string(), dir);
    EXPECT_EQ(v.status, 2) << c.what << ": " << v.output;
    EXPECT_NE(v.output.find("experiments.json: " + c.needle + ": "), std::string::npos)
        << c.what << ": " << v.output;
  }
  // a folder given as the input file
  fs::create_directories(dir / "folder.json");
  const Outcome r =
      run_cli("simulate " + (dir / "folder.json").string() + " -o " + (dir / "out").string(), dir);
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("is a folder"), std::string::npos) << r.output;
  const Outcome t =
      run_cli("tune " + (dir / "folder.json").string() + " -o " + (dir / "out").string(), dir);
  EXPECT_EQ(t.status, 2) << t.output;
  EXPECT_FALSE(fs::exists(dir / "out"));
  fs::remove_all(dir);
}
