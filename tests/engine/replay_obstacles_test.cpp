// Tests of the replay header's minor-2 keys, obstacles and planned paths: round trip, older files without them, refusals naming the key.
#include "engine/replay_file.h"

#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <limits>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "tests/engine/replay_parts.h"
#include "tests/scratch_folder.h"

namespace {

namespace fs = std::filesystem;
using ftasim::engine::ReplayError;
using ftasim::engine::ReplayHeader;
using ftasim::engine::ReplayObstacle;
using ftasim::engine::ReplayObstacleShape;
using ftasim::engine::ReplayPlannedPath;
using ftasim::engine::ReplayProblem;
using ftasim::engine::ReplayReader;
using ftasim::engine::ReplayWriter;
using ftasim::testing::ReplayParts;
using nlohmann::json;

// A fresh folder for the running test.
fs::path scratch() {
  return ftasim::testing::scratch_folder("obstacles", ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

std::string slurp(const fs::path& p) { return ftasim::testing::file_contents(p); }

void spit(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes; }

// A level-1 field (4 modules) with a turned box, a cylinder and the planned paths of bodies 2 and 0.
ReplayHeader field_header() {
  ReplayHeader h;
  h.scenario = "obstacles-test";
  h.level = 1;
  h.modules = 4;
  h.duration_s = 0.1;
  ReplayObstacle box;
  box.centre_m = {2.5, -1.25, 0.75};
  box.size_m = {1.0, 0.4, 1.5};
  box.yaw_deg = 30.0;
  ReplayObstacle pillar;
  pillar.shape = ReplayObstacleShape::Cylinder;
  pillar.centre_m = {-3.0, 1.0, 2.0};
  pillar.radius_m = 0.35;
  pillar.height_m = 4.0;
  h.obstacles = {box, pillar};
  h.planned_paths = {{2, {0.0, 0.1, 0.2, 0.25}, {{{0, 0, 1}}, {{0.1, 0, 1.05}}, {{0.3, 0.1, 1.1}}, {{0.4, 0.1, 1.1}}}},
                     {0, {0.5}, {{{-1e-6, 123456.789012, 1}}}}};
  return h;
}

// Writes `h` with three frames and no events.
void write(const fs::path& path, const ReplayHeader& h) {
  ReplayWriter w(path.string(), h);
  const auto m = static_cast<std::size_t>(h.modules);
  std::vector<double> pose(7 * m, 0.0), speed(4 * m, 1000.0);
  for (std::size_t k = 0; k < m; ++k) pose[7 * k + 3] = 1.0;
  std::vector<std::uint16_t> body(m, 0);
  std::vector<std::uint8_t> flags(4 * m, 0);
  for (int i = 0; i < 3; ++i) w.write_frame(i / 50.0, pose, body, speed, flags);
  w.finish("ok");
}

// Opens `bytes` as a file, expecting it damaged, with one line naming the file; its message after the name.
std::string refusal(const fs::path& dir, const std::string& bytes) {
  const fs::path p = dir / "bad.ftr";
  spit(p, bytes);
  try {
    ReplayReader r(p.string());
  } catch (const ReplayError& e) {
    const std::string what = e.what();
    EXPECT_EQ(static_cast<int>(e.problem()), static_cast<int>(ReplayProblem::Damaged)) << what;
    EXPECT_EQ(what.rfind(p.string() + ": ", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what.substr(p.string().size() + 2);
  }
  ADD_FAILURE() << "the reader accepted it";
  return "";
}

// Minor 2 added them; a later minor (3: member forces) writes them as minor 2 did.
TEST(ReplayObstacles, TheWrittenMinorVersionIsTwoOrLater) {
  EXPECT_GE(ftasim::engine::kReplayVersionMinor, 2);
  const fs::path d = scratch();
  write(d / "field.ftr", field_header());
  const std::string bytes = slurp(d / "field.ftr");
  const ReplayParts parts = ReplayParts::of(bytes);
  EXPECT_EQ(parts.minor, ftasim::engine::kReplayVersionMinor);
  EXPECT_EQ(parts.header()["version"], json::array({1, ftasim::engine::kReplayVersionMinor}));
  EXPECT_EQ(parts.header()["obstacles"].size(), 2u);
  fs::remove_all(d);
}

TEST(ReplayObstacles, ObstaclesAndPathsComeBackAsWritten) {
  const fs::path d = scratch();
  const ReplayHeader h = field_header();
  write(d / "field.ftr", h);
  const ReplayReader r((d / "field.ftr").string());
  EXPECT_EQ(r.header(), h);  // every number exactly, the paths in the order written
  ASSERT_EQ(r.header().obstacles.size(), 2u);
  EXPECT_EQ(r.header().obstacles[1].shape, ReplayObstacleShape::Cylinder);
  ASSERT_EQ(r.header().planned_paths.size(), 2u);
  EXPECT_EQ(r.header().planned_paths[0].body, 2);
  EXPECT_EQ(r.header().planned_paths[1].points_m[0][1], 123456.789012);

  // Each shape stores its own keys only, and the writer always writes both arrays.
  const json j = ReplayParts::of(slurp(d / "field.ftr")).header();
  EXPECT_EQ(j["obstacles"][0], json::parse(R"({"shape":"box","centre_m":[2.5,-1.25,0.75],"size_m":[1.0,0.4,1.5],"yaw_deg":30.0})"));
  EXPECT_EQ(j["obstacles"][1], json::parse(R"({"shape":"cylinder","centre_m":[-3.0,1.0,2.0],"radius_m":0.35,"height_m":4.0})"));
  EXPECT_EQ(j["planned_paths"][0]["t_s"], json::parse("[0.0,0.1,0.2,0.25]"));
  ReplayHeader bare = h;
  bare.obstacles.clear();
  bare.planned_paths.clear();
  write(d / "bare.ftr", bare);
  const json b = ReplayParts::of(slurp(d / "bare.ftr")).header();
  EXPECT_EQ(b["obstacles"], json::array());
  EXPECT_EQ(b["planned_paths"], json::array());
  fs::remove_all(d);
}

TEST(ReplayObstacles, AMinorOneReplayWithoutThemReadsWithNone) {
  const fs::path d = scratch();
  write(d / "field.ftr", field_header());
  ReplayParts parts = ReplayParts::of(slurp(d / "field.ftr"));
  // As a minor-1 writer wrote it: neither key, version [1, 1] in the preamble and the header.
  json h = parts.header();
  h.erase("obstacles");
  h.erase("planned_paths");
  h["version"] = {1, 1};
  parts.set_header(h);
  parts.minor = 1;
  spit(d / "old.ftr", parts.bytes());
  const ReplayReader r((d / "old.ftr").string());
  EXPECT_EQ(r.version_minor(), 1);
  EXPECT_FALSE(r.has_member_forces());
  EXPECT_TRUE(r.header().obstacles.empty());
  EXPECT_TRUE(r.header().planned_paths.empty());
  EXPECT_EQ(r.frame_count(), 3u);
  // And the same file with them at minor 1 reads them too: a reader goes by the keys, not the version.
  h = ReplayParts::of(slurp(d / "field.ftr")).header();
  h["version"] = {1, 1};
  parts.set_header(h);
  spit(d / "old_with.ftr", parts.bytes());
  EXPECT_EQ(ReplayReader((d / "old_with.ftr").string()).header().obstacles.size(), 2u);
  fs::remove_all(d);
}

TEST(ReplayObstacles, EachBadValueIsRefusedWithItsKeyNamed) {
  const fs::path d = scratch();
  write(d / "field.ftr", field_header());
  const ReplayParts parts = ReplayParts::of(slurp(d / "field.ftr"));
  const auto removed = std::optional<json>();  // the key or element taken out
  const std::vector<std::tuple<std::string, std::optional<json>, std::string>> cases = {
      {"/obstacles", json::object(), "field \"obstacles\" is {}: expected an array of obstacles"},
      {"/obstacles/0", 5, "field \"obstacles[0]\" is 5: expected an object"},
      {"/obstacles/0/shape", "cone", "field \"obstacles[0].shape\" is \"cone\": expected \"box\" or \"cylinder\""},
      {"/obstacles/1/shape", removed, "field \"obstacles[1].shape\" is missing"},
      {"/obstacles/0/centre_m", json::array({1, 2}),
       "field \"obstacles[0].centre_m\" is [1,2]: expected [x, y, z]: three finite numbers"},
      {"/obstacles/1/centre_m/2", "up", "field \"obstacles[1].centre_m[2]\" is \"up\": expected a finite number"},
      {"/obstacles/0/size_m/2", 0, "field \"obstacles[0].size_m[2]\" is 0: expected a positive number"},
      {"/obstacles/0/size_m/0", -1.0, "field \"obstacles[0].size_m[0]\" is -1.0: expected a positive number"},
      {"/obstacles/0/size_m", removed, "field \"obstacles[0].size_m\" is missing"},
      {"/obstacles/0/yaw_deg", "north", "field \"obstacles[0].yaw_deg\" is \"north\": expected a finite number"},
      {"/obstacles/1/radius_m", 0.0, "field \"obstacles[1].radius_m\" is 0.0: expected a positive number"},
      {"/obstacles/1/height_m", -4, "field \"obstacles[1].height_m\" is -4: expected a positive number"},
      {"/obstacles/1/height_m", removed, "field \"obstacles[1].height_m\" is missing"},
      {"/planned_paths", 3, "field \"planned_paths\" is 3: expected an array of planned paths"},
      {"/planned_paths/1", json::array(), "field \"planned_paths[1]\" is []: expected an object"},
      {"/planned_paths/0/body", 4,
       "field \"planned_paths[0].body\" is 4: expected an integer 0..3 (an initial body's id: at most one per module of the 4)"},
      {"/planned_paths/0/body", 1.0, "field \"planned_paths[0].body\" is 1.0: expected an integer 0..3"},
      {"/planned_paths/1/body", 2,
       "field \"planned_paths[1].body\" is 2: expected a body without a path before it (planned_paths[0] is body 2's)"},
      {"/planned_paths/1/body", removed, "field \"planned_paths[1].body\" is missing"},
      {"/planned_paths/0/t_s", json::array(), "field \"planned_paths[0].t_s\" is []: expected a non-empty array of times [s]"},
      {"/planned_paths/0/t_s/2", 0.1, "field \"planned_paths[0].t_s[2]\" is 0.1: expected a time after t_s[1] (0.1 s)"},
      {"/planned_paths/0/t_s/1", -0.1, "field \"planned_paths[0].t_s[1]\" is -0.1: expected a finite time of at least 0 s"},
      {"/planned_paths/0/t_s/3", "late", "field \"planned_paths[0].t_s[3]\" is \"late\": expected a finite time of at least 0 s"},
      {"/planned_paths/0/t_s", removed, "field \"planned_paths[0].t_s\" is missing"},
      {"/planned_paths/0/points_m", json::parse("[[0,0,1],[0,0,1],[0,0,1]]"),
       "field \"planned_paths[0].points_m\" is [[0,0,1],[0,0,1],[0,0,1]]: expected 4 points [x, y, z], one per time of t_s"},
      {"/planned_paths/0/points_m/3", json::array({0.4, 0.1}),
       "field \"planned_paths[0].points_m[3]\" is [0.4,0.1]: expected [x, y, z]: three finite numbers"},
      {"/planned_paths/0/points_m/1/0", removed,
       "field \"planned_paths[0].points_m[1]\" is [0.0,1.05]: expected [x, y, z]: three finite numbers"},
      {"/planned_paths/0/points_m/2/1", "x", "field \"planned_paths[0].points_m[2][1]\" is \"x\": expected a finite number"},
      {"/planned_paths/1/points_m", removed, "field \"planned_paths[1].points_m\" is missing"},
  };
  for (const auto& [field, value, message] : cases) {
    json h = parts.header();
    const json::json_pointer at(field);
    if (value) {
      h[at] = *value;
    } else {
      json& parent = h.at(at.parent_pointer());
      if (parent.is_array())
        parent.erase(static_cast<std::size_t>(std::stoul(at.back())));
      else
        parent.erase(at.back());
    }
    ReplayParts bad = parts;
    bad.set_header(h);
    const std::string what = refusal(d, bad.bytes());
    EXPECT_EQ(what.rfind("damaged: header " + message, 0), 0u) << field << ": " << what;
  }
  fs::remove_all(d);
}

TEST(ReplayObstacles, TheWriterRefusesWhatTheReaderWould) {
  const fs::path d = scratch();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const std::vector<std::pair<std::function<void(ReplayHeader&)>, std::string>> cases = {
      {[](ReplayHeader& h) { h.obstacles[0].size_m[1] = 0.0; }, "field \"obstacles[0].size_m[1]\" is 0.0: expected a positive number"},
      {[&](ReplayHeader& h) { h.obstacles[1].centre_m[0] = nan; }, "field \"obstacles[1].centre_m[0]\" is nan: expected a finite number"},
      {[](ReplayHeader& h) { h.obstacles[1].radius_m = -0.5; }, "field \"obstacles[1].radius_m\" is -0.5: expected a positive number"},
      {[&](ReplayHeader& h) { h.obstacles[0].yaw_deg = nan; }, "field \"obstacles[0].yaw_deg\" is nan: expected a finite number"},
      {[](ReplayHeader& h) { h.planned_paths[1].body = 2; }, "field \"planned_paths[1].body\" is 2: expected a body without a path before it"},
      {[](ReplayHeader& h) { h.planned_paths[0].points_m.pop_back(); }, "field \"planned_paths[0].points_m\" is"},
      {[](ReplayHeader& h) { h.planned_paths[0].t_s[3] = 0.2; }, "field \"planned_paths[0].t_s[3]\" is 0.2: expected a time after t_s[2] (0.2 s)"},
      {[&](ReplayHeader& h) { h.planned_paths[0].points_m[1][2] = nan; },
       "field \"planned_paths[0].points_m[1][2]\" is nan: expected a finite number"},
      {[](ReplayHeader& h) { h.planned_paths[1].t_s.clear(), h.planned_paths[1].points_m.clear(); },
       "field \"planned_paths[1].t_s\" is []: expected a non-empty array of times [s]"},
  };
  for (const auto& [change, message] : cases) {
    ReplayHeader h = field_header();
    change(h);
    try {
      ReplayWriter w((d / "x.ftr").string(), h);
      ADD_FAILURE() << "the writer accepted it: " << message;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()).rfind("replay header: " + message, 0), 0u) << e.what();
    }
    EXPECT_FALSE(fs::exists(d / "x.ftr"));
  }
  fs::remove_all(d);
}

}  // namespace
