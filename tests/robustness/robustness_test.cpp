// The robustness suite (ctest label `robustness`): seeded mutants of every input, special files, extreme flags and
// signals against run, analyze, replay info and render; every case must end cleanly, say one line when it refuses,
// and leave nothing behind.
#include <gtest/gtest.h>

#include <algorithm>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>
#include <vector>

#include <sys/stat.h>

#include "engine/recorder.h"
#include "tests/bound_socket.h"
#include "tests/robustness/mutants.h"
#include "tests/tools/cli/child_process.h"
#include "tests/tools/cli/run_ftasim.h"

namespace {

namespace fs = std::filesystem;
using namespace ftasim::testing;
using ftasim::robustness::Mutant;
using ftasim::robustness::SplitMix64;
using namespace std::chrono_literals;

// What each case may end with. An interrupt the suite sends when a valid mutant flies too long.
enum class Verb { Run, Analyze, ReplayInfo, Render };

struct Outcome {
  int status = 0;
  bool interrupted_by_suite = false;  // a valid mutant that flew too long, stopped with SIGINT
  int signal_sent = 0;                // a signal the case itself sent: 128 + it is a clean stop
  std::string err;
};

// Runs ftasim with `args`; a case still running after `limit` gets SIGINT (a clean stop is then
// exit 130) and, if it does not stop, counts as hung.
Outcome run_case(const std::vector<std::string>& args, const fs::path& logs, std::chrono::seconds limit = 5s) {
  Child child(args, logs);
  Outcome o;
  o.status = child.wait(limit);
  if (o.status == -1) {
    o.interrupted_by_suite = true;
    child.signal(SIGINT);
    o.status = child.wait(20s);
  }
  o.err = child.err();
  return o;
}

// Text that only an unhandled internal error prints.
const std::vector<std::string>& internal_texts() {
  static const std::vector<std::string> texts = {
      "json.exception", "filesystem error", "std::", "basic_string", "terminate called", "what():", "bad_alloc",
      "AddressSanitizer", "runtime error:", "illegal map value", "bad file", "OpenGL error", "Aborted", "yaml-cpp"};
  return texts;
}

std::vector<fs::path> temporaries_below(const fs::path& dir) {
  std::vector<fs::path> found;
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec); it != fs::recursive_directory_iterator(); it.increment(ec))
    if (it->path().filename().string().find(".tmp.") != std::string::npos) found.push_back(it->path());
  return found;
}

// The contract of every case: no signal death, an allowed exit code, one line for a refusal, no
// internal error text, no raw control character, no temporary left, no output on refusal, and
// for a completed run all of its outputs.
void check(const std::string& label, Verb verb, const Outcome& o, const fs::path& work, const fs::path& out) {
  SCOPED_TRACE(label);
  ASSERT_NE(o.status, -1) << "hung: did not stop after SIGINT";
  ASSERT_TRUE(WIFEXITED(o.status)) << "died by signal " << (WIFSIGNALED(o.status) ? WTERMSIG(o.status) : 0) << "\n"
                                   << o.err;
  const int code = WEXITSTATUS(o.status);
  if (o.interrupted_by_suite) {
    EXPECT_EQ(code, 130) << o.err;
  } else if (o.signal_sent != 0 && code != 0) {
    EXPECT_EQ(code, 128 + o.signal_sent) << o.err;
  } else {
    const std::set<int> allowed = verb == Verb::Render ? std::set<int>{0, 1, 2} : std::set<int>{0, 2};
    EXPECT_TRUE(allowed.count(code)) << "exit " << code << ": " << o.err;
    if (code == 1) {
      EXPECT_NE(o.err.find("EGL"), std::string::npos) << "exit 1 is for a missing EGL only: " << o.err;
    }
  }
  if (code != 0) {
    EXPECT_EQ(lines(o.err), 1) << "exit " << code << " with: " << o.err;
  }
  for (const std::string& t : internal_texts()) EXPECT_EQ(o.err.find(t), std::string::npos) << "internal: " << o.err;
  for (const char c : o.err)
    EXPECT_FALSE((static_cast<unsigned char>(c) < 0x20 && c != '\n') || c == 0x7f) << "raw control char: " << o.err;
  EXPECT_TRUE(temporaries_below(work).empty()) << "temporary left: " << temporaries_below(work).front();
  if (out.empty()) return;
  if (code != 0) {
    EXPECT_FALSE(fs::exists(out)) << "wrote " << out << " though it failed: " << o.err;
  } else if (verb == Verb::Run) {
    for (const std::string& name : ftasim::engine::run_output_names()) {
      // profile.json is written with --profile only, plan.json and planned.yaml with a goal only,
      // latch_loads.csv with outputs.latch_loads only.
      if (name != ftasim::engine::kProfileOutputName && name != "plan.json" && name != "planned.yaml" && name != "latch_loads.csv") {
        EXPECT_TRUE(fs::exists(out / name)) << "a completed run without " << name;
      }
    }
  } else if (verb == Verb::Render) {
    EXPECT_TRUE(fs::exists(out));
  }
}

