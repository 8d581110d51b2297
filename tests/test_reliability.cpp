// `syntune simulate` never loses or mixes results, and says what a long run costs:
//   - the output folder is checked before the simulation (a run that cannot write
//     fails at once), and locked for the run (a second run on it fails);
//   - metrics.json comes last and records trace.csv's size and FNV-1a 64 hash;
//   - a failed write leaves no temporary file; Ctrl-C stops a run, writes nothing, exit 4;
//   - `fuzzy eval` / `fuzzy surface` never print or write a non-finite value, show the
//     type-1 firing they use, and accept the same µ keys as the experiment loader.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <pty.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "syntune/core/fuzzy/fuzzy_system.hpp"
#include "syntune/experiment/fuzzy_loader.hpp"
#include "syntune/io/atomic_file.hpp"
#include "syntune/io/folder_lock.hpp"
#include "syntune/io/gnuplot.hpp"
#include "syntune/io/input_files.hpp"
#include "syntune/io/json_reader.hpp"
#include "syntune/io/result_set.hpp"
#include "test_support.hpp"

namespace fs = std::filesystem;
using namespace syntune;
using syntune::testing::default_document;
using Clock = std::chrono::steady_clock;

namespace {

using syntune::testing::read_text;

fs::path fresh_dir(const std::string& name) {
  return syntune::testing::fresh_dir("rel", name);
}

using syntune::testing::Outcome;
using syntune::testing::run_cli;

// An experiment that would run for hours: 1e6 s at Ts = 1 ms, no trace.
fs::path write_long_experiment(const fs::path& dir) {
  nlohmann::json doc = default_document();
  doc["scenario"]["horizon"] = 1e6;
  doc["outputs"] = {{"trace", false}};
  const fs::path file = dir / "long.json";
  std::ofstream(file) << doc.dump(2);
  return file;
}

std::vector<std::string> temporary_files(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& entry : fs::recursive_directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name.find(".tmp") != std::string::npos) out.push_back(name);
  }
  return out;
}

// The reference FNV-1a 64, written here independently of report.cpp.
std::string fnv1a64_reference(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ULL;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  std::ostringstream os;
  os << std::hex << std::setw(16) << std::setfill('0') << h;
  return os.str();
}

// Waits up to `seconds` for `pid`; kills it (and fails) if it is still running.
// Starts `syntune args...` with stdout and stderr to `log`; returns its pid.
pid_t spawn_syntune(std::vector<std::string> args, const fs::path& log) {
  args.insert(args.begin(), SYNTUNE_BINARY);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_CREAT | O_WRONLY | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
    }
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::execv(SYNTUNE_BINARY, argv.data());
    ::_exit(127);
  }
  return pid;
}

