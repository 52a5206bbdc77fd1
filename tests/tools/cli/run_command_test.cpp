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
  ASSERT_EQ(before.size(), ftasim::engine::run_output_names().size() - 2 + 1);  // no plan.json, planned.yaml (no goal)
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