// A folder of its own for one test, removed at the end.
struct Work {
  fs::path dir;
  explicit Work(const std::string& name) : dir(scratch("robust_" + name)) {}
  ~Work() { fs::remove_all(dir); }
};

std::vector<fs::path> scenario_files() {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(FTASIM_SOURCE_DIR "/scenarios"))
    if (e.path().extension() == ".yaml") files.push_back(e.path());
  std::sort(files.begin(), files.end());  // directory order is not fixed; the cases must be
  return files;
}

// Case k of a shard: a mutant of one of the scenario files, flown; every fourth also analysed.
void scenario_mutants(std::uint64_t shard, int count) {
  Work w("scenario_" + std::to_string(shard));
  const std::vector<fs::path> bases = scenario_files();
  SplitMix64 rng(0x5eed0000ull + shard);
  for (int k = 0; k < count; ++k) {
    const fs::path& base = bases[static_cast<std::size_t>(k) % bases.size()];
    const Mutant m = ftasim::robustness::mutate_yaml(slurp(base), rng);
    const fs::path file = w.dir / "mutant.yaml", out = w.dir / "out";
    std::ofstream(file, std::ios::binary) << m.bytes;
    const std::string label = "shard " + std::to_string(shard) + " case " + std::to_string(k) + ": " +
                              base.filename().string() + ": " + m.what;
    check(label, Verb::Run, run_case({"run", file.string(), "--out", out.string()}, w.dir), w.dir, out);
    if (k % 4 == 0)
      check(label + " (analyze)", Verb::Analyze, run_case({"analyze", "inertia", "--scenario", file.string(), "--json"}, w.dir),
            w.dir, {});
    fs::remove_all(out);
    if (::testing::Test::HasFailure()) {  // keep the first failing mutant for whoever reads the log
      fs::copy_file(file, fs::temp_directory_path() / "ftasim_robustness_failing_mutant.yaml",
                    fs::copy_options::overwrite_existing);
      return;
    }
  }
}

TEST(Robustness, ScenarioMutantsShard0) { scenario_mutants(0, 80); }
TEST(Robustness, ScenarioMutantsShard1) { scenario_mutants(1, 80); }
TEST(Robustness, ScenarioMutantsShard2) { scenario_mutants(2, 80); }
TEST(Robustness, ScenarioMutantsShard3) { scenario_mutants(3, 80); }

const char* const kOpenLoopScenario =
    "format: ftasim/1\nname: open_loop\nsim: {duration_s: 1, rotor_commands: cmds.csv}\n";
const char* const kCommands = "t,w0,w1,w2,w3\n# spin up, hold, cut\n0,1200,1200,1200,1200\n0.25,1300,1290,1300,1290\n0.5,0,0,0,0\n";

TEST(Robustness, RotorCommandCsvMutants) {
  Work w("csv");
  std::ofstream(w.dir / "s.yaml") << kOpenLoopScenario;
  SplitMix64 rng(0xc5c0ull);
  for (int k = 0; k < 80; ++k) {
    const Mutant m = ftasim::robustness::mutate_csv(kCommands, rng);
    std::ofstream(w.dir / "cmds.csv", std::ios::binary) << m.bytes;
    const fs::path out = w.dir / "out";
    check("csv case " + std::to_string(k) + ": " + m.what, Verb::Run,
          run_case({"run", (w.dir / "s.yaml").string(), "--out", out.string()}, w.dir), w.dir, out);
    fs::remove_all(out);
    if (HasFailure()) return;
  }
}