int wait_for(pid_t pid, double seconds) {
  const auto deadline = Clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (Clock::now() < deadline) {
    const pid_t r = ::waitpid(pid, &status, WNOHANG);
    if (r == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  ADD_FAILURE() << "the process did not end within " << seconds << " s";
  return -1;
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

/// One run of each command that writes a folder (its -o to be appended).
std::vector<std::string> commands_that_write_a_folder() {
  const std::string src = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/";
  return {"simulate --default -q",
          "tune --default --no-plot",
          "tune " + src + "robot2dof/pareto_fintsc.json",
          "compare " + src + "compare/arm_mu_variants.json",
          "reproduce --smoke",
          "fuzzy surface " + src + "robot2dof/afintsc.json"};
}

}  // namespace

// ---- (a) the folder is checked before the simulation

TEST(OutputFolder, UnwritableFailsBeforeSimulating) {
  const fs::path dir = fresh_dir("unwritable");
  const fs::path file = write_long_experiment(dir);
  std::ofstream(dir / "plain_file") << "not a folder";
  const auto t0 = Clock::now();
  const Outcome r =
      run_cli("simulate " + file.string() + " -o " + (dir / "plain_file" / "out").string());
  const double elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
  EXPECT_EQ(r.status, 1) << r.output;
  // the whole run would take hours: failing within seconds proves it never started
  EXPECT_LT(elapsed, 20.0);
  EXPECT_NE(r.output.find("cannot create the folder"), std::string::npos) << r.output;
  // and the cost was announced, with the keys to change it
  EXPECT_NE(r.output.find("a long run"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("scenario.horizon"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

// Every command that writes a folder says which folder it cannot create and why, the same
// way, before any simulation (a filesystem exception's own text names neither the command's
// option nor the reason in the user's terms).
TEST(OutputFolder, EveryCommandNamesTheFolderItCannotCreate) {
  const fs::path dir = fresh_dir("under_a_file");
  std::ofstream(dir / "plain_file") << "not a folder";
  const std::string out = (dir / "plain_file" / "out").string();
  const std::vector<std::string> commands = commands_that_write_a_folder();
  for (const std::string& command : commands) {
    const Outcome r = run_cli(command + " -o " + out);
    EXPECT_EQ(r.status, 1) << command << "\n" << r.output;
    EXPECT_NE(r.output.find(out + ": cannot create the folder: Not a directory"), std::string::npos)
        << command << "\n"
        << r.output;
    EXPECT_EQ(r.output.find("filesystem error"), std::string::npos) << command << "\n" << r.output;
  }
  EXPECT_TRUE(fs::is_regular_file(dir / "plain_file"));
  fs::remove_all(dir);
}

// A file, or a symbolic link to nothing, where the folder should go is bad input (exit 2),
// named with its -o, for every command that writes a folder; nothing is made through the link.
TEST(OutputFolder, AFileOrADanglingLinkAsTheFolderIsBadInput) {
  const fs::path dir = fresh_dir("file_or_link");
  std::ofstream(dir / "plain_file") << "not a folder";
  fs::create_symlink(dir / "nowhere", dir / "dangling");
  fs::create_symlink(dir / "dangling", dir / "chain");  // chain -> dangling -> nowhere
  fs::create_symlink(dir / "loop_b", dir / "loop_a");
  fs::create_symlink(dir / "loop_a", dir / "loop_b");
  const std::string missing =
      "a symbolic link to a missing path (" + (dir / "nowhere").string() + ")";
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"plain_file", "exists and is not a folder"},
      {"dangling", missing},
      {"chain", missing},
      {"dangling/sub", (dir / "dangling").string() + " is " + missing},
      {"loop_a", "a loop of symbolic links"},
  };
  const std::vector<std::string> commands = commands_that_write_a_folder();
  for (const std::string& command : commands) {
    for (const auto& [name, needle] : cases) {
      const std::string out = (dir / name).string();
      const Outcome r = run_cli(command + " -o " + out);
      EXPECT_EQ(r.status, 2) << command << " -o " << name << "\n" << r.output;
      EXPECT_NE(r.output.find("-o " + out + ": " + needle), std::string::npos)
          << command << " -o " << name << "\n"
          << r.output;
      // refused before anything starts: no banner, no progress, the error alone
      EXPECT_EQ(std::count(r.output.begin(), r.output.end(), '\n'), 1)
          << command << " -o " << name << "\n"
          << r.output;
    }
    EXPECT_FALSE(fs::exists(dir / "nowhere")) << command;
    EXPECT_EQ(syntune::testing::read_text(dir / "plain_file"), "not a folder") << command;
  }
  fs::remove_all(dir);
}

// An option given an empty value is refused, not taken as absent: `--resume ""` started a
// fresh job into ./out, `--seed ""` kept the file's seed, `--gains ""` ran without gains.
TEST(OutputFolder, AnEmptyOptionValueIsBadInputAndStartsNothing) {
  const fs::path dir = fresh_dir("empty_value");
  const std::string out = " -o " + (dir / "out").string();
  for (const std::string& args :
       {std::string("tune --default --no-plot --resume ''"),
        std::string("tune --default --seed ''"), std::string("tune --default --budget ''"),
        std::string("tune --default --threads ''"), std::string("simulate --default -q --gains ''"),
        std::string("reproduce --smoke --dir ''")}) {
    const Outcome r = run_cli(args + out);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    const std::string option =
        args.substr(args.rfind(" --") + 1, args.rfind(" ''") - args.rfind(" --") - 1);
    EXPECT_NE(r.output.find("syntune: error: " + option + ": an empty value"), std::string::npos)
        << args << "\n"
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << args;
  }
  // "--opt=" likewise (CLI11 took the next argument as the value: "--out= --no-plot" wrote
  // into a folder named --no-plot, and drew the plots)
  const fs::path here = fs::current_path();
  fs::current_path(dir);
  for (const std::string& args : {std::string("tune --default --out= --no-plot"),
                                  std::string("simulate --default --gains= -q")}) {
    const Outcome r = run_cli(args);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find("syntune: error: --"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find(": an empty value"), std::string::npos) << r.output;
    EXPECT_TRUE(fs::is_empty(dir)) << args;  // no folder --no-plot, no out
  }
  fs::current_path(here);
  fs::remove_all(dir);
}

// reproduce --dir names what is wrong with the folder (it said "no such reproduction
// (known:, or all)" for a folder that does not exist), before any output folder is made.
TEST(OutputFolder, ReproduceNamesAMissingReproductionFolder) {
  const fs::path dir = fresh_dir("reproduce_dir");
  std::ofstream(dir / "plain_file") << "x";
  const std::string out = " -o " + (dir / "out").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"reproduce arm_table3 --dir " + (dir / "nosuch").string(), "nosuch: no such folder"},
      {"reproduce arm_table3 --dir " + (dir / "plain_file").string(), "plain_file: not a folder"},
      {"reproduce arm_table3 --dir " + dir.string(), "no such reproduction in " + dir.string()}};
  for (const auto& [args, needle] : cases) {
    const Outcome r = run_cli(args + out);
    EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(needle), std::string::npos) << args << "\n" << r.output;
    EXPECT_FALSE(fs::exists(dir / "out")) << args;
  }
  fs::remove_all(dir);
}

TEST(OutputFolder, ShortRunsAnnounceNoCost) {
  const fs::path dir = fresh_dir("short");
  const Outcome r = run_cli("simulate --default -q --no-trace -o " + dir.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_EQ(r.output.find("a long run"), std::string::npos) << r.output;
  fs::remove_all(dir);
}

TEST(OutputFolder, PrepareCreatesAndProbesWithoutLeavingFiles) {
  const fs::path dir = fresh_dir("prepare");
  prepare_output_folder(dir / "a" / "b");
  EXPECT_TRUE(fs::is_directory(dir / "a" / "b"));
  EXPECT_TRUE(fs::is_empty(dir / "a" / "b"));
  std::ofstream(dir / "f") << "x";
  EXPECT_THROW(prepare_output_folder(dir / "f" / "sub"), std::runtime_error);
  EXPECT_THROW(prepare_output_folder(dir / "f"), std::runtime_error);
  fs::remove_all(dir);
}

// ---- (b) one run per folder

TEST(OutputFolder, LockedFolderRefusesASecondRun) {
  const fs::path dir = fresh_dir("locked");
  {
    // this process holds the lock, as a running `simulate` or `tune` would
    const int fd = ::open((dir / ".syntune.lock").c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0644);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(::flock(fd, LOCK_EX | LOCK_NB), 0);
    const Outcome r = run_cli("simulate --default -q -o " + dir.string());
    EXPECT_EQ(r.status, 1) << r.output;
    EXPECT_NE(r.output.find("another syntune run is writing this folder"), std::string::npos)
        << r.output;
    EXPECT_FALSE(fs::exists(dir / "metrics.json"));
    EXPECT_FALSE(fs::exists(dir / "trace.csv"));
    ::close(fd);
  }
  // released: the same folder can be written again
  const Outcome r = run_cli("simulate --default -q -o " + dir.string());
  EXPECT_EQ(r.status, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir / "metrics.json"));
  fs::remove_all(dir);
}

TEST(OutputFolder, FolderLockIsExclusive) {
  const fs::path dir = fresh_dir("lock_api");
  {
    const FolderLock first(dir);
    EXPECT_THROW(FolderLock second(dir), std::runtime_error);
  }
  EXPECT_NO_THROW(FolderLock again(dir));
  fs::remove_all(dir);
}

// ---- (c) metrics.json last, with the trace's size and hash

// A killed run's half-done atomic writes do not stay for ever: the next run that locks
// the folder removes them, and only them.
TEST(OutputFolder, TheNextRunRemovesTheTemporariesOfAKilledOne) {
  const fs::path dir = fresh_dir("stale_tmp");
  const std::string dead = ".gains.json.tmp2147483646.0";  // beyond any pid_max: not running
  const std::string live = ".gains.json.tmp" + std::to_string(::getppid()) + ".3";
  for (const std::string& name : {dead, live, std::string(".notes.tmp"),
                                  std::string("trace.csv.tmp12.0"), std::string(".x.tmp12")}) {
    std::ofstream(dir / name) << "half";
  }
  { const FolderLock lock(dir); }
  EXPECT_FALSE(fs::exists(dir / dead));
  for (const char* kept : {".notes.tmp", "trace.csv.tmp12.0", ".x.tmp12"}) {
    EXPECT_TRUE(fs::exists(dir / kept)) << kept;
  }
  EXPECT_TRUE(fs::exists(dir / live)) << "a running process's temporary was removed";
  fs::remove_all(dir);
}

TEST(Metrics, RecordTheTraceSizeAndHash) {
  EXPECT_EQ(fnv1a64_hex(""), "cbf29ce484222325");
  EXPECT_EQ(fnv1a64_hex("a"), "af63dc4c8601ec8c");
  EXPECT_EQ(fnv1a64_hex("foobar"), "85944171f73967e8");

  const fs::path dir = fresh_dir("hash");
  const Outcome r = run_cli("simulate --default -q -o " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string trace = read_text(dir / "trace.csv");
  ASSERT_GT(trace.size(), 1000u);
  const nlohmann::json metrics = nlohmann::json::parse(read_text(dir / "metrics.json"));
  ASSERT_TRUE(metrics.contains("trace")) << metrics.dump();
  EXPECT_EQ(metrics["trace"]["file"], "trace.csv");
  EXPECT_EQ(metrics["trace"]["bytes"].get<std::uint64_t>(), trace.size());
  EXPECT_EQ(metrics["trace"]["fnv1a64"], fnv1a64_reference(trace));
  EXPECT_GE(fs::last_write_time(dir / "metrics.json"), fs::last_write_time(dir / "trace.csv"));

  // without a trace the record says so
  const fs::path bare = fresh_dir("hash_bare");
  ASSERT_EQ(run_cli("simulate --default -q --no-trace -o " + bare.string()).status, 0);
  const nlohmann::json m2 = nlohmann::json::parse(read_text(bare / "metrics.json"));
  ASSERT_TRUE(m2.contains("trace"));
  EXPECT_TRUE(m2["trace"].is_null());
  EXPECT_FALSE(fs::exists(bare / "trace.csv"));
  fs::remove_all(dir);
  fs::remove_all(bare);
}

// ---- (d) no temporary file survives a failure

TEST(AtomicWrite, FailedRenameLeavesNoTemporaryFile) {
  const fs::path dir = fresh_dir("atomic");
  // a non-empty folder where the file should go: the rename fails
  fs::create_directories(dir / "target" / "inside");
  EXPECT_THROW(write_file_atomically(dir / "target", "content"), std::runtime_error);
  EXPECT_TRUE(temporary_files(dir).empty());
  EXPECT_TRUE(fs::is_directory(dir / "target" / "inside"));
  // a missing folder: nothing is created
  EXPECT_THROW(write_file_atomically(dir / "missing" / "f", "content"), std::runtime_error);
  EXPECT_FALSE(fs::exists(dir / "missing"));
  // and a plain success replaces the old content
  std::ofstream(dir / "f") << "old";
  write_file_atomically(dir / "f", "new");
  EXPECT_EQ(read_text(dir / "f"), "new");
  EXPECT_TRUE(temporary_files(dir).empty());
  fs::remove_all(dir);
}

// A result name that is a folder is refused before the run spends any work (exit 2), and
// the earlier run's files stay as they were.
TEST(AtomicWrite, AFolderWhereAResultGoesIsRefusedBeforeTheRun) {
  const fs::path dir = fresh_dir("failed_run");
  std::ofstream(dir / "metrics.json") << "previous run";
  fs::create_directories(dir / "trace.csv" / "blocker");  // trace.csv cannot be replaced
  const Outcome r = run_cli("simulate --default -q -o " + dir.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("trace.csv: is a folder"), std::string::npos) << r.output;
  EXPECT_TRUE(temporary_files(dir).empty());
  EXPECT_EQ(read_text(dir / "metrics.json"), "previous run");
  // tune likewise, before its search: no evaluations.csv of a run that would fail at its end
  const fs::path tuned = dir / "tuned";
  fs::create_directories(tuned / "gains.json" / "blocker");
  const Outcome t = run_cli("tune --default --budget 20 --no-plot -o " + tuned.string());
  EXPECT_EQ(t.status, 2) << t.output;
  EXPECT_NE(t.output.find("gains.json: is a folder"), std::string::npos) << t.output;
  EXPECT_FALSE(fs::exists(tuned / "evaluations.csv"));
  fs::remove_all(dir);
}

// No result replaces a file the run reads: a tuning file named gains.json, an experiment
// named metrics.json, or a file of an earlier result set in the folder (which opening the
// new set would remove) are refused before any work, and stay as they were; a gains file
// beside the results it does not clash with is read as before.
TEST(AtomicWrite, AResultNeverReplacesAnInputOfTheRun) {
  const fs::path dir = fresh_dir("input_as_output");
  const fs::path src = fs::path(SYNTUNE_SOURCE_DIR) / "experiments" / "robot2dof";
  fs::copy_file(src / "fintsc.json", dir / "fintsc.json");
  nlohmann::json tuning = read_json_file(src / "tune_fintsc.json");
  tuning["optimiser"]["budget"] = 20;
  std::ofstream(dir / "gains.json") << tuning.dump(2);
  const std::string tuning_text = read_text(dir / "gains.json");
  const Outcome t = run_cli("tune " + (dir / "gains.json").string() + " --no-plot -o " +
                            (dir / ".").string());  // another spelling of the folder
  EXPECT_EQ(t.status, 2) << t.output;
  EXPECT_NE(t.output.find("gains.json: is an input of this run"), std::string::npos) << t.output;
  EXPECT_EQ(read_text(dir / "gains.json"), tuning_text);
  EXPECT_FALSE(fs::exists(dir / "evaluations.csv"));  // refused before the search
  fs::copy_file(src / "fintsc.json", dir / "metrics.json");
  const Outcome s =
      run_cli("simulate " + (dir / "metrics.json").string() + " -q -o " + dir.string());
  EXPECT_EQ(s.status, 2) << s.output;
  EXPECT_NE(s.output.find("metrics.json: is an input of this run"), std::string::npos) << s.output;
  EXPECT_EQ(read_text(dir / "metrics.json"), read_text(src / "fintsc.json"));
  // a name of the run's plots: refused before the simulation, not by gnuplot at the end
  fs::remove(dir / "metrics.json");
  fs::copy_file(src / "fintsc.json", dir / "control.png");
  // simulate FILE --plot -o OUT, refused because OUT/control.png is an input
  const auto refused_plot = [](const fs::path& file, const fs::path& out) {
    const Outcome r = run_cli("simulate " + file.string() + " -q --plot -o " + out.string());
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("control.png: is an input of this run"), std::string::npos) << r.output;
  };
  refused_plot(dir / "control.png", dir);
  EXPECT_EQ(read_text(dir / "control.png"), read_text(src / "fintsc.json"));
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
  // an earlier tuning's tuned experiment, the base of the next tuning into that folder
  fs::rename(dir / "gains.json", dir / "tune.json");
  const fs::path out = dir / "out";
  ASSERT_EQ(
      run_cli("tune " + (dir / "tune.json").string() + " --no-plot -o " + out.string()).status, 0);
  const std::string tuned_text = read_text(out / "tuned_experiment.json");
  tuning["experiment"] = "out/tuned_experiment.json";
  std::ofstream(dir / "again.json") << tuning.dump(2);
  const Outcome again =
      run_cli("tune " + (dir / "again.json").string() + " --no-plot -o " + out.string());
  EXPECT_EQ(again.status, 2) << again.output;
  EXPECT_NE(again.output.find("tuned_experiment.json: is an input of this run"), std::string::npos)
      << again.output;
  EXPECT_EQ(read_text(out / "tuned_experiment.json"), tuned_text);
  EXPECT_TRUE(result_set_is_intact(out, "summary.json"));  // the earlier set is untouched
  // the tuned gains read beside results of other names: as before
  const Outcome beside = run_cli("simulate " + (dir / "fintsc.json").string() + " --gains " +
                                 (out / "gains.json").string() + " -q -o " + out.string());
  EXPECT_EQ(beside.status, 0) << beside.output;
  // a link in the folder, under a plot's name, to an input elsewhere: gnuplot would write
  // through it
  const fs::path linked = dir / "linked";
  fs::create_directories(linked);
  fs::create_symlink(dir / "fintsc.json", linked / "control.png");
  refused_plot(dir / "fintsc.json", linked);
  EXPECT_EQ(read_text(dir / "fintsc.json"), read_text(src / "fintsc.json"));
  fs::remove_all(dir);
}

// An input is the file its recorded path still leads to: once that path is gone (an
// editor's save replaces the file, a checkout deletes it), its inode may be another file's,
// which the run may write (a long run's next checkpoint was refused).
TEST(AtomicWrite, AnInputNoLongerThereProtectsNothing) {
  const fs::path dir = fresh_dir("input_gone");
  std::ofstream(dir / "input.json") << "{}";
  record_input_file(dir / "input.json");
  EXPECT_THROW(write_file_atomically(dir / "input.json", "x"), InputError);
  fs::create_hard_link(dir / "input.json", dir / "result.json");  // the same inode
  EXPECT_THROW(write_file_atomically(dir / "result.json", "x"), InputError);
  fs::remove(dir / "input.json");  // the recorded path is gone; the inode lives on
  EXPECT_NO_THROW(write_file_atomically(dir / "result.json", "x"));
  EXPECT_EQ(read_text(dir / "result.json"), "x");
  fs::remove_all(dir);
}

// A set whose writing fails part-way is visibly incomplete: the earlier manifest went when
// the set was opened, so the new file never sits beside the old manifest.
TEST(ResultSets, AWriteThatFailsLeavesNoManifest) {
  const fs::path dir = fresh_dir("failed_write");
  {
    syntune::ResultSet first(dir, "metrics.json");
    first.write("trace.csv", "t\n0\n");
    first.finish({{"run", 1}});
  }
  ASSERT_TRUE(syntune::result_set_is_intact(dir, "metrics.json"));
  syntune::ResultSet second(dir, "metrics.json");
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
  EXPECT_FALSE(fs::exists(dir / "trace.csv"));  // the earlier set's file went with it
  fs::create_directories(dir / "plot.png" / "blocker");
  EXPECT_THROW(second.write("plot.png", "png"), std::exception);
  EXPECT_FALSE(fs::exists(dir / "metrics.json"));
  EXPECT_TRUE(temporary_files(dir).empty());
  fs::remove_all(dir);
}

// A manifest is data from outside: a listed name under a symlinked folder is not removed,
// so an edited manifest cannot reach files outside the result folder.
TEST(ResultSets, AnEarlierManifestCannotRemoveFilesThroughASymlinkedFolder) {
  const fs::path dir = fresh_dir("symlinked");
  fs::create_directories(dir / "set");
  fs::create_directories(dir / "elsewhere" / "x");
  std::ofstream(dir / "elsewhere" / "x" / "keep.csv") << "the user's";
  fs::create_directory_symlink(dir / "elsewhere", dir / "set" / "runs");
  fs::create_directories(dir / "set" / "own");
  std::ofstream(dir / "set" / "own" / "old.csv") << "an earlier run's";
  std::ofstream(dir / "set" / "summary.json")
      << R"({"files": [{"file": "runs/x/keep.csv"}, {"file": "own/old.csv"}]})";
  const syntune::ResultSet set(dir / "set", "summary.json");
  EXPECT_EQ(read_text(dir / "elsewhere" / "x" / "keep.csv"), "the user's");
  EXPECT_FALSE(fs::exists(dir / "set" / "own" / "old.csv"));  // a real folder's file goes
  EXPECT_FALSE(fs::exists(dir / "set" / "own"));              // and the folder it leaves empty
  fs::remove_all(dir);
}

// simulate's metrics.json is the manifest of its result set: it lists every file of the
// run with its hash, and a second run into the folder removes the first run's files (here
// its plots, which the second run does not make) before it writes its own.
TEST(AtomicWrite, SimulateRerunLeavesNoFileOfTheEarlierRun) {
  const fs::path dir = fresh_dir("rerun");
  ASSERT_EQ(run_cli("simulate --default -q --plot -o " + dir.string()).status, 0);
  const nlohmann::json first = nlohmann::json::parse(read_text(dir / "metrics.json"));
  std::vector<std::string> pngs;
  for (const std::string& f : syntune::manifest_files(first)) {
    if (fs::path(f).extension() == ".png") pngs.push_back(f);
  }
  ASSERT_FALSE(pngs.empty()) << first["files"].dump();
  EXPECT_TRUE(syntune::result_set_is_intact(dir, "metrics.json"));
  std::ofstream(dir / "notes.txt") << "the user's own file";
  ASSERT_EQ(run_cli("simulate --default -q -o " + dir.string()).status, 0);
  for (const std::string& f : pngs) EXPECT_FALSE(fs::exists(dir / f)) << f;
  EXPECT_TRUE(syntune::result_set_is_intact(dir, "metrics.json"));
  EXPECT_EQ(read_text(dir / "notes.txt"), "the user's own file");
  const nlohmann::json second = nlohmann::json::parse(read_text(dir / "metrics.json"));
  EXPECT_EQ(syntune::manifest_files(second), std::vector<std::string>{"trace.csv"});
  fs::remove_all(dir);
}

// ---- Ctrl-C and the progress line

TEST(Interrupt, SigintStopsTheRunWritesNothingExitsFour) {
  const fs::path dir = fresh_dir("sigint");
  const fs::path file = write_long_experiment(dir);
  const fs::path out = dir / "out";
  const fs::path log = dir / "stderr.txt";
  const pid_t pid = spawn_syntune({"simulate", file.string(), "-o", out.string()}, log);
  ASSERT_GE(pid, 0);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const int status = wait_for(pid, 20.0);
  const std::string text = read_text(log);
  EXPECT_EQ(status, 4) << text;
  EXPECT_NE(text.find("interrupted at t = "), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "metrics.json"));
  EXPECT_FALSE(fs::exists(out / "trace.csv"));
  if (fs::exists(out)) {
    EXPECT_TRUE(temporary_files(out).empty());
  }
  fs::remove_all(dir);
}

