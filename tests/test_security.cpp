// User text never reaches a command language and never breaks a CSV. Experiment names,
// channel names, fuzzy set names and the -o folder carry backticks, both quote kinds, line
// breaks, system(...), !-commands, $(...) and commas: nothing runs, the plots appear, and
// trace.csv reads back through a real CSV parser (python3's csv) with one field per column.
#include <gtest/gtest.h>
#include <charconv>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "syntune/core/trace.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/csv.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/report_table.hpp"
#include "test_support.hpp"

using namespace syntune;
namespace fs = std::filesystem;

namespace {

using syntune::testing::read_text;

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("sec", name);
}

bool on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / program;
    if (::access(p.c_str(), X_OK) == 0) return true;
  }
  return false;
}

// Runs `args` (argv[0] searched in PATH) with no shell; stdout and stderr go to `log`.
int run(const std::vector<std::string>& args, const fs::path& log) {
  posix_spawn_file_actions_t actions;
  ::posix_spawn_file_actions_init(&actions);
  ::posix_spawn_file_actions_addopen(&actions, 1, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  ::posix_spawn_file_actions_adddup2(&actions, 1, 2);
  std::vector<std::string> copy = args;
  std::vector<char*> argv;
  for (std::string& a : copy) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const int rc = ::posix_spawnp(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  ::posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return -1;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Hostile strings. Each would create its own marker file in `dir` if any of it ran.
struct Hostile {
  fs::path dir;
  std::vector<fs::path> markers;

  explicit Hostile(fs::path d) : dir(std::move(d)) {}

  std::string touch(const std::string& tag) {
    markers.push_back(dir / ("PWNED_" + tag));
    return "touch " + markers.back().string();
  }
  std::string name() {
    return "exp `" + touch("name_backtick") + "` 'q' \"q\" ' . system('" + touch("name_sq") +
           "') . '\n!" + touch("name_bang") + "\n$(" + touch("name_dollar") + "), @x {a_b^c}";
  }
  std::string output() {
    return "y,\" . system(\"" + touch("output_dq") + "\") . \"\n!" + touch("output_bang") +
           "\r\neval system('" + touch("output_eval") + "') \\";
  }
  std::string input() { return "u `" + touch("input_backtick") + "`,\"tau\"'"; }
  std::string set(int k) {
    const std::string tag = "set" + std::to_string(k);
    return "S" + std::to_string(k) + " system(\"" + touch(tag + "_sys") + "\") `" +
           touch(tag + "_bt") + "`\n!" + touch(tag + "_bang") + "\n' , \"";
  }
  // The -o folder: a quote, a backtick and $(...) in its name. Its markers are relative
  // (a folder name holds no '/'): they would appear in our working folder or in the
  // output folder, gnuplot's working folder.
  fs::path out_dir(const std::string& tag) {
    const fs::path out = dir / ("out '" + tag + "\" `touch PWNED_" + tag + "_bt` $(touch PWNED_" +
                                tag + "_dollar) !touch PWNED_" + tag + "_bang");
    for (const char* kind : {"_bt", "_dollar", "_bang"}) {
      markers.push_back(fs::current_path() / ("PWNED_" + tag + kind));
      markers.push_back(out / ("PWNED_" + tag + kind));
    }
    return out;
  }
};

// An expression plant (Duffing, explicit state names, so the output and input names are
// free text) under AFINTSC with an IT2 µ whose sets carry hostile names.
nlohmann::json hostile_document(Hostile& h, bool plot) {
  nlohmann::json sets = nlohmann::json::array();
  for (int k = 0; k < 3; ++k) sets.push_back({{"name", h.set(k + 1)}, {"mean", 0.5 * k}});
  return {{"syntune_experiment", 1},
          {"name", h.name()},
          {"plant",
           {{"type", "expression"},
            {"parameters", {{"delta", 0.3}, {"alpha", -1.0}, {"beta", 1.0}}},
            {"channels",
             {{{"output", h.output()},
               {"input", h.input()},
               {"order", 2},
               {"states", {"x", "x_d1"}},
               {"f", "-delta*x_d1 - alpha*x - beta*x^3"},
               {"b", "1"}}}},
            {"initial_state", {1.0, 0.0}}}},
          {"controller",
           {{"type", "fintsc"},
            {"c1", 4.0},
            {"c2", 8.0},
            {"alpha1", 1.1},
            {"nu_over_rho", 1.2},
            {"mu", {{"type", "it2"}, {"gamma", 0.01}, {"inputs", {{"e", {{"sets", sets}}}}}}}}},
          {"scenario",
           {{"horizon", 1.0},
            {"Ts", 0.001},
            {"reference", {{"sines", {{{"amplitude", 0.5}, {"frequency", 1.0}}}}}}}},
          {"outputs", {{"plot", plot}}}};
}

void expect_nothing_ran(const Hostile& h) {
  for (const fs::path& m : h.markers) EXPECT_FALSE(fs::exists(m)) << m << " was created";
  const auto not_a_marker = [](const fs::directory_entry& entry) {
    EXPECT_NE(entry.path().filename().string().rfind("PWNED", 0), 0u) << entry.path();
  };
  for (const auto& entry : fs::recursive_directory_iterator(h.dir)) not_a_marker(entry);
  for (const auto& entry : fs::directory_iterator(fs::current_path())) not_a_marker(entry);
}

void expect_png(const fs::path& p) {
  ASSERT_TRUE(fs::exists(p)) << p;
  EXPECT_GT(fs::file_size(p), 1000u) << p;
  EXPECT_EQ(read_text(p).substr(1, 3), "PNG") << p;
}

// Every line of a script is one of our commands, or a line of an inline data block
// ("$curveN << EOD", then lines of numbers only, then "EOD"): no user text started a line
// of its own.
void expect_only_our_commands(const std::string& script) {
  std::istringstream lines(script);
  bool in_block = false;
  const auto numbers_only = [](const std::string& line) {
    std::istringstream fields(line);
    std::size_t count = 0;
    for (std::string field; std::getline(fields, field, ',');) {
      double value = 0.0;
      const auto [ptr, ec] = std::from_chars(field.data(), field.data() + field.size(), value);
      if (ec != std::errc() || ptr != field.data() + field.size()) return false;
      ++count;
    }
    return count > 0;
  };
  for (std::string line; std::getline(lines, line);) {
    if (in_block) {
      in_block = line != "EOD";
      EXPECT_TRUE(!in_block || numbers_only(line)) << "unexpected data line: " << line;
      continue;
    }
    if (line.rfind("$curve", 0) == 0) {
      const std::string digits = line.substr(6, line.size() - 6 - 7);
      EXPECT_TRUE(line.size() > 13 && line.substr(line.size() - 7) == " << EOD" &&
                  !digits.empty() && digits.find_first_not_of("0123456789") == std::string::npos)
          << "unexpected block line: " << line;
      in_block = true;
      continue;
    }
    const bool ours = line.rfind("set ", 0) == 0 || line.rfind("unset ", 0) == 0 ||
                      line.rfind("plot ", 0) == 0 || line.rfind("splot ", 0) == 0 ||
                      line == "set output";
    EXPECT_TRUE(ours) << "unexpected script line: " << line;
  }
  EXPECT_FALSE(in_block) << "a data block is not closed";
}

}  // namespace

// ---- the escaping functions themselves

TEST(GnuplotString, SingleQuotedWithQuotesDoubledAndLineBreaksAsSpaces) {
  EXPECT_EQ(gnuplot_string("plain"), "'plain'");
  EXPECT_EQ(gnuplot_string("a'b"), "'a''b'");
  EXPECT_EQ(gnuplot_string("a\nb\r\nc\td"), "'a b  c d'");
  EXPECT_EQ(gnuplot_string("`x` \"y\" \\ @m system(\"z\")"), "'`x` \"y\" \\ @m system(\"z\")'");
  // whatever the input, the literal is one line whose only lone quotes are its delimiters
  Hostile h(fs::temp_directory_path());
  for (const std::string& s : {h.name(), h.output(), h.input(), h.set(1)}) {
    const std::string g = gnuplot_string(s);
    ASSERT_GE(g.size(), 2u);
    EXPECT_EQ(g.front(), '\'');
    EXPECT_EQ(g.back(), '\'');
    const std::string inner = g.substr(1, g.size() - 2);
    for (std::size_t k = 0; k < inner.size(); ++k) {
      EXPECT_GE(static_cast<unsigned char>(inner[k]), 0x20u);
      if (inner[k] == '\'') {
        ASSERT_LT(k + 1, inner.size());
        EXPECT_EQ(inner[++k], '\'');
      }
    }
  }
}

TEST(PlotFileNames, PlainNamesKeptOthersNumbered) {
  EXPECT_EQ(plot_file_names("tracking_", {"theta1", "theta2"}, ".png"),
            (std::vector<std::string>{"tracking_theta1.png", "tracking_theta2.png"}));
  EXPECT_EQ(plot_file_names("tracking_", {"x", "../../etc/passwd"}, ".png"),
            (std::vector<std::string>{"tracking_x.png", "tracking_2.png"}));
  // "1" and an unsafe first name would both give tracking_1.png: all are numbered
  EXPECT_EQ(plot_file_names("tracking_", {"a b", "1"}, ".png"),
            (std::vector<std::string>{"tracking_1.png", "tracking_2.png"}));
  Hostile h(fs::temp_directory_path());
  for (const std::string& name : plot_file_names("p_", {h.name(), h.output(), "", "a/b"}, ".png"))
    EXPECT_EQ(name.find_first_not_of(
                  "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_.+-"),
              std::string::npos)
        << name;
}

TEST(CsvHeader, QuotedPerRfc4180AndReadBack) {
  Hostile h(fs::temp_directory_path());
  const std::vector<std::string> names{"t", h.name(), h.output(), h.input(), "", "a\"b", "x\r"};
  const Trace trace(names);
  EXPECT_EQ(csv_field("plain"), "plain");
  EXPECT_EQ(csv_field("a,b"), "\"a,b\"");
  EXPECT_EQ(csv_field("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(csv_field("a\nb"), "\"a\nb\"");
  const fs::path dir = fresh_dir("header");
  write_file_atomically(dir / "h.csv", trace.csv_header() + "1,2,3,4,5,6,7\n");
  const CsvHeader back = read_csv_header(dir / "h.csv");
  EXPECT_EQ(back.fields, names);
  int newlines = 1;
  for (const std::string& n : names)
    newlines += static_cast<int>(std::count(n.begin(), n.end(), '\n'));
  EXPECT_EQ(back.lines, newlines);
  // what a writer that holds the trace uses instead of reading its file back: the same record
  const CsvHeader in_memory = csv_header_of(trace.columns());
  EXPECT_EQ(in_memory.fields, back.fields);
  EXPECT_EQ(in_memory.lines, back.lines);
  for (const char* name : {"a\r\nb", "\n\n", "\"\n\""}) {
    write_file_atomically(dir / "one.csv", Trace({"t", name}).csv_header() + "0,1\n");
    const CsvHeader read = read_csv_header(dir / "one.csv");
    EXPECT_EQ(csv_header_of({"t", name}).fields, read.fields);
    EXPECT_EQ(csv_header_of({"t", name}).lines, read.lines) << name;
  }
  fs::remove_all(dir);
}

// CSV injection (OWASP): a table cell a spreadsheet would take for a formula is prefixed
// with ', so it is read as text; numbers, signed ones included, stay numbers.
TEST(CsvText, FormulaCellsAreNeutralisedAndNumbersKept) {
  for (const char* formula :
       {"=1+2", "+cmd|' /C calc'!A0", "-2+3", "@SUM(A1)", "\tx", "\rx", "-", "+"}) {
    const std::string cell = csv_text(formula);
    const std::string text = cell.front() == '"' ? cell.substr(1) : cell;
    EXPECT_EQ(text.front(), '\'') << formula << " -> " << cell;
  }
  for (const char* number : {"-1.5", "+2", "-1e-300", "0.25", "-inf"}) {
    EXPECT_EQ(csv_text(number), number);
  }
  EXPECT_EQ(csv_text("=a,b"), "\"'=a,b\"");  // prefixed, then quoted as any field
  EXPECT_EQ(csv_text("plain"), "plain");
  EXPECT_EQ(csv_text(""), "");
}

// Markdown from user text: a link or an image stays text, and a backslash cannot undo it.
TEST(MarkdownEscape, LinksImagesAndTablesStayText) {
  const std::string md =
      markdown_escape("[x](javascript:alert(1)) ![i](http://evil/x.png) \\[y](z) a|b <b>");
  EXPECT_EQ(md.find("[x]"), std::string::npos) << md;
  EXPECT_NE(md.find("\\[x\\](javascript"), std::string::npos) << md;
  EXPECT_NE(md.find("!\\[i\\]"), std::string::npos) << md;
  EXPECT_NE(md.find("\\\\\\[y\\]"), std::string::npos) << md;  // \\ then \[
  EXPECT_NE(md.find("a\\|b"), std::string::npos) << md;
  EXPECT_NE(md.find("\\<b\\>"), std::string::npos) << md;    // raw HTML stays text
  EXPECT_EQ(markdown_escape("a < b & c"), "a \\< b \\& c");  // no HTML entity
}

// ---- through the command line

// What `syntune validate FILE` or `syntune simulate FILE -o DIR/out` prints for a file it
// refuses (exit 2, checked).
std::string refused_input_log(const std::string& command, const fs::path& file,
                              const fs::path& dir) {
  const std::vector<std::string> args =
      command == "validate" ? std::vector<std::string>{SYNTUNE_BINARY, command, file.string()}
                            : std::vector<std::string>{SYNTUNE_BINARY, command, file.string(), "-o",
                                                       (dir / "out").string()};
  EXPECT_EQ(run(args, dir / "log.txt"), 2) << command;
  return read_text(dir / "log.txt");
}

// Control characters from a path or a file's text reach the terminal as \xHH, not as
// escape sequences (an ESC could recolour, retitle or rewrite the user's terminal).
TEST(Terminal, ControlCharactersAreShownNotSent) {
  const fs::path dir = fresh_dir("terminal");
  const fs::path file = dir / "bad\x1b]0;pwned\x07\x1b[31mname.json";
  std::ofstream(file) << "{\"plant\": {\"type\": \"no\x1b[2Jsuch\"}}";
  for (const char* command : {"validate", "simulate"}) {
    const std::string log = refused_input_log(command, file, dir);
    EXPECT_EQ(log.find('\x1b'), std::string::npos) << command << ": " << log;
    EXPECT_EQ(log.find('\x07'), std::string::npos) << command << ": " << log;
    EXPECT_NE(log.find("\\x1b"), std::string::npos) << command << ": " << log;
  }
  fs::remove_all(dir);
}

// A line break inside an error or a problem of validate (in a value, a key or a path the
// message quotes) is shown as \x0a: input cannot add lines that look like the program's own.
TEST(Terminal, ALineBreakFromInputAddsNoLine) {
  const fs::path dir = fresh_dir("terminal_newline");
  const fs::path file = dir / "a\nsyntune: valid.json";
  std::ofstream(file) << "{\"plant\": {\"type\": \"no\\nsyntune: fine\"}}";  // a JSON \n
  for (const char* command : {"validate", "simulate"}) {
    const std::string log = refused_input_log(command, file, dir);
    EXPECT_EQ(log.find("\nsyntune: "), std::string::npos) << command << ": " << log;
    EXPECT_NE(log.find("no\\x0asyntune: fine"), std::string::npos) << command << ": " << log;
    EXPECT_NE(log.find("a\\x0asyntune: valid.json"), std::string::npos) << command << ": " << log;
  }
  fs::remove_all(dir);
}

// A NUL in a key from the file ("c1\u0000") is shown as \x00 and ends nothing: the message
// went on no further than the NUL (what() is a C string), losing "allowed here".
TEST(Terminal, ANulInAKeyIsShownAndTheMessageGoesOn) {
  const fs::path dir = fresh_dir("terminal_nul");
  const fs::path file = dir / "nul.json";
  std::ofstream(file)
      << R"({"plant": {"type": "robot2dof"}, "controller": {"type": "fintsc", "c1\u0000": 12}})";
  for (const char* command : {"validate", "simulate"}) {
    const std::string log = refused_input_log(command, file, dir);
    EXPECT_EQ(log.find('\0'), std::string::npos) << command;
    EXPECT_NE(log.find("controller.c1\\x00"), std::string::npos) << command << ": " << log;
    EXPECT_NE(log.find("(allowed here: "), std::string::npos) << command << ": " << log;
  }
  fs::remove_all(dir);
}

// A command-line error (CLI11's) reads as every other error: "syntune: error: ", exit 2,
// with what the user typed shown, not sent.
TEST(Terminal, ACommandLineErrorIsOneSafeLine) {
  const fs::path dir = fresh_dir("terminal_command_line");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{SYNTUNE_BINARY, "simulate", "x.json", "--no\x1b[2J\nsyntune: ok"},
        std::vector<std::string>{SYNTUNE_BINARY, "simulate", "x.json", "-o", ""},
        std::vector<std::string>{SYNTUNE_BINARY}}) {
    EXPECT_EQ(run(args, dir / "log.txt"), 2) << args.size();
    const std::string log = read_text(dir / "log.txt");
    EXPECT_EQ(log.rfind("syntune: error: ", 0), 0u) << log;
    EXPECT_EQ(log.find('\x1b'), std::string::npos) << log;
    EXPECT_EQ(log.find("\nsyntune: ok"), std::string::npos) << log;
  }
  fs::remove_all(dir);
}

// Bytes that are not well-formed UTF-8 (a lone 0x9b is CSI to an 8-bit terminal, 0xff, a
// surrogate, an overlong form) and the bidirectional marks reach the terminal as \xHH, while
// well-formed text outside the controls (é, µ) is shown as it is.
TEST(Terminal, BytesThatAreNotUtf8AndBidiMarksAreShownNotSent) {
  const fs::path dir = fresh_dir("terminal_utf8");
  struct Case {
    std::string text, shown;
  };
  // the parser quotes what it read up to the first byte it refused, or to the end of the file
  const std::vector<Case> cases = {
      {"{\"a\": \x9b"
       "31mX}",
       "\\x9b"},
      {"{\"a\": \"\xff\xfe\"", "\\xff"},
      {"{\"a\": \"\xed\xa0\x80\"", "\\xed"},           // a surrogate half
      {"{\"a\": \"\xc0\xaf\"", "\\xc0"},               // an overlong '/'
      {"{\"a\": \"x\xe2\x80\x8f", "\\xe2\\x80\\x8f"},  // U+200F, the string unclosed
  };
  for (const Case& c : cases) {
    std::ofstream(dir / "bad.json", std::ios::binary) << c.text;
    EXPECT_EQ(run({SYNTUNE_BINARY, "validate", (dir / "bad.json").string()}, dir / "log.txt"), 2);
    const std::string log = read_text(dir / "log.txt");
    EXPECT_NE(log.find(c.shown), std::string::npos) << log;
    for (const unsigned char b : {0x9b, 0xff, 0xfe, 0xed, 0xc0})
      EXPECT_EQ(log.find(static_cast<char>(b)), std::string::npos) << log;
    EXPECT_EQ(log.find("\xe2\x80\x8f"), std::string::npos) << log;
  }
  // well-formed UTF-8 stays readable
  std::ofstream(dir / "bad.json", std::ios::binary) << "{\"a\": \"t\xc3\xa9\xc2\xb5";
  EXPECT_EQ(run({SYNTUNE_BINARY, "validate", (dir / "bad.json").string()}, dir / "log.txt"), 2);
  EXPECT_NE(read_text(dir / "log.txt").find("t\xc3\xa9\xc2\xb5"), std::string::npos)
      << read_text(dir / "log.txt");
  fs::remove_all(dir);
}

TEST(Injection, SimulatePlotRunsNothingAndStillPlots) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  const fs::path dir = fresh_dir("simulate");
  Hostile h(dir);
  const nlohmann::json doc = hostile_document(h, true);
  const fs::path file = dir / "hostile.json";
  std::ofstream(file) << doc.dump(2);
  const fs::path out = h.out_dir("sim");
  const int rc = run({SYNTUNE_BINARY, "simulate", file.string(), "--plot", "-o", out.string()},
                     dir / "log.txt");
  ASSERT_EQ(rc, 0) << read_text(dir / "log.txt");
  expect_nothing_ran(h);

  const Experiment ex = load_experiment(doc, "hostile.json");
  const PlantShape& shape = ex.plant->shape();
  const std::vector<std::string> pngs = plot_file_names("tracking_", shape.output_names, ".png");
  EXPECT_EQ(pngs, std::vector<std::string>{"tracking_1.png"});
  for (const std::string& png : pngs) expect_png(out / png);
  expect_png(out / "control.png");

  // the script names no folder and no user file, and shows the title as plain text
  const std::string script = read_text(out / "plot.gnuplot");
  expect_only_our_commands(script);
  EXPECT_EQ(script.find(out.string()), std::string::npos);
  EXPECT_EQ(script.find("trace.csv"), std::string::npos);  // the curves are inline
  EXPECT_NE(script.find("title " + gnuplot_string(ex.name + " (" + ex.controller->name + ")") +
                        " noenhanced"),
            std::string::npos)
      << script;
  EXPECT_NE(script.find("set ylabel " + gnuplot_string(shape.output_names[0])), std::string::npos);
  EXPECT_NE(script.find("title " + gnuplot_string(shape.input_names[0])), std::string::npos);
  const std::string log = read_text(dir / "log.txt");
  EXPECT_NE(log.find("plot " + (out / "tracking_1.png").string()), std::string::npos) << log;
  fs::remove_all(dir);
}