// Replays of two real runs (one with docking events), then mutated byte-wise.
class ReplayMutants : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new Work("replays");
    for (const char* name : {"hover_tetracopter", "dock_pair"}) {
      const fs::path out = dir_->dir / name;
      const Result r = run_ftasim(std::string("run scenarios/") + name + ".yaml --out '" + out.string() + "'");
      ASSERT_EQ(r.exit_code, 0) << r.err;
      bases_.push_back(slurp(out / "replay.ftr"));
      fs::remove_all(out);
    }
  }
  static void TearDownTestSuite() {
    delete dir_;
    bases_.clear();
  }
  static Work* dir_;
  static std::vector<std::string> bases_;
};
Work* ReplayMutants::dir_ = nullptr;
std::vector<std::string> ReplayMutants::bases_;

TEST_F(ReplayMutants, InfoAndRender) {
  const fs::path& d = dir_->dir;
  SplitMix64 rng(0xf7a0ull);
  for (int k = 0; k < 120; ++k) {
    const Mutant m = ftasim::robustness::mutate_binary(bases_[static_cast<std::size_t>(k) % bases_.size()], rng);
    const fs::path file = d / "mutant.ftr";
    std::ofstream(file, std::ios::binary) << m.bytes;
    const std::string label = "replay case " + std::to_string(k) + ": " + m.what;
    check(label, Verb::ReplayInfo, run_case({"replay", "info", file.string()}, d), d, {});
    check(label + " (json)", Verb::ReplayInfo, run_case({"replay", "info", file.string(), "--json"}, d), d, {});
    if (k % 6 == 0) {
      const fs::path png = d / "frame.png";
      check(label + " (render)", Verb::Render, run_case({"render", file.string(), "--out", png.string(), "--width", "160",
                                                         "--height", "90"}, d, 30s),
            d, png);
      fs::remove(png);
    }
    if (HasFailure()) return;
  }
}

// FIFOs, devices, folders and sockets where a file is read: refused at once, never read forever.
TEST(Robustness, SpecialFilesAreRefusedWithoutBlocking) {
  Work w("special");
  const fs::path fifo = w.dir / "fifo";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const fs::path sock = w.dir / "sock";
  const ftasim::testing::BoundSocket socket(sock.string());
  ASSERT_TRUE(socket.ok());
  const std::vector<std::string> specials = {fifo.string(), sock.string(), "/dev/zero", "/dev/urandom", "/dev/null",
                                             w.dir.string()};
  for (const std::string& special : specials) {
    const fs::path out = w.dir / "out";
    const auto refused = [&](const std::string& label, Verb verb, const std::vector<std::string>& args, const fs::path& o) {
      const Outcome outcome = run_case(args, w.dir, 10s);
      EXPECT_FALSE(outcome.interrupted_by_suite) << label << ": still reading after 10 s";
      check(label, verb, outcome, w.dir, o);
      EXPECT_TRUE(WIFEXITED(outcome.status) && WEXITSTATUS(outcome.status) == 2) << label << ": " << outcome.err;
    };
    refused("scenario " + special, Verb::Run, {"run", special, "--out", out.string()}, out);
    std::ofstream(w.dir / "s.yaml") << "format: ftasim/1\nsim: {duration_s: 1, rotor_commands: " + special + "}\n";
    refused("rotor_commands " + special, Verb::Run, {"run", (w.dir / "s.yaml").string(), "--out", out.string()}, out);
    refused("replay " + special, Verb::ReplayInfo, {"replay", "info", special}, {});
    refused("render " + special, Verb::Render, {"render", special, "--out", (w.dir / "f.png").string()}, w.dir / "f.png");
    refused("analyze " + special, Verb::Analyze, {"analyze", "inertia", "--scenario", special}, {});
  }
}

