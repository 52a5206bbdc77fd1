// Tests of `ftasim run`'s outputs as a whole: signals, stale temporaries, folders never mixed, bad output folders, progress.
#include <algorithm>
#include <cerrno>
#include <cstring>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <pty.h>
#include <sys/wait.h>

#include "engine/recorder.h"
#include "tests/tools/cli/child_process.h"
#include "tests/tools/cli/run_ftasim.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace ftasim::testing;
using namespace std::chrono_literals;

// A flight long enough (days of simulated time) that a test always interrupts it while it flies.
fs::path long_scenario(const fs::path& dir) {
  const fs::path p = dir / "long.yaml";
  std::ofstream(p) << "format: ftasim/1\nname: long\nsim: {duration_s: 200000, record_rate_hz: 10}\n";
  return p;
}

std::map<std::string, std::string> contents_of(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::directory_iterator(dir)) files[e.path().filename().string()] = slurp(e.path());
  return files;
}

// Started, flying (its first line printed and its temporaries made), then signalled `delay` later.
int interrupt_run(const fs::path& scenario, const fs::path& out, int signal_number, std::chrono::milliseconds delay,
                  const fs::path& logs, std::string* err = nullptr) {
  Child child({"run", scenario.string(), "--out", out.string()}, logs);
  EXPECT_TRUE(eventually([&] { return !child.out().empty() && fs::exists(out) && !temporaries_in(out).empty(); }))
      << "the run never started: " << child.err();
  std::this_thread::sleep_for(delay);
  child.signal(signal_number);
  const int status = child.wait();
  if (err) *err = child.err();
  return status;
}

TEST(RunCommand, SigintAndSigtermStopTheRunRemoveItsTemporariesAndTheFolderItMade) {
  const fs::path d = scratch("run_signal");
  const fs::path scenario = long_scenario(d);
  for (const int s : {SIGINT, SIGTERM}) {
    for (const auto delay : {0ms, 300ms}) {
      const fs::path out = d / "new" / "out";  // neither folder exists before the run
      std::string err;
      const int status = interrupt_run(scenario, out, s, delay, d, &err);
      ASSERT_TRUE(WIFEXITED(status)) << "died by a signal (status " << status << ")";
      EXPECT_EQ(WEXITSTATUS(status), 128 + s);
      EXPECT_EQ(lines(err), 1) << err;
      EXPECT_NE(err.find("interrupted by SIG"), std::string::npos) << err;
      EXPECT_FALSE(fs::exists(d / "new")) << "the folders the run made are gone again";
    }
  }
  fs::remove_all(d);
}

TEST(RunCommand, AnInterruptedRunLeavesAnEarlierRunsOutputsUntouched) {
  const fs::path d = scratch("run_keep");
  const fs::path out = d / "out";
  ASSERT_EQ(run_ftasim("run scenarios/hover_tetracopter.yaml --out '" + out.string() + "' --seed 7 --profile").exit_code, 0);
  std::ofstream(out / "notes.txt") << "the user's own file";
  const auto before = contents_of(out);
  ASSERT_EQ(before.size(), ftasim::engine::run_output_names().size() - 3 + 1);  // no plan.json, planned.yaml (no goal), latch_loads.csv (off)
  for (const int s : {SIGINT, SIGTERM}) {
    const int status = interrupt_run(long_scenario(d), out, s, 100ms, d);
    ASSERT_TRUE(WIFEXITED(status));
    EXPECT_EQ(WEXITSTATUS(status), 128 + s);
    EXPECT_TRUE(contents_of(out) == before) << "the folder changed";
  }
  fs::remove_all(d);
}

