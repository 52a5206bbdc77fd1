// `ftasim run --save-state-at T --state-out FILE` and `--from-state FILE`: a continued run writes what the uninterrupted run wrote after T, and a state that cannot be continued is refused with one line.
#include <csignal>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "engine/replay_file.h"
#include "engine/state_file.h"
#include "tests/tools/cli/child_process.h"
#include "tests/tools/cli/run_ftasim.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using namespace ftasim::testing;

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> out;
  std::size_t at = 0;
  while (at < text.size()) {
    const std::size_t end = text.find('\n', at);
    out.push_back(text.substr(at, end - at));
    at = end == std::string::npos ? text.size() : end + 1;
  }
  return out;
}

double time_of_row(const std::string& row) { return std::stod(row.substr(0, row.find(','))); }

// The continued run's records after T are the uninterrupted run's: every time-series row from T
// on, every event after T (the continued run's events are the last ones of the whole run's; an
// event stamped exactly T may be on either side), every replay frame from T on, and the whole
// summary.
void expect_continuation(const fs::path& whole, const fs::path& continued, double t_s) {
  EXPECT_EQ(slurp(continued / "summary.json"), slurp(whole / "summary.json"));
  const auto rows = lines_of(slurp(whole / "timeseries.csv")), tail = lines_of(slurp(continued / "timeseries.csv"));
  ASSERT_FALSE(tail.empty());
  EXPECT_EQ(tail[0], rows[0]);  // the header
  std::vector<std::string> after(rows.begin() + 1, rows.end());
  std::erase_if(after, [&](const std::string& r) { return time_of_row(r) < t_s - 1e-9; });
  EXPECT_EQ(std::vector<std::string>(tail.begin() + 1, tail.end()), after);
  EXPECT_GT(after.size(), 10u);
  const auto events = lines_of(slurp(whole / "events.jsonl")), later = lines_of(slurp(continued / "events.jsonl"));
  ASSERT_LE(later.size(), events.size());
  EXPECT_TRUE(std::equal(later.begin(), later.end(), events.end() - static_cast<std::ptrdiff_t>(later.size())));
  std::size_t strictly_after = 0;
  for (const auto& e : events) strictly_after += json::parse(e)["t"].get<double>() > t_s + 1e-9 ? 1 : 0;
  EXPECT_GE(later.size(), strictly_after);
  for (const auto& e : later) EXPECT_GE(json::parse(e)["t"].get<double>(), t_s - 1e-9) << e;
  // The replay: the same frames from T on, bit for bit, and the same status.
  const ftasim::engine::ReplayReader a((whole / "replay.ftr").string()), b((continued / "replay.ftr").string());
  EXPECT_EQ(b.status(), a.status());
  std::size_t first = 0;
  while (first < a.frame_count() && a.frame_time_s(first) < t_s - 1e-9) ++first;
  ASSERT_EQ(b.frame_count(), a.frame_count() - first);
  const auto same = [](auto x, auto y) { return x.size() == y.size() && std::memcmp(x.data(), y.data(), x.size_bytes()) == 0; };
  for (std::size_t i = 0; i < b.frame_count(); ++i) {
    const auto fa = a.frame(first + i), fb = b.frame(i);
    ASSERT_EQ(fb.t_s, fa.t_s);
    ASSERT_TRUE(same(fa.module_pose, fb.module_pose) && same(fa.rotor_speed_rad_s, fb.rotor_speed_rad_s) &&
                same(fa.module_body, fb.module_body) && same(fa.rotor_flags, fb.rotor_flags))
        << "frame at " << fa.t_s << " s";
    ASSERT_TRUE(same(a.member_forces(first + i), b.member_forces(i))) << "member forces at " << fa.t_s << " s";
  }
  // The latch loads (outputs.latch_loads): every row from T on, the record at T included.
  ASSERT_EQ(fs::exists(continued / "latch_loads.csv"), fs::exists(whole / "latch_loads.csv"));
  if (!fs::exists(whole / "latch_loads.csv")) return;
  const auto loads = lines_of(slurp(whole / "latch_loads.csv")), loads_tail = lines_of(slurp(continued / "latch_loads.csv"));
  std::vector<std::string> loads_after(loads.begin() + 1, loads.end());
  std::erase_if(loads_after, [&](const std::string& r) { return time_of_row(r) < t_s - 1e-9; });
  EXPECT_EQ(std::vector<std::string>(loads_tail.begin() + 1, loads_tail.end()), loads_after);
  ASSERT_FALSE(loads_after.empty());
  EXPECT_NEAR(time_of_row(loads_after.front()), t_s, 1e-9) << "the record at T has its loads";
}

