// syntune reproduce: every reproduction file of experiments/paper/ loads and runs in smoke
// mode (the CI check), report.html parses with every image embedded and the expected table
// rows, the report writer on a synthetic report (hostile text, a missing plot, bad ids), the
// loader's errors, and the errata's finding that Fig. 5's µ = 10 diverges at once.
#include <sys/wait.h>
#include <unistd.h>
#include <algorithm>

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "syntune/core/errors.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/io/result_set.hpp"
#include "syntune/studies/reproduction.hpp"
#include "syntune/studies/reproduction_report.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using nlohmann::json;
using namespace syntune;
using namespace syntune::studies;

namespace {

const fs::path kSource = SYNTUNE_SOURCE_DIR;
const fs::path kPaper = kSource / "experiments" / "paper";

using syntune::testing::read_text;

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("test_reproduce", name);
}

using syntune::testing::Outcome;
using syntune::testing::run_command;

std::vector<ReproductionSpec> all_specs() {
  std::vector<ReproductionSpec> specs;
  for (const fs::path& f : reproduction_files(kPaper)) specs.push_back(load_reproduction_file(f));
  return specs;
}

std::size_t channel_count(const ReproductionSpec& s) {
  return s.name.rfind("arm_", 0) == 0 ? 2 : 1;  // the arm has two joints, the actuator one
}

const ReproductionTable* table(const ReproductionReport& r, const std::string& id) {
  for (const auto& s : r.sections) {
    for (const auto& t : s.tables) {
      if (t.id == id) return &t;
    }
  }
  return nullptr;
}

json minimal(const std::string& label = "a") {
  return {{"syntune_reproduce", 1},
          {"paper", "Table 0"},
          {"rows", json::array({{{"label", label}, {"experiment", "../robot2dof/ntsmc.json"}}})}};
}

// Fig. 5's file with FINTSC rows at the given manual µ ("mu <label>") and no plots.
json manual_mu_rows(const std::vector<std::pair<std::string, double>>& rows) {
  json doc = json::parse(read_text(kPaper / "arm_fig5.json"));
  doc["rows"] = json::array();
  for (const auto& [label, mu] : rows)
    doc["rows"].push_back({{"label", "mu " + label},
                           {"experiment", "../robot2dof/fintsc.json"},
                           {"patch", {{"controller", {{"mu", {{"value", mu}}}}}}}});
  doc["plots"] = json::array();
  return doc;
}

// One reproduction file in smoke mode without plots, into dir/out.
ReproductionResult run_smoke(const json& doc, const std::string& name, const fs::path& dir) {
  ReproductionOptions options;
  options.out_dir = dir / "out";
  options.smoke = true;
  options.plots = false;
  return run_reproduction({load_reproduction(doc, name, kPaper)}, options);
}

}  // namespace

TEST(Reproduce, EveryPaperResultHasAFileAndEveryGainsFileItsTuningFile) {
  const std::vector<ReproductionSpec> specs = all_specs();
  std::vector<std::string> names;
  for (const auto& s : specs) names.push_back(s.name);
  for (const char* n : {"arm_table3", "arm_fig5", "arm_table4", "arm_table5", "hyd_table7",
                        "hyd_fig12", "hyd_table8", "hyd_table9"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), n), names.end()) << n;
  }
  for (const auto& s : specs) {
    EXPECT_FALSE(s.choices.empty()) << s.name << ": the unstated settings are written down";
    EXPECT_FALSE(s.checks.empty()) << s.name;
    for (const auto& r : s.rows) {
      ASSERT_TRUE(r.gains.has_value()) << s.name << " " << r.label;
      EXPECT_TRUE(fs::is_regular_file(*r.gains)) << *r.gains;
      EXPECT_TRUE(fs::is_regular_file(tuning_file_for(*r.gains))) << tuning_file_for(*r.gains);
    }
  }
  EXPECT_EQ(tuning_file_for("gains/arm_afintsc.gains.json"),
            fs::path("gains/tune_arm_afintsc.json"));
}