// One Ctrl-C delivered twice within 0.3 s (`timeout -s INT` signals its child and then the
// child's process group, microseconds apart) is one request to stop: the job goes on to its report
// (whose runs are never cut; over this horizon they would take hours) instead of ending at
// once with nothing written. A second Ctrl-C a second later still ends it at once.
TEST(Interrupt, OneCtrlCDeliveredTwiceStopsOnceAndASecondOneEndsTheProcess) {
  const fs::path dir = fresh_dir("sigint_twice");
  const fs::path experiment = write_long_experiment(dir);
  nlohmann::json tuning = nlohmann::json::parse(
      read_text(fs::path(SYNTUNE_SOURCE_DIR) / "experiments/robot2dof/tune_fintsc.json"));
  tuning["experiment"] = experiment.filename().string();
  tuning["optimiser"] = {{"budget", 4}};
  std::ofstream(dir / "tune.json") << tuning.dump();
  const fs::path log = dir / "stderr.txt";
  const pid_t pid = spawn_syntune(
      {"tune", (dir / "tune.json").string(), "--no-plot", "-o", (dir / "out").string()}, log);
  ASSERT_GE(pid, 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));  // in the first simulations
  // 20 ms apart, so that the first is handled before the second arrives (sent at once,
  // they would usually merge into one pending signal)
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  int status = 0;
  EXPECT_EQ(::waitpid(pid, &status, WNOHANG), 0) << "ended by the same Ctrl-C delivered twice\n"
                                                 << read_text(log);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  EXPECT_EQ(wait_for(pid, 20.0), 128 + SIGINT) << read_text(log);
  fs::remove_all(dir);
}