void expect_saved_and_continued(const std::string& scenario, const std::string& t, const std::string& threads = "1") {
  SCOPED_TRACE(scenario + " at " + t + " s");
  const fs::path d = scratch("state_" + fs::path(scenario).stem().string());
  const Result whole = run_ftasim("run " + scenario + " --threads " + threads + " --out " + (d / "whole").string());
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const fs::path state = d / "at.state";
  const Result saving = run_ftasim("run " + scenario + " --threads " + threads + " --out " + (d / "saving").string() +
                                   " --save-state-at " + t + " --state-out " + state.string());
  ASSERT_EQ(saving.exit_code, 0) << saving.err;
  EXPECT_NE(saving.out.find("state at " + t + " s in "), std::string::npos) << saving.out;
  // Saving changes nothing of the run's own outputs.
  for (const char* name : {"summary.json", "timeseries.csv", "events.jsonl", "replay.ftr"})
    EXPECT_EQ(slurp(d / "saving" / name), slurp(d / "whole" / name)) << name;
  const Result continued = run_ftasim("run " + scenario + " --threads " + threads + " --out " + (d / "continued").string() +
                                      " --from-state " + state.string());
  ASSERT_EQ(continued.exit_code, 0) << continued.err;
  EXPECT_NE(continued.out.find("continued from " + state.string() + " at " + t + " s"), std::string::npos) << continued.out;
  expect_continuation(d / "whole", d / "continued", std::stod(t));
  fs::remove_all(d);
}

TEST(StateFile, ContinuedMidCaptureAsTheWholeRun) { expect_saved_and_continued("scenarios/dock_level1.yaml", "5"); }

TEST(StateFile, ContinuedAfterMergesAsTheWholeRun) { expect_saved_and_continued("scenarios/dock_level2.yaml", "9.5", "2"); }

TEST(StateFile, ContinuedInTheLinksRepresentationAsTheWholeRun) {
  expect_saved_and_continued("scenarios/hover_level2_payload.yaml", "1.5");
}

// At the manoeuvre's peak: the record at T needs the state its step began with, and the
// summary's latch totals count the saved run's records once.
TEST(StateFile, LatchLoadsContinueAsTheWholeRun) { expect_saved_and_continued("scenarios/loads_level2_manoeuvre.yaml", "4.18"); }

TEST(StateFile, ContinuedWhileRestingOnTheGroundAsTheWholeRun) {
  expect_saved_and_continued("scenarios/takeoff_tour_landing.yaml", "0.5");
  expect_saved_and_continued("scenarios/takeoff_tour_landing.yaml", "36");
}

// One saved state; what every refusal below starts from.
struct Saved {
  fs::path dir, state;
  std::string bytes;
};
Saved save_dock_level1(const std::string& name) {
  Saved s;
  s.dir = scratch(name);
  s.state = s.dir / "at.state";
  const Result r = run_ftasim("run scenarios/dock_level1.yaml --out " + (s.dir / "saving").string() +
                              " --save-state-at 3 --state-out " + s.state.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  s.bytes = slurp(s.state);
  return s;
}

// Refused: exit 2, one line on stderr that names the file and says why, no output folder made.
void expect_refused(const fs::path& dir, const std::string& scenario, const fs::path& state, const std::string& why) {
  SCOPED_TRACE(why);
  const fs::path out = dir / "refused";
  const Result r = run_ftasim("run " + scenario + " --out " + out.string() + " --from-state " + state.string());
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("--from-state " + state.string() + ": "), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
}

void spit(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary) << bytes; }

TEST(StateFile, TruncatedDamagedOtherVersionAndNotAStateAreRefused) {
  const Saved s = save_dock_level1("state_refusals");
  ASSERT_GT(s.bytes.size(), 100u);
  const fs::path bad = s.dir / "bad.state";
  for (const std::size_t keep : {s.bytes.size() / 2, s.bytes.size() - 1, std::size_t{20}}) {
    spit(bad, s.bytes.substr(0, keep));
    expect_refused(s.dir, "scenarios/dock_level1.yaml", bad, "truncated");
  }
  for (const std::size_t at : {s.bytes.size() / 2, s.bytes.size() - 3, std::size_t{30}}) {
    std::string damaged = s.bytes;
    damaged[at] = static_cast<char>(damaged[at] ^ 0x10);
    spit(bad, damaged);
    expect_refused(s.dir, "scenarios/dock_level1.yaml", bad, "damaged");
  }
  // The format version, just after "FTASTATE": an older one (version 3 had no shards of the
  // Bullet world; version 2 no max_yaw_rate_deg_s; version 1 also held the allocators'
  // workspaces, which are not state) and a newer one.
  const auto version = std::to_string(ftasim::engine::kStateFormatVersion);
  for (const std::uint64_t v : {ftasim::engine::kStateFormatVersion - 1, ftasim::engine::kStateFormatVersion + 1}) {
    std::string other = s.bytes;
    other[8] = static_cast<char>(v);
    spit(bad, other);
    expect_refused(s.dir, "scenarios/dock_level1.yaml", bad,
                   "state format version " + std::to_string(v) + "; this ftasim reads version " + version);
  }
  spit(bad, "format: ftasim/1\n");
  expect_refused(s.dir, "scenarios/dock_level1.yaml", bad, "not an ftasim state file");
  expect_refused(s.dir, "scenarios/dock_level1.yaml", s.dir / "missing.state", "cannot open file");
  expect_refused(s.dir, "scenarios/dock_level1.yaml", s.dir, "is a folder");
  fs::remove_all(s.dir);
}