TEST(Reproduce, SmokeModeRunsEveryFileAndTheReportParses) {
  const fs::path dir = fresh_dir("smoke");
  const std::vector<ReproductionSpec> specs = all_specs();
  ReproductionOptions options;
  options.out_dir = dir / "out";
  options.smoke = true;
  const ReproductionResult r = run_reproduction(specs, options);
  ASSERT_FALSE(r.interrupted);
  ASSERT_EQ(r.report.sections.size(), specs.size());
  std::size_t plots = 0;
  for (const ReproductionSpec& s : specs) {
    const std::size_t n = channel_count(s);
    const ReproductionTable* metrics = table(r.report, s.name + "_metrics");
    const ReproductionTable* runs = table(r.report, s.name + "_runs");
    ASSERT_NE(metrics, nullptr) << s.name;
    ASSERT_NE(runs, nullptr) << s.name;
    EXPECT_EQ(metrics->rows.size(), s.rows.size() * s.metrics.size() * n) << s.name;
    EXPECT_EQ(runs->rows.size(), 2 * s.rows.size()) << s.name;  // paper and tuned gains
    for (const auto& row : runs->rows) {
      EXPECT_NE(row[2], "input error") << s.name << " " << row[0] << ": " << row[4];
    }
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / (s.name + "_metrics.csv")));
    EXPECT_TRUE(fs::is_regular_file(dir / "out" / (s.name + "_runs.csv")));
    for (const auto& section : r.report.sections) {
      if (section.id == s.name) plots += section.plots.size();
    }
  }
  EXPECT_EQ(r.report.claims.size(), claim_texts().size());
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "claims.csv"));
  const std::string md = read_text(dir / "out" / "report.md");
  EXPECT_EQ(md.find("## "), md.find("## The paper's claims: what holds")) << "the summary first";
  // every printed number of the paper is counted once, in the claims that rest on it
  int printed = 0, counted = 0;
  for (const ReproductionSpec& s : specs)
    for (const auto& row : s.rows)
      for (const auto& [metric, channels] : row.paper.items()) printed += channels.size();
  for (const auto& section : r.report.sections) {
    counted += section.paper_numbers;
    EXPECT_LE(section.reproduced_numbers, section.paper_numbers) << section.id;
  }
  EXPECT_EQ(counted, printed);
  if (!syntune::testing::have_python())
    GTEST_SKIP() << "python3 is missing: report.html not parsed";
  syntune::testing::HtmlFacts f = syntune::testing::check_html(dir / "out" / "report.html", dir);
  EXPECT_TRUE(f.ok) << f.output;
  EXPECT_EQ(f.images, static_cast<int>(plots)) << f.output;  // every plot embedded
  EXPECT_GT(plots, 0u);
  for (const ReproductionSpec& s : specs) {
    EXPECT_EQ(f.rows[s.name + "_metrics"],
              static_cast<int>(s.rows.size() * s.metrics.size() * channel_count(s)))
        << s.name;
    EXPECT_EQ(f.rows[s.name + "_runs"], static_cast<int>(2 * s.rows.size())) << s.name;
  }
  EXPECT_EQ(f.rows["claims"], static_cast<int>(claim_texts().size()));
  fs::remove_all(dir);
}

TEST(Reproduce, Fig5MistunedMuDivergesAtOnceWithThePapersGains) {
  // errata notes: the arm law diverges for µ >= 0.01; the paper's Fig. 5 (µ = 10) shows a
  // slow convergence instead. Even the 1 s smoke horizon shows it.
  const fs::path dir = fresh_dir("fig5");
  ReproductionOptions options;
  options.out_dir = dir / "out";
  options.smoke = true;
  options.plots = false;
  const ReproductionResult r =
      run_reproduction({load_reproduction_file(kPaper / "arm_fig5.json")}, options);
  const ReproductionTable* runs = table(r.report, "arm_fig5_runs");
  ASSERT_NE(runs, nullptr);
  bool found = false;
  for (const auto& row : runs->rows) {
    if (row[0] == "FINTSC µ = 10" && row[1] == "paper") {
      found = true;
      EXPECT_EQ(row[2], "diverged");
      EXPECT_LT(std::stod(row[3]), 0.1);
      EXPECT_FALSE(row[4].empty());
    }
    if (row[0] == "FINTSC µ = 0.002") {
      EXPECT_EQ(row[2], "completed") << row[1];
    }
  }
  EXPECT_TRUE(found);
  // "µ matters" cannot hold on that divergence: in the 1 s smoke run the convergent µ's
  // NMSE is still above 100 % (its transient), so both runs failed and the check is
  // inconclusive; the claim says so instead of counting it as a held check
  bool checked = false;
  for (const ReproductionClaim& c : r.report.claims) {
    if (c.id != "mu_matters") continue;
    for (const std::string& e : c.evidence) {
      checked = true;
      EXPECT_EQ(e.find(": holds"), std::string::npos) << e;
      EXPECT_NE(e.find("inconclusive: every run it compares failed"), std::string::npos) << e;
      EXPECT_NE(e.find("FINTSC µ = 10 diverged at t = "), std::string::npos) << e;
    }
    EXPECT_EQ(c.verdict, ClaimVerdict::cannot_be_checked) << c.summary;
    EXPECT_NE(c.summary.find("not decided"), std::string::npos) << c.summary;
  }
  EXPECT_TRUE(checked);
  fs::remove_all(dir);
}

