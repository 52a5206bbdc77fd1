// End-to-end tests of `ftasim replay info`: JSON and text summaries, bad and non-regular files, escaping.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/engine/replay_parts.h"
#include "tests/bound_socket.h"
#include "tests/tools/cli/run_ftasim.h"
#include <fcntl.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include "engine/replay_file.h"

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

using namespace ftasim::testing;

// A 1-assembly hovering for 25 frames at 50 Hz, with a fault and two merges, ending "crashed"
// (or with the given scenario name, status and type of the fault event).
fs::path write_replay(const fs::path& dir, const std::string& scenario = "cli-replay",
                      const std::string& status = "crashed", const std::string& fault = "fault",
                      bool field = false) {
  ftasim::engine::ReplayHeader h;
  if (field) {  // two obstacles and three planned paths
    h.obstacles.resize(2);
    h.obstacles[1].shape = ftasim::engine::ReplayObstacleShape::Cylinder;
    for (int b = 0; b < 3; ++b) h.planned_paths.push_back({b, {0.0, 0.5}, {{{0, 0, 1}}, {{1, 0, 1}}}});
  }
  h.scenario = scenario;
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
    if (i == 3) w.write_event(i / 50.0, {{"type", fault}, {"rotor", 5}});
    if (i == 10) w.write_event(i / 50.0, {{"type", "merge"}, {"into", 0}});
    if (i == 12) w.write_event(i / 50.0, {{"type", "merge"}, {"into", 0}});
  }
  w.finish(status);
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
  EXPECT_EQ(j["obstacles"], 0);
  EXPECT_EQ(j["planned_paths"], 0);
  EXPECT_EQ(j["status"], "crashed");
  EXPECT_EQ(j["file_size_bytes"], fs::file_size(path));
  EXPECT_EQ(j["format_version"], std::to_string(ftasim::engine::kReplayVersionMajor) + "." + std::to_string(ftasim::engine::kReplayVersionMinor));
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