// Ctrl-C once the simulation has ended, while simulate writes its trace and plots: exit 4
// and no complete run in the folder (no metrics.json, no trace.csv, no temporary file).
// The signal goes as soon as the trace's temporary file (or trace.csv) appears; the plots
// that follow keep the window open for about a second.
TEST(Interrupt, SigintWhileTheResultsAreWrittenExitsFourWithNoCompleteRun) {
  const fs::path dir = fresh_dir("sigint_write");
  nlohmann::json doc = default_document();
  doc["scenario"]["horizon"] = 60.0;  // 60 000 rows, about 20 MB of trace
  std::ofstream(dir / "write.json") << doc.dump();
  const fs::path out = dir / "out";
  const fs::path log = dir / "stderr.txt";
  const pid_t pid = spawn_syntune(
      {"simulate", (dir / "write.json").string(), "--plot", "-q", "-o", out.string()}, log);
  ASSERT_GE(pid, 0);
  const auto writing = [&] {
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(out, ec)) {
      if (e.path().filename().string().find("trace.csv") != std::string::npos) return true;
    }
    return false;
  };
  const auto deadline = Clock::now() + std::chrono::seconds(60);
  while (!writing() && Clock::now() < deadline && ::waitpid(pid, nullptr, WNOHANG) == 0) {
    std::this_thread::sleep_for(std::chrono::microseconds(500));
  }
  ASSERT_TRUE(writing()) << read_text(log);
  ASSERT_EQ(::kill(pid, SIGINT), 0);
  const int status = wait_for(pid, 60.0);
  const std::string text = read_text(log);
  EXPECT_EQ(status, 4) << text;
  EXPECT_NE(text.find("interrupted while writing the results"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(out / "metrics.json"));
  EXPECT_FALSE(fs::exists(out / "trace.csv"));
  EXPECT_TRUE(temporary_files(out).empty());
  fs::remove_all(dir);
}