TEST(RunCommand, AfterSigkillTheNextRunRemovesTheStaleTemporaries) {
  const fs::path d = scratch("run_kill");
  const fs::path out = d / "out";
  const int status = interrupt_run(long_scenario(d), out, SIGKILL, 100ms, d);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_FALSE(temporaries_in(out).empty()) << "SIGKILL cannot be caught: its temporaries stay";
  std::ofstream(out / "notes.txt.tmp.1") << "not ftasim's";  // a temporary of another name is left alone
  const Result r = run_ftasim("run scenarios/hover_tetracopter.yaml --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(temporaries_in(out), std::vector<std::string>{"notes.txt.tmp.1"});
  fs::remove_all(d);
}

TEST(RunCommand, ACompletedRunReplacesEveryOutputOfTheRunBefore) {
  const fs::path d = scratch("run_replace");
  const fs::path out = d / "out";
  // --profile: every output name is written, profile.json too.
  ASSERT_EQ(run_ftasim("run scenarios/hover_tetracopter.yaml --out '" + out.string() + "' --seed 1 --profile").exit_code, 0);
  const auto first = contents_of(out);
  ASSERT_EQ(run_ftasim("run scenarios/default.yaml --out '" + out.string() + "' --seed 2 --profile").exit_code, 0);
  const auto second = contents_of(out);
  for (const std::string& name : ftasim::engine::run_output_names()) {
    if (name == "plan.json" || name == "planned.yaml") continue;  // a self-assembly's (tests/tools/plan)
    if (name == "latch_loads.csv") continue;                     // asked for (below)
    ASSERT_TRUE(second.count(name)) << name;
    EXPECT_NE(second.at(name), first.at(name)) << name << " is still the first run's";
  }
  EXPECT_EQ(json::parse(second.at("summary.json"))["seed"], 2);
  EXPECT_EQ(json::parse(second.at("model.json"))["seed"], 2);
  EXPECT_NE(second.at("scenario.resolved.yaml").find("seed: 2"), std::string::npos);
  const Result info = run_ftasim("replay info '" + (out / "replay.ftr").string() + "' --json");
  ASSERT_EQ(info.exit_code, 0) << info.err;
  EXPECT_EQ(json::parse(info.out)["seed"], 2);
  fs::remove_all(d);
}

// outputs.latch_loads: latch_loads.csv with a row per port of the flying 2-assembly per record
// after the first, the summary's load keys; a later run without them takes the file away.
TEST(RunCommand, LatchLoadsAreWrittenWhenAskedAndGoWithTheRunThatWroteThem) {
  const fs::path d = scratch("run_latch");
  const fs::path out = d / "out", scenario = d / "loads.yaml";
  std::string text = slurp(FTASIM_SOURCE_DIR "/scenarios/hover_level2_payload.yaml") + "outputs:\n  latch_loads: true\n";
  ASSERT_NE(text.find("duration_s: 10"), std::string::npos);
  std::ofstream(scenario) << text.replace(text.find("duration_s: 10"), 14, "duration_s: 1");
  const Result r = run_ftasim("run '" + scenario.string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("latch_loads.csv"), std::string::npos) << r.out;
  const std::string csv = slurp(out / "latch_loads.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), "t_s,body,port,module_a,module_b,fx_N,fy_N,fz_N,axial_max_N");
  EXPECT_EQ(lines(csv), 1 + 50 * 30) << "30 ports of a 2-assembly at each of the 50 records after the start";
  const json summary = json::parse(slurp(out / "summary.json"));
  EXPECT_EQ(summary["latch_load_solves"], 50);
  EXPECT_GT(summary["max_latch_force_N"].get<double>(), 1.0);
  EXPECT_GE(summary["max_member_force_N"].get<double>(), summary["max_latch_force_N"].get<double>() / 6.0);
  EXPECT_LT(summary["max_latch_load_residual_N"].get<double>(), 1e-6);
  EXPECT_NE(slurp(out / "scenario.resolved.yaml").find("latch_loads: true"), std::string::npos);
  // The same bytes on one thread as on the default count.
  const fs::path one = d / "one";
  ASSERT_EQ(run_ftasim("run '" + scenario.string() + "' --out '" + one.string() + "' --threads 1").exit_code, 0);
  EXPECT_EQ(slurp(one / "latch_loads.csv"), csv);
  EXPECT_EQ(slurp(one / "replay.ftr"), slurp(out / "replay.ftr"));
  ASSERT_EQ(run_ftasim("run scenarios/hover_level2_payload.yaml --out '" + out.string() + "'").exit_code, 0);
  EXPECT_FALSE(fs::exists(out / "latch_loads.csv")) << "the first run's loads beside the second run's flight";
  EXPECT_FALSE(json::parse(slurp(out / "summary.json")).contains("max_latch_force_N"));
  fs::remove_all(d);
}

TEST(RunCommand, AnOutputFolderThatCannotBeOneIsRefusedBeforeAnythingIsWritten) {
  const fs::path d = scratch("run_out");
  std::ofstream(d / "file") << "x";
  for (const std::string& bad : {(d / "file").string(), std::string(), std::string("/dev/null"),
                                 std::string("/dev/null/x"), (d / "file" / "sub").string()}) {
    const Result r = run_ftasim("run scenarios/hover_tetracopter.yaml --out '" + bad + "'");
    EXPECT_EQ(r.exit_code, 2) << bad << ": " << r.err;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_EQ(r.err.rfind("ftasim: --out \"" + bad + "\": ", 0), 0u) << r.err;
    EXPECT_EQ(r.err.find("filesystem error"), std::string::npos) << r.err;
  }
  EXPECT_EQ(slurp(d / "file"), "x");
  EXPECT_EQ(std::distance(fs::directory_iterator(d), fs::directory_iterator()), 1);
  fs::remove_all(d);
}

TEST(RunCommand, ANameWithTerminalEscapesIsPrintedEscaped) {
  const fs::path d = scratch("run_name");
  std::ofstream(d / "s.yaml") << "format: ftasim/1\nname: \"\\e[31mred\\e]0;title\\a\"\nsim: {duration_s: 0.1}\n";
  const Result r = run_ftasim("run '" + (d / "s.yaml").string() + "' --out '" + (d / "out").string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.find('\x1b'), std::string::npos) << "an escape sequence reached the terminal";
  EXPECT_EQ(r.out.find('\a'), std::string::npos);
  EXPECT_NE(r.out.find("\\x1b[31mred\\x1b]0;title\\x07"), std::string::npos) << r.out;
  fs::remove_all(d);
}

// The progress line goes to a terminal only; under a pseudo-terminal it appears and is redrawn in place.
TEST(RunCommand, AProgressLineOnATerminalAndNothingExtraOtherwise) {
  const fs::path d = scratch("run_progress");
  const fs::path scenario = long_scenario(d);
  int master = -1;
  std::string binary = FTASIM_BINARY, verb = "run", path = scenario.string(), flag = "--out",
              out = (d / "out").string();
  char* argv[] = {binary.data(), verb.data(), path.data(), flag.data(), out.data(), nullptr};
  const pid_t pid = ::forkpty(&master, nullptr, nullptr, nullptr);
  // A chroot without /dev/pts (the fresh-machine test's) has no pseudo-terminals to test with.
  if (pid < 0) GTEST_SKIP() << "no pseudo-terminal: " << std::strerror(errno);
  if (pid == 0) {
    ::execv(argv[0], argv);
    ::_exit(127);
  }
  std::string screen;
  const bool seen = eventually(
      [&] {
        char buf[4096];
        ::fcntl(master, F_SETFL, O_NONBLOCK);
        const ssize_t n = ::read(master, buf, sizeof buf);
        if (n > 0) screen.append(buf, static_cast<std::size_t>(n));
        return screen.find(" left") != std::string::npos;
      },
      15s);
  ::kill(pid, SIGINT);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(master);
  ASSERT_TRUE(seen) << screen;
  EXPECT_NE(screen.find("\r\x1b[K  t "), std::string::npos) << "redrawn in place";
  EXPECT_NE(screen.find("x real time"), std::string::npos);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 130);
  // Not a terminal: stderr holds nothing from a run that completes.
  const Result r = run_ftasim("run scenarios/hover_tetracopter.yaml --out '" + out + "'");
  ASSERT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.err, "");
  fs::remove_all(d);
}

}  // namespace