// A check fed two failed runs is inconclusive, whatever its numbers: two mistuned manual
// µ that both diverge within milliseconds (errata notes: µ ≥ 0.01), compared on RMSE. With
// a strict "<" the one that diverged later would "hold"; here neither run stands for the
// law. The runs table names each run's plant events (none on the arm).
TEST(Reproduce, ACheckOfTwoFailedRunsIsInconclusive) {
  json doc = manual_mu_rows({{"10", 10.0}, {"20", 20.0}});
  doc["checks"] = {{{"claim", "mu_matters"},
                    {"kind", "lower"},
                    {"metric", "rmse_e"},
                    {"row", "mu 10"},
                    {"than", "mu 20"}}};
  const fs::path dir = fresh_dir("failed_runs");
  const ReproductionResult r = run_smoke(doc, "two_failed.json", dir);
  bool checked = false;
  for (const ReproductionClaim& c : r.report.claims) {
    for (const std::string& e : c.evidence) {
      checked = true;
      EXPECT_NE(e.find("inconclusive: every run it compares failed (mu 10 diverged at t = "),
                std::string::npos)
          << e;
      EXPECT_EQ(e.find("holds"), std::string::npos) << e;
    }
    if (!c.evidence.empty()) {
      EXPECT_EQ(c.verdict, ClaimVerdict::cannot_be_checked) << c.summary;
    }
  }
  EXPECT_TRUE(checked);
  const ReproductionTable* runs = table(r.report, "two_failed_runs");
  ASSERT_NE(runs, nullptr);
  ASSERT_EQ(runs->header.at(4), "plant events [samples]");
  for (const auto& row : runs->rows) EXPECT_EQ(row.at(4), "none") << row.at(0);
  fs::remove_all(dir);
}

// Both verdict columns follow one rule, and a sensitivity check decides neither: a
// "completes" check on the convergent µ holds and decides the claim ("holds"); the same
// check with "sweep" on a µ that diverges within milliseconds (errata notes: µ >= 0.01)
// fails, is counted apart under its choice, and leaves the verdict "holds". A check of each
// run alone is not "inconclusive" on a failed run: the failure is what it asks about.
TEST(Reproduce, ASweepCheckIsReportedApartAndDecidesNoVerdict) {
  json doc = manual_mu_rows({{"0.002", 0.002}, {"10", 10.0}});
  doc["checks"] = {
      {{"claim", "non_singular"}, {"kind", "completes"}, {"rows", {"mu 0.002"}}},
      {{"claim", "non_singular"}, {"kind", "completes"}, {"rows", {"mu 10"}}, {"sweep", "µ"}}};
  const fs::path dir = fresh_dir("sweep");
  const ReproductionResult r = run_smoke(doc, "sweep.json", dir);
  bool found = false;
  for (const ReproductionClaim& c : r.report.claims) {
    if (c.id != "non_singular") {
      EXPECT_EQ(c.verdict, ClaimVerdict::cannot_be_checked) << c.id;  // no checks of its own
      continue;
    }
    found = true;
    EXPECT_EQ(c.verdict, ClaimVerdict::holds) << c.summary;
    EXPECT_EQ(c.tuned_verdict, ClaimVerdict::cannot_be_checked) << c.summary;  // no gains
    ASSERT_EQ(c.evidence.size(), 2u);
    EXPECT_NE(c.evidence[1].find("sweep over µ: "), std::string::npos) << c.evidence[1];
    EXPECT_NE(c.evidence[1].find("mu 10 diverged at t = "), std::string::npos) << c.evidence[1];
    EXPECT_NE(c.evidence[1].find(": does not hold"), std::string::npos) << c.evidence[1];
    EXPECT_NE(c.summary.find("paper's gains: 1 of 1 held"), std::string::npos) << c.summary;
    EXPECT_NE(c.summary.find("The sweep over µ (not deciding): paper's gains: 0 of 1 held"),
              std::string::npos)
        << c.summary;
  }
  EXPECT_TRUE(found);
  // the report opens on the claims' summary, with both columns
  const std::string md = read_text(dir / "out" / "report.md");
  const std::size_t summary = md.find("## The paper's claims: what holds");
  ASSERT_NE(summary, std::string::npos);
  EXPECT_EQ(md.find("## "), summary);
  EXPECT_NE(md.find("| with the paper's gains | with syntune's tuned gains |"), std::string::npos);
  EXPECT_LT(summary, md.find("## The paper's claims: the evidence"));
  fs::remove_all(dir);
}