// A tuning folder holds one complete set or a visibly incomplete one. summary.json, written
// last, lists every file of the set with its size and hash; a new run first removes the
// earlier summary and the files it listed (the user's own files stay). Killed at any
// instant, the folder has no summary or an intact one, never an old summary beside new
// files, and a run over the remains completes.
TEST(ResultSets, ATuningFolderIsCompleteOrVisiblyIncompleteWhateverTheKill) {
  const fs::path dir = fresh_dir("result_set");
  const fs::path out = dir / "out";
  const auto tune = [&](const std::vector<std::string>& extra) {
    std::vector<std::string> args{"tune", "--default", "--budget", "60", "-o", out.string()};
    args.insert(args.end(), extra.begin(), extra.end());
    return spawn_syntune(args, dir / "log.txt");
  };
  // a run with its traces (and plots where gnuplot is), then one without, over it
  ASSERT_EQ(wait_for(tune({}), 120.0), 0) << read_text(dir / "log.txt");
  ASSERT_TRUE(result_set_is_intact(out, "summary.json"));
  ASSERT_TRUE(fs::exists(out / "trace_start.csv"));
  std::ofstream(out / "notes.txt") << "the user's own file";
  ASSERT_EQ(wait_for(tune({"--no-plot"}), 120.0), 0) << read_text(dir / "log.txt");
  EXPECT_TRUE(result_set_is_intact(out, "summary.json"));
  EXPECT_FALSE(fs::exists(out / "trace_start.csv")) << "a file of the earlier set stayed";
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  const nlohmann::json summary = nlohmann::json::parse(read_text(out / "summary.json"));
  std::vector<std::string> listed;
  for (const auto& f : summary["files"]) listed.push_back(f["file"]);
  for (const char* name : {"gains.json", "tuned_experiment.json", "base_experiment.json",
                           "evaluations.csv", "convergence.csv"}) {
    EXPECT_NE(std::find(listed.begin(), listed.end(), name), listed.end()) << name;
  }
  // SIGKILL at several instants of a run over that folder
  for (const int ms : {30, 150, 400, 700, 1000}) {
    const pid_t pid = tune({});
    std::this_thread::sleep_for(std::chrono::milliseconds(ms));
    ::kill(pid, SIGKILL);
    (void)wait_for(pid, 30.0);
    if (fs::exists(out / "summary.json")) {
      EXPECT_TRUE(result_set_is_intact(out, "summary.json")) << "killed after " << ms << " ms";
    }
  }
  ASSERT_EQ(wait_for(tune({"--no-plot"}), 120.0), 0) << read_text(dir / "log.txt");
  EXPECT_TRUE(result_set_is_intact(out, "summary.json"));
  EXPECT_TRUE(fs::exists(out / "notes.txt"));
  fs::remove_all(dir);
}