// Flag values a careless or hostile user types.
TEST(Robustness, FlagValues) {
  Work w("flags");
  const fs::path out = w.dir / "out";
  const std::string scenario = "scenarios/hover_tetracopter.yaml";
  for (const std::string seed : {"abc", "-1", "0x10", "18446744073709551616", "1e3", "", " 1", "1 ", "+1", "nan"}) {
    const Outcome o = run_case({"run", scenario, "--out", out.string(), "--seed", seed}, w.dir);
    check("--seed '" + seed + "'", Verb::Run, o, w.dir, out);
    EXPECT_EQ(WEXITSTATUS(o.status), 2) << "--seed '" << seed << "' accepted";
    EXPECT_LT(o.err.size(), 200u) << o.err;
  }
  for (const std::string threads : {"0", "-1", "257", "abc", "0x2", "+2", "", " 2", "1e1", "99999999999999999999"}) {
    const Outcome o = run_case({"run", scenario, "--out", out.string(), "--threads", threads}, w.dir);
    check("--threads '" + threads + "'", Verb::Run, o, w.dir, out);
    EXPECT_EQ(WEXITSTATUS(o.status), 2) << "--threads '" << threads << "' accepted";
    EXPECT_LT(o.err.size(), 200u) << o.err;
  }
  for (const std::string threads : {"0", "300", "x"}) {  // bench reads it by the same rule
    const Outcome o = run_case({"bench", "hover", "--seconds", "0.01", "--no-mujoco", "--threads", threads}, w.dir);
    check("bench --threads '" + threads + "'", Verb::Analyze, o, w.dir, {});
    EXPECT_EQ(WEXITSTATUS(o.status), 2) << "bench --threads '" << threads << "' accepted";
  }
  std::ofstream(w.dir / "file") << "x";
  for (const std::string& bad : {std::string(), std::string("/dev/null"), (w.dir / "file").string(),
                                 (w.dir / "file" / "x").string(), std::string("/proc/version/x")}) {
    const Outcome o = run_case({"run", scenario, "--out", bad}, w.dir);
    check("--out '" + bad + "'", Verb::Run, o, w.dir, {});
    EXPECT_EQ(WEXITSTATUS(o.status), 2) << "--out '" << bad << "' accepted";
  }
  ASSERT_EQ(run_ftasim("run " + scenario + " --out '" + out.string() + "'").exit_code, 0);
  const std::string replay = (out / "replay.ftr").string();
  const fs::path png = w.dir / "f.png";
  const std::vector<std::vector<std::string>> render_flags = {
      {"--time", "nan"},     {"--time", "inf"},       {"--time", "-1"},      {"--time", "1e308"},
      {"--from", "nan"},     {"--to", "-inf"},        {"--fps", "1e-9"},     {"--fps", "0"},
      {"--fps", "nan"},      {"--fps", "1e9"},        {"--width", "0"},      {"--width", "-5"},
      {"--width", "99999"},  {"--height", "1e3"},     {"--width", "abc"},    {"--camera", "\x1b[2J"},
      {"--aa", ""},          {"--egl", "x"},          {"--width", "8192", "--height", "8192"}};
  for (const auto& flags : render_flags) {
    std::vector<std::string> args = {"render", replay, "--out", png.string()};
    args.insert(args.end(), flags.begin(), flags.end());
    std::string label = "render";
    for (const auto& f : flags) label += " " + f;
    check(label, Verb::Render, run_case(args, w.dir, 60s), w.dir, png);
    fs::remove(png);
  }
  for (const std::string seconds : {"nan", "inf", "-1", "1e300", "0"}) {
    const Outcome o = run_case({"bench", "hover", "--level", "0", "--no-mujoco", "--seconds", seconds}, w.dir);
    check("bench --seconds " + seconds, Verb::Analyze, o, w.dir, {});
    EXPECT_EQ(WEXITSTATUS(o.status), 2) << "bench --seconds " << seconds << " accepted";
  }
  for (const std::string level : {"-1", "7", "99999999999", "abc", "nan", "1.5"}) {
    const Outcome o = run_case({"analyze", "inertia", "--level", level, "--json"}, w.dir);
    check("analyze --level " + level, Verb::Analyze, o, w.dir, {});
    EXPECT_EQ(WEXITSTATUS(o.status), 2);
  }
}

// The classes of the hardening issue, one case each.
TEST(Robustness, ExtremeScenarioValuesAreRefused) {
  Work w("extreme");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"sim: {duration_s: 1e16}", "sim.duration_s"},
      {"sim: {physics_rate_hz: 1e308}", "sim.physics_rate_hz"},
      {"sim: {duration_s: 1e-9}", "sim.duration_s"},
      {"initial: [{level: 0, position_m: [0, 0, -5]}]", "initial"},
      {"module: {geometry: {submodule_edge_m: 1e300}}", "module.geometry.submodule_edge_m"},
      {"module: {geometry: {submodule_edge_m: 1e-300}}", "module.geometry.submodule_edge_m"},
      {"name: \"caf\xe9\"", "invalid UTF-8"},
      {"initial: [{level: 0, position_m: [0, 0, 1], waypoints: [{t_s: 0.5, position_m: [1e308, 0, 1]}]}]",
       "initial[0].waypoints[0].position_m[0]"},
  };
  for (const auto& [body, expected] : cases) {
    std::ofstream(w.dir / "s.yaml", std::ios::binary) << "format: ftasim/1\n" << body << "\n";
    const fs::path out = w.dir / "out";
    const Outcome o = run_case({"run", (w.dir / "s.yaml").string(), "--out", out.string()}, w.dir);
    check(body, Verb::Run, o, w.dir, out);
    EXPECT_EQ(WEXITSTATUS(o.status), 2) << body << " was accepted";
    EXPECT_NE(o.err.find(expected), std::string::npos) << body << ": " << o.err;
  }
}

