// End-to-end tests of `ftasim replay info`: its JSON on a replay written here, and bad replay files.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/tools/cli/run_ftasim.h"
#include <sys/wait.h>
#include <unistd.h>

#include "engine/replay_file.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using namespace ftasim::testing;

// A 1-assembly hovering for 25 frames at 50 Hz, with a fault and two merges, ending "crashed".
fs::path write_replay(const fs::path& dir) {
  ftasim::engine::ReplayHeader h;
  h.scenario = "cli-replay";
  h.seed = 42;
  h.level = 1;
  h.modules = 4;
  h.record_rate_hz = 50.0;
  h.duration_s = 1.0;
  const fs::path path = dir / "run.ftr";
  ftasim::engine::ReplayWriter w(path.string(), h);
  std::vector<double> pose(7 * 4, 0.0), speed(16, 1500.0);
  std::vector<std::uint16_t> body = {0, 1, 2, 3};
  std::vector<std::uint8_t> flags(16, 0);
  for (int i = 0; i < 25; ++i) {
    for (int m = 0; m < 4; ++m) pose[7 * m + 2] = 1.0 + 0.01 * i, pose[7 * m + 3] = 1.0;
    w.write_frame(i / 50.0, pose, body, speed, flags);
    if (i == 3) w.write_event(i / 50.0, {{"type", "fault"}, {"rotor", 5}});
    if (i == 10) w.write_event(i / 50.0, {{"type", "merge"}, {"into", 0}});
    if (i == 12) w.write_event(i / 50.0, {{"type", "merge"}, {"into", 0}});
  }
  w.finish("crashed");
  return path;
}

TEST(ReplayCommand, InfoJsonCountsWhatTheFileHolds) {
  const fs::path d = scratch("info");
  const fs::path path = write_replay(d);
  const Result r = run_ftasim("replay info '" + path.string() + "' --json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);  // the whole of stdout is one JSON object
  ASSERT_TRUE(j.is_object());
  EXPECT_EQ(j["file"], path.string());
  EXPECT_EQ(j["scenario"], "cli-replay");
  EXPECT_EQ(j["seed"], 42);
  EXPECT_EQ(j["level"], 1);
  EXPECT_EQ(j["modules"], 4);
  EXPECT_EQ(j["rotors"], 16);
  EXPECT_EQ(j["frames"], 25);
  EXPECT_EQ(j["record_rate_hz"], 50.0);
  EXPECT_EQ(j["duration_s"], 24 / 50.0);
  EXPECT_EQ(j["scenario_duration_s"], 1.0);
  EXPECT_EQ(j["events"], 3);
  EXPECT_EQ(j["events_by_type"], json({{"fault", 1}, {"merge", 2}}));
  EXPECT_EQ(j["status"], "crashed");
  EXPECT_EQ(j["file_size_bytes"], fs::file_size(path));
  EXPECT_EQ(j["format_version"], "1.0");
  EXPECT_TRUE(r.err.empty()) << r.err;
  fs::remove_all(d);
}

TEST(ReplayCommand, InfoPrintsASummary) {
  const fs::path d = scratch("text");
  const fs::path path = write_replay(d);
  const Result r = run_ftasim("replay info '" + path.string() + "'");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* s : {"cli-replay", "rotors        16", "frames        25", "50 Hz", "merge 2", "fault 1", "crashed"})
    EXPECT_NE(r.out.find(s), std::string::npos) << "missing '" << s << "' in\n" << r.out;
  fs::remove_all(d);
}

TEST(ReplayCommand, BadFilesExitTwoWithOneLineNamingTheFile) {
  const fs::path d = scratch("bad");
  const std::string bytes = slurp(write_replay(d));
  const auto check = [&](const fs::path& p, const std::string& problem) {
    const Result r = run_ftasim("replay info '" + p.string() + "' --json");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(lines(r.err), 1) << r.err;
    EXPECT_NE(r.err.find(p.string()), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(problem), std::string::npos) << r.err;
  };
  std::ofstream(d / "cut.ftr", std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  check(d / "cut.ftr", "truncated");
  std::string flipped = bytes;
  flipped[bytes.size() / 3] ^= 0x40;
  std::ofstream(d / "flipped.ftr", std::ios::binary) << flipped;
  check(d / "flipped.ftr", "damaged");
  std::ofstream(d / "notes.txt") << "not a replay\n";
  check(d / "notes.txt", "not an ftasim replay");
  check(d / "missing.ftr", "cannot open");
  fs::remove_all(d);
}

TEST(ReplayCommand, ReplayNeedsAVerbAndAFile) {
  EXPECT_EQ(run_ftasim("replay").exit_code, 2);
  EXPECT_EQ(run_ftasim("replay info").exit_code, 2);
}

}  // namespace