TEST(Interrupt, ProgressLineOnATerminal) {
  const fs::path dir = fresh_dir("progress");
  const fs::path file = write_long_experiment(dir);
  const fs::path out = dir / "out";
  int master = -1;
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  if (pid < 0) {  // a container without /dev/pts: no terminal to test on, not a failure
    const int error = errno;
    fs::remove_all(dir);
    GTEST_SKIP() << "forkpty failed (" << std::strerror(error)
                 << "): this machine offers no pseudo-terminal";
  }
  if (pid == 0) {
    ::execl(SYNTUNE_BINARY, SYNTUNE_BINARY, "simulate", file.c_str(), "-o", out.c_str(),
            static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // read the terminal until a progress line shows (after 2 s of running), at most 15 s
  ::fcntl(master, F_SETFL, ::fcntl(master, F_GETFL) | O_NONBLOCK);
  std::string text;
  const auto deadline = Clock::now() + std::chrono::seconds(15);
  while (Clock::now() < deadline && text.find(" / 1e+06 s") == std::string::npos) {
    char buf[512];
    const ssize_t n = ::read(master, buf, sizeof buf);
    if (n > 0) {
      text.append(buf, static_cast<std::size_t>(n));
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  }
  ::kill(pid, SIGINT);
  const int status = wait_for(pid, 20.0);
  ::close(master);
  EXPECT_NE(text.find("simulate: t = "), std::string::npos) << text;
  EXPECT_NE(text.find(" / 1e+06 s"), std::string::npos) << text;
  EXPECT_EQ(status, 4) << text;
  fs::remove_all(dir);
}

// ---- fuzzy commands: finite values only, type-1 firing, the loader's keys

TEST(FuzzyCommands, NoNonFiniteValueIsPrinted) {
  const std::string file = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/afintsc.json";
  const Outcome huge = run_cli("fuzzy eval " + file + " --e 1e308 --de 1.7e308");
  EXPECT_EQ(huge.status, 0) << huge.output;
  EXPECT_EQ(lower(huge.output).find("nan"), std::string::npos) << huge.output;
  EXPECT_EQ(lower(huge.output).find("inf"), std::string::npos) << huge.output;
  for (const char* bad : {"inf", "nan", "1e309"}) {
    const Outcome r = run_cli("fuzzy eval " + file + " --e " + bad);
    EXPECT_EQ(r.status, 2) << bad << ": " << r.output;
  }
}

TEST(FuzzyCommands, OverflowingAxisIsAnErrorAndWritesNothing) {
  const fs::path dir = fresh_dir("fuzzy_overflow");
  // scale · universe_max = 1e310: the surface's |e| axis is not finite
  std::ofstream(dir / "mu.json") << R"({"type": "it2", "inputs": {"e": {"scale": 1e300,
                                       "universe_max": 1e10}}})";
  const fs::path out = dir / "out";
  const Outcome r = run_cli("fuzzy surface " + (dir / "mu.json").string() + " -o " + out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("mu.json: inputs.e: scale * universe_max"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(out / "surface.csv"));
  // a sound system: every value of the surface is finite
  const std::string file = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/afintsc.json";
  ASSERT_EQ(run_cli("fuzzy surface " + file + " --grid 21 -o " + out.string()).status, 0);
  const std::string csv = lower(read_text(out / "surface.csv"));
  EXPECT_EQ(csv.find("nan"), std::string::npos);
  EXPECT_EQ(csv.find("inf"), std::string::npos);
  fs::remove_all(dir);
}