TEST(Injection, FuzzySurfacePlotRunsNothingAndStillPlots) {
  if (!on_path("gnuplot")) GTEST_SKIP() << "gnuplot is not installed (apt-get install gnuplot-nox)";
  const fs::path dir = fresh_dir("fuzzy");
  Hostile h(dir);
  const nlohmann::json doc = hostile_document(h, true);
  const fs::path file = dir / "hostile.json";
  std::ofstream(file) << doc.dump(2);
  const fs::path out = h.out_dir("fuzzy");
  const int rc = run({SYNTUNE_BINARY, "fuzzy", "surface", file.string(), "--grid", "11", "--plot",
                      "-o", out.string()},
                     dir / "log.txt");
  ASSERT_EQ(rc, 0) << read_text(dir / "log.txt");
  expect_nothing_ran(h);
  for (const char* png :
       {"surface_it2.png", "surface_type1.png", "membership_e.png", "membership_de.png"}) {
    expect_png(out / png);
  }
  const std::string script = read_text(out / "fuzzy.gnuplot");
  expect_only_our_commands(script);
  EXPECT_EQ(script.find(out.string()), std::string::npos);
  for (int k = 1; k <= 3; ++k) {
    const std::string set_name = doc["controller"]["mu"]["inputs"]["e"]["sets"][k - 1]["name"];
    EXPECT_NE(script.find("title " + gnuplot_string(set_name + " FOU") + " noenhanced"),
              std::string::npos)
        << set_name;
  }
  fs::remove_all(dir);
}