TEST(ReplayCommand, InfoCountsTheObstaclesAndPlannedPaths) {
  const fs::path d = scratch("field");
  const fs::path path = write_replay(d, "cli-replay", "ok", "fault", true);
  const Result j = run_ftasim("replay info '" + path.string() + "' --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(json::parse(j.out)["obstacles"], 2);
  EXPECT_EQ(json::parse(j.out)["planned_paths"], 3);
  const Result text = run_ftasim("replay info '" + path.string() + "'");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  for (const char* s : {"obstacles     2\n", "planned paths 3\n"})
    EXPECT_NE(text.out.find(s), std::string::npos) << "missing '" << s << "' in\n" << text.out;
  fs::remove_all(d);
}

TEST(ReplayCommand, InfoSaysWhetherItHoldsMemberForcesAndTheLargest) {
  const fs::path d = scratch("forces");
  // Without: "no", and null for the largest.
  const fs::path without = write_replay(d);
  Result j = run_ftasim("replay info '" + without.string() + "' --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(json::parse(j.out)["member_forces"], false);
  EXPECT_TRUE(json::parse(j.out)["member_force_max_abs_N"].is_null());
  Result text = run_ftasim("replay info '" + without.string() + "'");
  EXPECT_NE(text.out.find("member forces no\n"), std::string::npos) << text.out;
  // With: one module's members up to -1234.5 N in the second of three frames, NaN and an
  // infinity left out; then a replay whose forces are all NaN.
  ftasim::engine::ReplayHeader h;
  h.modules = 2;
  h.duration_s = 1.0;
  h.member_forces = true;
  for (const bool finite : {true, false}) {
    const fs::path path = d / (finite ? "with.ftr" : "nan.ftr");
    {
      ftasim::engine::ReplayWriter w(path.string(), h);
      std::vector<double> pose(14, 0.0), speed(8, 0.0);
      pose[3] = pose[10] = 1.0;
      for (int i = 0; i < 3; ++i) {
        w.write_frame(i / 50.0, pose, std::vector<std::uint16_t>{0, 1}, speed, std::vector<std::uint8_t>(8, 0));
        std::vector<float> f(48, NAN);
        if (finite) {
          for (int k = 0; k < 24; ++k) f[static_cast<std::size_t>(k)] = static_cast<float>(k * (i + 1));
          if (i == 1) f[3] = -1234.5f;
          f[4] = INFINITY;
        }
        w.write_member_forces(f);
      }
      w.finish("ok");
    }
    j = run_ftasim("replay info '" + path.string() + "' --json");
    ASSERT_EQ(j.exit_code, 0) << j.err;
    EXPECT_EQ(json::parse(j.out)["member_forces"], true);
    text = run_ftasim("replay info '" + path.string() + "'");
    ASSERT_EQ(text.exit_code, 0) << text.err;
    if (finite) {
      EXPECT_EQ(json::parse(j.out)["member_force_max_abs_N"], 1234.5);
      EXPECT_NE(text.out.find("member forces yes, largest |force| 1234.5 N\n"), std::string::npos) << text.out;
    } else {
      EXPECT_TRUE(json::parse(j.out)["member_force_max_abs_N"].is_null());
      EXPECT_NE(text.out.find("member forces yes, none finite\n"), std::string::npos) << text.out;
    }
  }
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

// Runs `ftasim replay info PATH [--json]` as a child process, killed if it has not ended within
// 5 s: a command that blocks (on a FIFO's open, say) fails the test instead of hanging it.
struct TimedResult {
  bool ended = false;
  int exit_code = -1;
  std::string err;
};

TimedResult replay_info_within_seconds(const std::string& path, bool json_output = false) {
  const fs::path err_file = fs::temp_directory_path() / ("ftasim_cli_timed_stderr_" + std::to_string(::getpid()));
  const pid_t child = ::fork();
  if (child == 0) {
    const int err = ::open(err_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0600);
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(err, 2);
    ::dup2(null, 1);
    if (json_output)
      ::execl(FTASIM_BINARY, FTASIM_BINARY, "replay", "info", path.c_str(), "--json", nullptr);
    else
      ::execl(FTASIM_BINARY, FTASIM_BINARY, "replay", "info", path.c_str(), nullptr);
    ::_exit(127);
  }
  TimedResult r;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(5);
  int status = 0;
  while (std::chrono::steady_clock::now() < deadline) {
    if (::waitpid(child, &status, WNOHANG) == child) {
      r.ended = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!r.ended) {
    ::kill(child, SIGKILL);  // the child started here, by its id
    ::waitpid(child, &status, 0);
  }
  r.exit_code = r.ended && WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = slurp(err_file);
  fs::remove(err_file);
  return r;
}

TEST(ReplayCommand, FilesThatAreNotRegularAreRefusedAtOnce) {
  const fs::path d = scratch("special");
  const std::string fifo = (d / "pipe.ftr").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  const std::string socket_path = (d / "sock.ftr").string();
  const ftasim::testing::BoundSocket socket(socket_path);
  ASSERT_TRUE(socket.ok());
  const std::vector<std::pair<std::string, std::string>> cases = {
      {fifo, "is a FIFO, not a regular file"},
      {"/dev/zero", "is a character device, not a regular file"},
      {"/dev/null", "is a character device, not a regular file"},
      {d.string(), "is a folder, not a file"},
      {socket_path, "is a socket, not a regular file"},
  };
  for (const auto& [path, problem] : cases) {
    for (const bool json_output : {false, true}) {
      const TimedResult r = replay_info_within_seconds(path, json_output);
      ASSERT_TRUE(r.ended) << "replay info " << path << " did not return within 5 s";
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_EQ(r.err, "ftasim: " + path + ": " + problem + "\n");
    }
  }
  fs::remove_all(d);
}

TEST(ReplayCommand, ABadHeaderFieldIsOneLineNamingTheFieldAndItsValue) {
  const fs::path d = scratch("field");
  ftasim::testing::ReplayParts parts = ftasim::testing::ReplayParts::of(slurp(write_replay(d)));
  json h = parts.header();
  h["record_rate_hz"] = -50;
  h["modules"] = 1ull << 62;  // checked before the rate: the first bad field is the one reported
  parts.set_header(h);
  const fs::path bad = d / "rate.ftr";
  std::ofstream(bad, std::ios::binary) << parts.bytes();
  for (const char* flag : {"", " --json"}) {
    const Result r = run_ftasim("replay info '" + bad.string() + "'" + flag);
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(r.err, "ftasim: " + bad.string() +
                         ": damaged: header field \"modules\" is 4611686018427387904: "
                         "expected an integer 1..4096\n");
  }
  h["modules"] = 4;
  parts.set_header(h);
  std::ofstream(bad, std::ios::binary | std::ios::trunc) << parts.bytes();
  EXPECT_EQ(
      run_ftasim("replay info '" + bad.string() + "'").err,
      "ftasim: " + bad.string() + ": damaged: header field \"record_rate_hz\" is -50: expected a positive number\n");
  fs::remove_all(d);
}

TEST(ReplayCommand, StringsThatAreNotUtf8AreDamageNotACrash) {
  const fs::path d = scratch("utf8");
  const std::string bytes = slurp(write_replay(d));
  ftasim::testing::ReplayParts status = ftasim::testing::ReplayParts::of(bytes);
  status.status = "crash\xff";
  ftasim::testing::ReplayParts name = ftasim::testing::ReplayParts::of(bytes);
  std::string& header = name.records[0].payload;
  header[header.find("cli-replay") + 3] = '\xc0';
  ftasim::testing::ReplayParts event = ftasim::testing::ReplayParts::of(bytes);
  std::string& merge = event.records[event.event_record(1)].payload;
  merge[merge.find("merge") + 1] = '\xfe';
  const std::vector<std::pair<std::string, std::string>> cases = {
      {status.bytes(), "has a final status that is not UTF-8 text: byte 5 of it is 0xff"},
      {name.bytes(), "damaged: the header (record at byte 16) is not UTF-8 text"},
      {event.bytes(), "damaged: event 1 (record at byte "},
  };
  for (const auto& [file, problem] : cases) {
    const fs::path bad = d / "bad.ftr";
    std::ofstream(bad, std::ios::binary | std::ios::trunc) << file;
    for (const char* flag : {" --json", ""}) {
      const Result r = run_ftasim("replay info '" + bad.string() + "'" + flag);
      EXPECT_EQ(r.exit_code, 2) << r.err;
      EXPECT_TRUE(r.out.empty()) << r.out;
      EXPECT_EQ(lines(r.err), 1) << r.err;
      EXPECT_EQ(r.err.rfind("ftasim: " + bad.string() + ": damaged: ", 0), 0u) << r.err;
      EXPECT_NE(r.err.find(problem), std::string::npos) << r.err;
      EXPECT_EQ(r.err.find("json.exception"), std::string::npos) << r.err;
    }
  }
  fs::remove_all(d);
}

// What a terminal must not receive raw: ESC, BEL, DEL, and the C1 control CSI (U+009B).
bool holds_control_bytes(const std::string& s) {
  for (std::size_t i = 0; i < s.size(); ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if ((c < 0x20 && c != '\n') || c == 0x7f) return true;
    if (c == 0xc2 && i + 1 < s.size() && static_cast<unsigned char>(s[i + 1]) < 0xa0) return true;
  }
  return false;
}

TEST(ReplayCommand, EveryStringIsPrintedEscaped) {
  const fs::path d = scratch("escape") / "\x1b[1mbold\x1b[0m";
  fs::create_directories(d);
  const std::string name = "\x1b[31mred\x1b[0m\x7f\u009b2J", status = "\x1b]0;title\x07", fault = "fa\x1b[2Jult";
  const fs::path path = write_replay(d, name, status, fault);
  const Result text = run_ftasim("replay info '" + path.string() + "'");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_FALSE(holds_control_bytes(text.out)) << text.out;
  for (const char* s : {"\\x1b[1mbold\\x1b[0m", "scenario      \\x1b[31mred\\x1b[0m\\x7f\\u009b2J\n",
                        "status        \\x1b]0;title\\x07\n", "fa\\x1b[2Jult 1"})
    EXPECT_NE(text.out.find(s), std::string::npos) << "missing '" << s << "' in\n" << text.out;
  const Result j = run_ftasim("replay info '" + path.string() + "' --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_TRUE(std::all_of(j.out.begin(), j.out.end(), [](char c) { return c == '\n' || (c >= 0x20 && c < 0x7f); }))
      << "printable ASCII only: " << j.out;
  const json back = json::parse(j.out);  // escaped, yet the same strings
  EXPECT_EQ(back["scenario"], name);
  EXPECT_EQ(back["status"], status);
  EXPECT_EQ(back["events_by_type"][fault], 1);
  EXPECT_EQ(back["file"], path.string());
  // A bad file of such a name: the error line is escaped too.
  const fs::path cut = d / "cut\x1b[31m.ftr";
  std::ofstream(cut, std::ios::binary) << slurp(path).substr(0, 100);
  const Result bad = run_ftasim("replay info '" + cut.string() + "'");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_FALSE(holds_control_bytes(bad.err)) << bad.err;
  EXPECT_NE(bad.err.find("cut\\x1b[31m.ftr: truncated"), std::string::npos) << bad.err;
  fs::remove_all(d.parent_path());
}

TEST(ReplayCommand, AFileNameThatIsNotUtf8IsShownNotThrown) {
  const fs::path d = scratch("latin1");
  const fs::path path = d / "vol\xe9.ftr";  // Latin-1
  fs::rename(write_replay(d), path);
  const Result j = run_ftasim("replay info '" + path.string() + "' --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_TRUE(j.err.empty()) << j.err;
  EXPECT_EQ(json::parse(j.out)["file"], (d / "vol\xef\xbf\xbd.ftr").string());  // U+FFFD for the byte
  const Result text = run_ftasim("replay info '" + path.string() + "'");
  ASSERT_EQ(text.exit_code, 0) << text.err;
  EXPECT_NE(text.out.find("vol\\xe9.ftr"), std::string::npos) << text.out;
  fs::remove_all(d);
}

TEST(ReplayCommand, ReplayNeedsAVerbAndAFile) {
  EXPECT_EQ(run_ftasim("replay").exit_code, 2);
  EXPECT_EQ(run_ftasim("replay info").exit_code, 2);
}

}  // namespace