TEST(FuzzyCommands, Type1EvalPrintsThePrincipalFiring) {
  const std::string file =
      std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/fintsc_type1.json";
  const Outcome r = run_cli("fuzzy eval " + file + " --e 0.1 --de 0.3");
  ASSERT_EQ(r.status, 0) << r.output;
  ASSERT_NE(r.output.find("f_type1"), std::string::npos) << r.output;

  // the firing the type-1 system uses: each rule's t-norm of the principal MFs
  const nlohmann::json doc = read_json_file(file);
  JsonObject mu(doc["controller"]["mu"], "fintsc_type1.json", "controller.mu");
  (void)mu.get("type");
  const Type1FuzzySystem t1(load_rule_base(mu));
  const FuzzyEvaluation ev = t1.evaluate_detail(0.1, 0.3);
  std::istringstream lines(r.output);
  std::string line;
  int checked = 0;
  while (std::getline(lines, line)) {
    std::istringstream row(line);
    int rule = 0;
    std::string e, de, then;
    double f = 0.0;
    if (!(row >> rule >> e >> de >> then >> f) || rule < 1 || rule > ev.rules) continue;
    EXPECT_NEAR(f, ev.lower[rule - 1], 1e-5 * ev.lower[rule - 1] + 1e-300) << line;
    ++checked;
  }
  EXPECT_EQ(checked, ev.rules) << r.output;
}