TEST(TraceCsv, HostileNamesReadBackByPythonCsv) {
  if (!on_path("python3")) GTEST_SKIP() << "python3 is not installed: no reference CSV parser";
  const fs::path dir = fresh_dir("csv");
  Hostile h(dir);
  const nlohmann::json doc = hostile_document(h, false);
  const fs::path file = dir / "hostile.json";
  std::ofstream(file) << doc.dump(2);
  const fs::path out = h.out_dir("csv");
  ASSERT_EQ(run({SYNTUNE_BINARY, "simulate", file.string(), "-o", out.string()}, dir / "log.txt"),
            0)
      << read_text(dir / "log.txt");
  expect_nothing_ran(h);

  // python's csv module, strict: the header and every row as JSON
  std::ofstream(dir / "check_csv.py")
      << "import csv, json, sys\n"
         "with open(sys.argv[1], newline='') as f:\n"
         "    rows = list(csv.reader(f, strict=True))\n"
         "widths = sorted(set(len(r) for r in rows[1:]))\n"
         "first = [float(v) for v in rows[1]]\n"
         "with open(sys.argv[2], 'w') as f:\n"
         "    json.dump({'header': rows[0], 'rows': len(rows) - 1, 'widths': widths,\n"
         "               'first': first}, f)\n";
  ASSERT_EQ(run({"python3", (dir / "check_csv.py").string(), (out / "trace.csv").string(),
                 (dir / "csv.json").string()},
                dir / "py.txt"),
            0)
      << read_text(dir / "py.txt");
  const nlohmann::json parsed = nlohmann::json::parse(read_text(dir / "csv.json"));

  const Experiment ex = load_experiment(doc, "hostile.json");
  const SimulationResult r = syntune::testing::run(ex);
  EXPECT_EQ(parsed["header"].get<std::vector<std::string>>(), r.trace.columns());
  EXPECT_EQ(parsed["rows"].get<std::size_t>(), r.trace.row_count());
  EXPECT_EQ(parsed["widths"].get<std::vector<std::size_t>>(),
            std::vector<std::size_t>{r.trace.column_count()});
  EXPECT_EQ(parsed["first"].size(), r.trace.column_count());
  // the names really are hostile: a comma, a quote and a line break in the header
  const std::string& y = ex.plant->shape().output_names[0];
  EXPECT_NE(y.find(','), std::string::npos);
  EXPECT_NE(y.find('"'), std::string::npos);
  EXPECT_NE(y.find('\n'), std::string::npos);
  fs::remove_all(dir);
}