TEST(Reproduce, LoaderErrorsNameTheFileAndTheKey) {
  const auto message = [](const json& doc) {
    try {
      load_reproduction(doc, "r.json", kPaper);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NO_THROW(load_reproduction(minimal(), "r.json", kPaper));
  json d = minimal();
  d["colour"] = 1;
  EXPECT_NE(message(d).find("r.json: unknown key 'colour'"), std::string::npos) << message(d);
  d = minimal();
  d["syntune_reproduce"] = 2;
  EXPECT_NE(message(d).find("syntune_reproduce"), std::string::npos);
  d = minimal();
  d["rows"].push_back(d["rows"][0]);
  EXPECT_NE(message(d).find("used twice"), std::string::npos) << message(d);
  d = minimal();
  d["metrics"] = {"rmse_x"};
  EXPECT_NE(message(d).find("metrics[0] = 'rmse_x' is not a metric"), std::string::npos);
  d = minimal();
  d["checks"] = {{{"claim", "smoother"}, {"kind", "lower"}, {"row", "a"}, {"than", "b"}}};
  EXPECT_NE(message(d).find("checks[0].than"), std::string::npos) << message(d);
  d = minimal();
  d["checks"] = {{{"claim", "fastest"}, {"kind", "converges"}, {"rows", {"a"}}}};
  EXPECT_NE(message(d).find("checks[0].claim"), std::string::npos);
  d = minimal();
  d["rows"][0]["gains"] = "gains/none.gains.json";
  EXPECT_NE(message(d).find("no such file"), std::string::npos);
  d = minimal();
  d["rows"][0]["experiment"] = "missing.json";
  EXPECT_NE(message(d).find("rows[0].experiment"), std::string::npos);
  d = minimal();
  d["plots"] = {{{"kind", "control"}, {"window", {2, 1}}}};
  EXPECT_NE(message(d).find("plots[0].window"), std::string::npos);
  d = minimal();
  d["rows"][0]["patch"] = {
      {"scenario", {{"horizon", 1e12}}}};  // refused at load, not in the report
  EXPECT_NE(message(d).find("r.json: rows[0].patch: ntsmc.json with its patches: scenario.horizon"),
            std::string::npos)
      << message(d);
  d = minimal();
  d["name"] = "../x";
  EXPECT_NE(message(d).find("name"), std::string::npos);
}

TEST(ReproductionReport, SyntheticReportEscapesTextAndEmbedsOrFlagsPlots) {
  const fs::path dir = fresh_dir("synthetic");
  // a 1x1 PNG
  const unsigned char png[] = {
      0x89, 0x50, 0x4e, 0x47, 0x0d, 0x0a, 0x1a, 0x0a, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x48,
      0x44, 0x52, 0x00, 0x00, 0x00, 0x01, 0x00, 0x00, 0x00, 0x01, 0x08, 0x06, 0x00, 0x00,
      0x00, 0x1f, 0x15, 0xc4, 0x89, 0x00, 0x00, 0x00, 0x0d, 0x49, 0x44, 0x41, 0x54, 0x78,
      0x9c, 0x63, 0xf8, 0xcf, 0xc0, 0xf0, 0x1f, 0x00, 0x05, 0x00, 0x01, 0xff, 0x89, 0x99,
      0x3d, 0x1d, 0x00, 0x00, 0x00, 0x00, 0x49, 0x45, 0x4e, 0x44, 0xae, 0x42, 0x60, 0x82};
  std::ofstream(dir / "p.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(png), sizeof png);
  ReproductionReport r;
  r.title = "synthetic <b>&'\"";
  r.smoke = true;
  r.smoke_note = "1 s";
  ReproductionSection s;
  s.id = "t1";
  s.title = "Table 1 <script>alert(1)</script>";
  s.paper_ref = "Table 1";
  s.choices = {"a | pipe", "a\nbreak"};
  s.findings = {"x diverges at t = 1 s: |u| > 1e6"};
  s.tables = {{"t1_metrics", "metrics", {"row", "value"}, {{"<i>a</i>", "1"}, {"b,\"c\"", "2"}}}};
  s.plots = {{"a plot", "p.png"}, {"not rendered", "missing.png"}};
  r.sections = {s};
  r.claims = {{"smoother", "claim <x>", ClaimVerdict::holds, "why", {"e1", "e2"}, {"Table 1"}},
              {"robust", "claim 2", ClaimVerdict::cannot_be_checked, "", {}, {}}};
  write_reproduction_report(r, dir);
  const std::string html = read_text(dir / "report.html");
  EXPECT_EQ(html.find("<script>"), std::string::npos);
  EXPECT_NE(html.find("&lt;script&gt;"), std::string::npos);
  EXPECT_NE(html.find("not rendered: missing"), std::string::npos);
  EXPECT_EQ(html.find("missing.png"), std::string::npos);  // never referenced
  const std::string csv = read_text(dir / "t1_metrics.csv");
  EXPECT_EQ(csv, "row,value\n<i>a</i>,1\n\"b,\"\"c\"\"\",2\n");
  EXPECT_NE(read_text(dir / "claims.csv").find("cannot be checked"), std::string::npos);
  EXPECT_NE(read_text(dir / "report.md").find("a \\| pipe"), std::string::npos);
  if (syntune::testing::have_python()) {
    syntune::testing::HtmlFacts f = syntune::testing::check_html(dir / "report.html", dir);
    EXPECT_TRUE(f.ok) << f.output;
    EXPECT_EQ(f.images, 1);
    EXPECT_EQ(f.rows["t1_metrics"], 2);
    EXPECT_EQ(f.rows["claims"], 2);
  }
  ReproductionReport bad = r;
  bad.sections[0].tables[0].id = "../x";
  EXPECT_THROW(write_reproduction_report(bad, dir), std::invalid_argument);
  bad = r;
  bad.sections[0].tables[0].rows.push_back({"one cell"});
  EXPECT_THROW(write_reproduction_report(bad, dir), std::invalid_argument);
  bad = r;
  bad.sections[0].tables.push_back(bad.sections[0].tables[0]);
  EXPECT_THROW(write_reproduction_report(bad, dir), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(Reproduce, CommandLineSmoke) {
  const fs::path dir = fresh_dir("cli");
  const std::string bin = SYNTUNE_BINARY;
  const Outcome r = run_command(
      "'" + bin + "' reproduce hyd_table7 --smoke --no-plot -o '" + (dir / "out").string() + "'",
      dir / "log");
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("wall time"), std::string::npos) << r.output;
  EXPECT_TRUE(fs::is_regular_file(dir / "out" / "report.html"));
  EXPECT_TRUE(syntune::result_set_is_intact(dir / "out", "manifest.json"));
  const std::vector<std::string> files =
      syntune::manifest_files(syntune::read_json_file(dir / "out" / "manifest.json"));
  EXPECT_NE(std::find(files.begin(), files.end(), "claims.csv"), files.end());
  const Outcome bad = run_command(
      "'" + bin + "' reproduce no_such_table -o '" + (dir / "o2").string() + "'", dir / "log2");
  EXPECT_EQ(bad.status, 2) << bad.output;
  EXPECT_NE(bad.output.find("hyd_table7"), std::string::npos) << bad.output;  // lists the known
  fs::remove_all(dir);
}