TEST(FuzzyCommands, ReducerOnAType1MuIsRefusedEverywhereAlike) {
  const fs::path dir = fresh_dir("reducer");
  nlohmann::json doc =
      read_json_file(std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/fintsc_type1.json");
  doc["controller"]["mu"]["reducer"] = "km";
  const fs::path file = dir / "t1.json";
  std::ofstream(file) << doc.dump(2);
  const std::string message = "unknown key 'controller.mu.reducer'";
  for (const std::string& cmd :
       {"simulate " + file.string() + " -o " + (dir / "o").string(), "fuzzy eval " + file.string(),
        "fuzzy surface " + file.string() + " -o " + (dir / "f").string()}) {
    const Outcome r = run_cli(cmd);
    EXPECT_EQ(r.status, 2) << cmd << ": " << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << cmd << ": " << r.output;
  }
  EXPECT_EQ(run_cli("validate " + file.string()).status, 2);
  EXPECT_FALSE(fs::exists(dir / "o"));
  EXPECT_FALSE(fs::exists(dir / "f"));

  // on an it2 µ every command accepts it
  const std::string it2 = std::string(SYNTUNE_SOURCE_DIR) + "/experiments/robot2dof/afintsc.json";
  ASSERT_TRUE(read_json_file(it2)["controller"]["mu"].contains("reducer"));
  EXPECT_EQ(run_cli("fuzzy eval " + it2).status, 0);
  EXPECT_EQ(run_cli("validate " + it2).status, 0);
  EXPECT_EQ(run_cli("simulate " + it2 + " -q --no-trace -o " + (dir / "o2").string()).status, 0);
  fs::remove_all(dir);
}