// The most extreme flight a scenario can ask for (1000 m/s, tumbled by its drag until it is out
// of control) renders, as PNG, MP4 and a sequence; replays with NaN and infinities are drawn in
// the renderer's own tests.
TEST(Robustness, ARunThatEndsOutOfControlRenders) {
  Work w("diverged");
  std::ofstream(w.dir / "s.yaml") << "format: ftasim/1\nname: tumbling\n"
                                     "initial: [{level: 0, position_m: [0, 0, 1], velocity_m_s: [1000, 0, 0]}]\n"
                                     "sim: {duration_s: 2}\n";
  const fs::path out = w.dir / "out";
  const Result r = run_ftasim("run '" + (w.dir / "s.yaml").string() + "' --out '" + out.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_NE(slurp(out / "summary.json").find("\"lost_control\""), std::string::npos) << slurp(out / "summary.json");
  for (const char* target : {"f.png", "f.mp4", "frames/"}) {
    const fs::path o = w.dir / target;
    check(std::string("render diverged to ") + target, Verb::Render,
          run_case({"render", (out / "replay.ftr").string(), "--out", o.string(), "--width", "320", "--height", "180"},
                   w.dir, 120s),
          w.dir, o);
  }
}

// Signals at several moments of run and render: a clean stop, nothing left, the folder as it was.
TEST(Robustness, SignalsDuringRunAndRender) {
  Work w("signals");
  std::ofstream(w.dir / "long.yaml") << "format: ftasim/1\nname: long\nsim: {duration_s: 100000, record_rate_hz: 10}\n";
  for (const int s : {SIGINT, SIGTERM, SIGHUP}) {
    for (const auto delay : {0ms, 20ms, 250ms}) {
      const fs::path out = w.dir / "out";
      Child child({"run", (w.dir / "long.yaml").string(), "--out", out.string()}, w.dir);
      ASSERT_TRUE(eventually([&] { return !child.out().empty(); })) << child.err();
      std::this_thread::sleep_for(delay);
      child.signal(s);
      Outcome o;
      o.status = child.wait(20s);
      o.signal_sent = s;
      o.err = child.err();
      check("run, signal " + std::to_string(s) + " after " + std::to_string(delay.count()) + " ms", Verb::Run, o, w.dir,
            out);
      EXPECT_EQ(WEXITSTATUS(o.status), 128 + s);
    }
  }
  const fs::path runs = w.dir / "dock";
  ASSERT_EQ(run_ftasim("run scenarios/dock_level1.yaml --out '" + runs.string() + "'").exit_code, 0);
  for (const char* target : {"v.mp4", "seq/"}) {
    for (const int s : {SIGINT, SIGTERM}) {
      for (const auto delay : {0ms, 300ms}) {
        const fs::path o = w.dir / target;
        Child child({"render", (runs / "replay.ftr").string(), "--out", o.string(), "--width", "320", "--height", "180"},
                    w.dir);
        ASSERT_TRUE(eventually([&] { return !temporaries_below(w.dir).empty() || !child.running(); })) << child.err();
        std::this_thread::sleep_for(delay);
        child.signal(s);
        Outcome outcome;
        outcome.status = child.wait(30s);
        outcome.signal_sent = s;
        outcome.err = child.err();
        const std::string label = std::string("render ") + target + ", signal " + std::to_string(s) + " after " +
                                  std::to_string(delay.count()) + " ms";
        if (WIFEXITED(outcome.status) && WEXITSTATUS(outcome.status) == 0) {
          check(label + " (finished first)", Verb::Render, outcome, w.dir, o);
        } else {
          check(label, Verb::Render, outcome, w.dir, o);
          EXPECT_EQ(WEXITSTATUS(outcome.status), 128 + s) << outcome.err;
        }
        fs::remove_all(o);
      }
    }
  }
}

}  // namespace