// A copy of dock_level1.yaml with one line replaced.
fs::path variant(const fs::path& dir, const std::string& from, const std::string& to) {
  std::string text = slurp(fs::path(FTASIM_SOURCE_DIR) / "scenarios/dock_level1.yaml");
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  const fs::path p = dir / ("variant_" + std::to_string(std::hash<std::string>{}(to)) + ".yaml");
  spit(p, text);
  return p;
}

TEST(StateFile, AScenarioThatDiffersIsRefusedButDurationAndSeedMayDiffer) {
  const Saved s = save_dock_level1("state_scenarios");
  expect_refused(s.dir, variant(s.dir, "sim:\n", "sim:\n  physics_rate_hz: 2000\n").string(), s.state, "whose sim differs");
  expect_refused(s.dir, variant(s.dir, "sim:\n", "docking:\n  pull: wrench\nsim:\n").string(), s.state,
                 "whose docking differs");
  expect_refused(s.dir, variant(s.dir, "sim:\n", "payloads:\n  - {name: probe, module: 0, vertex: p1, mass_kg: 0.01}\nsim:\n").string(),
                 s.state, "whose payloads differs");
  // A longer flight and another seed continue (the seed's streams are re-derived from it at T).
  const fs::path longer = variant(s.dir, "  duration_s: 26", "  duration_s: 30\n  seed: 7");
  const Result r = run_ftasim("run " + longer.string() + " --out " + (s.dir / "longer").string() + " --from-state " + s.state.string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(json::parse(slurp(s.dir / "longer" / "summary.json"))["duration_s"].get<double>(), 30.0);
  // Shorter than the state's time: nothing to continue.
  expect_refused(s.dir, variant(s.dir, "  duration_s: 26", "  duration_s: 2").string(), s.state,
                 "its time 3 s is not before sim.duration_s 2 s");
  fs::remove_all(s.dir);
}

TEST(StateFile, BadSaveFlagsAreRefusedBeforeTheRun) {
  const fs::path d = scratch("state_flags");
  const auto refused = [&](const std::string& flags, const std::string& why) {
    SCOPED_TRACE(flags);
    const Result r = run_ftasim("run scenarios/dock_level1.yaml --out " + (d / "out").string() + " " + flags);
    EXPECT_EQ(r.exit_code, 2) << r.out;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(why), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(d / "out"));
  };
  const std::string out = " --state-out " + (d / "s.state").string();
  refused("--save-state-at 3", "--save-state-at needs --state-out FILE");
  refused(out, "--state-out needs --save-state-at T");
  for (const char* t : {"-1", "abc", "nan", "inf", "0x10", ""})
    refused(std::string("--save-state-at '") + t + "'" + out, "expected a time in seconds, 0 or more");
  refused("--save-state-at 26" + out, "at or after the run's end (sim.duration_s 26 s)");
  refused("--save-state-at 3 --state-out " + (d / "no" / "s.state").string(), "its folder does not exist");
  refused("--save-state-at 3 --state-out " + d.string(), "is a folder, not a file");
  EXPECT_FALSE(fs::exists(d / "s.state"));
  fs::remove_all(d);
}

TEST(StateFile, ARunThatEndsBeforeTheTimeSavesNoState) {
  const fs::path d = scratch("state_crash");
  std::string text = slurp(fs::path(FTASIM_SOURCE_DIR) / "scenarios/one_of_four_crashes.yaml");
  text.replace(text.find("  duration_s: 8"), 15, "  duration_s: 8\n  stop_on_crash: true");
  spit(d / "crash.yaml", text);
  const Result r = run_ftasim("run " + (d / "crash.yaml").string() + " --out " + (d / "out").string() +
                              " --save-state-at 6 --state-out " + (d / "s.state").string());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_EQ(lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("before it: no state saved"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(d / "s.state"));
  EXPECT_TRUE(fs::exists(d / "out" / "summary.json"));  // the run's own outputs stand
  for (const auto& e : fs::directory_iterator(d)) EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  fs::remove_all(d);
}

TEST(StateFile, AnInterruptedRunLeavesNoStateFileNorItsTemporary) {
  const fs::path d = scratch("state_signal");
  spit(d / "long.yaml", "format: ftasim/1\nname: long\nsim: {duration_s: 200000, record_rate_hz: 10}\n");
  // The state is due long before the signal: it is held until the run's outputs are committed.
  Child child({"run", (d / "long.yaml").string(), "--out", (d / "out").string(), "--save-state-at", "0.5", "--state-out",
               (d / "s.state").string()},
              d);
  EXPECT_TRUE(eventually([&] { return !temporaries_in(d).empty() && fs::exists(d / "out"); })) << child.err();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  child.signal(SIGINT);
  child.wait();
  EXPECT_FALSE(fs::exists(d / "s.state"));
  EXPECT_TRUE(temporaries_in(d).empty());
  EXPECT_FALSE(fs::exists(d / "out"));
  fs::remove_all(d);
}

}  // namespace
