// Tests of the replay's minor-3 member forces: the header key, LOAD records after every frame, their round trip bit for bit, the writer's refusals and each way the reader finds them wrong.
#include "engine/replay_file.h"

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "tests/engine/replay_parts.h"
#include "tests/scratch_folder.h"

namespace {

namespace fs = std::filesystem;
using ftasim::engine::kMembersPerModule;
using ftasim::engine::ReplayError;
using ftasim::engine::ReplayHeader;
using ftasim::engine::ReplayProblem;
using ftasim::engine::ReplayReader;
using ftasim::engine::ReplayWriter;
using ftasim::testing::ReplayParts;
using nlohmann::json;

constexpr int kModules = 4;
constexpr int kFrames = 4;
constexpr std::size_t kForces = kMembersPerModule * kModules;

fs::path scratch() {
  return ftasim::testing::scratch_folder("member_forces", ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

std::string slurp(const fs::path& p) { return ftasim::testing::file_contents(p); }

void spit(const fs::path& p, const std::string& bytes) { std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes; }

ReplayHeader forces_header(bool member_forces = true) {
  ReplayHeader h;
  h.scenario = "member-forces-test";
  h.level = 1;
  h.modules = kModules;
  h.duration_s = 0.1;
  h.member_forces = member_forces;
  return h;
}

// Frame i's forces: member k of module m carries (k - 11.5) (m + 1) (i + 1) N, so that both
// signs and every magnitude differ; module 3 is free (NaN) in odd frames, and frame 2 holds a
// NaN with a payload of its own, -0, an infinity and the largest float.
std::vector<float> forces_of(int i) {
  std::vector<float> f(kForces);
  for (int m = 0; m < kModules; ++m)
    for (int k = 0; k < kMembersPerModule; ++k)
      f[static_cast<std::size_t>(kMembersPerModule * m + k)] = static_cast<float>((k - 11.5) * (m + 1) * (i + 1));
  if (i % 2 == 1)
    for (int k = 0; k < kMembersPerModule; ++k) f[static_cast<std::size_t>(kMembersPerModule * 3 + k)] = NAN;
  if (i == 2) {
    f[0] = std::bit_cast<float>(0x7fc0beefu);
    f[1] = -0.0f;
    f[2] = std::numeric_limits<float>::infinity();
    f[3] = -std::numeric_limits<float>::max();
  }
  return f;
}

// kFrames frames, each with its forces when the header has them, events between some.
void write(const fs::path& path, const ReplayHeader& h) {
  ReplayWriter w(path.string(), h);
  std::vector<double> pose(7 * kModules, 0.0), speed(4 * kModules, 1000.0);
  for (int k = 0; k < kModules; ++k) pose[7 * k + 3] = 1.0;
  const std::vector<std::uint16_t> body = {0, 0, 0, 1};
  const std::vector<std::uint8_t> flags(4 * kModules, 0);
  w.write_event(0.0, {{"type", "start"}});
  for (int i = 0; i < kFrames; ++i) {
    w.write_frame(i / 50.0, pose, body, speed, flags);
    if (h.member_forces) w.write_member_forces(forces_of(i));
    if (i == 1) w.write_event(i / 50.0, {{"type", "merge"}, {"bodies", {0, 1}}, {"into", 2}});
  }
  w.finish("ok");
}

std::uint32_t bits(float f) { return std::bit_cast<std::uint32_t>(f); }

// Opens `bytes` as a file, expecting it damaged, with one line naming the file; its message after the name.
std::string refusal(const fs::path& dir, const std::string& bytes, ReplayProblem problem = ReplayProblem::Damaged) {
  const fs::path p = dir / "bad.ftr";
  spit(p, bytes);
  try {
    ReplayReader r(p.string());
  } catch (const ReplayError& e) {
    const std::string what = e.what();
    EXPECT_EQ(static_cast<int>(e.problem()), static_cast<int>(problem)) << what;
    EXPECT_EQ(what.rfind(p.string() + ": ", 0), 0u) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
    return what.substr(p.string().size() + 2);
  }
  ADD_FAILURE() << "the reader accepted it";
  return "";
}

TEST(ReplayMemberForces, TheWrittenMinorVersionIsThreeAndTheKeyOnlyWhenTrue) {
  EXPECT_EQ(ftasim::engine::kReplayVersionMinor, 3);
  const fs::path d = scratch();
  write(d / "with.ftr", forces_header(true));
  write(d / "without.ftr", forces_header(false));
  const ReplayParts with = ReplayParts::of(slurp(d / "with.ftr"));
  EXPECT_EQ(with.minor, 3);
  EXPECT_EQ(with.header()["version"], json::array({1, 3}));
  EXPECT_EQ(with.header()["member_forces"], true);
  const ReplayParts without = ReplayParts::of(slurp(d / "without.ftr"));
  EXPECT_EQ(without.minor, 3);
  EXPECT_FALSE(without.header().contains("member_forces"));
  // Each frame is followed by its LOAD record, numbered as the frame, of 96 bytes a module; none without the key.
  std::vector<std::string> tags;
  for (const auto& r : with.records) tags.push_back(r.tag);
  EXPECT_EQ(tags, (std::vector<std::string>{"HEAD", "EVNT", "FRAM", "LOAD", "FRAM", "LOAD", "EVNT", "FRAM", "LOAD",
                                            "FRAM", "LOAD"}));
  for (std::size_t i = 0; i < with.records.size(); ++i) {
    if (with.records[i].tag != "LOAD") continue;
    EXPECT_EQ(with.records[i].seq, with.records[i - 1].seq);
    EXPECT_EQ(with.records[i].payload.size(), 96u * kModules);
  }
  for (const auto& r : without.records) EXPECT_NE(r.tag, "LOAD");
  fs::remove_all(d);
}

TEST(ReplayMemberForces, ForcesComeBackBitForBitNaNIncluded) {
  const fs::path d = scratch();
  write(d / "with.ftr", forces_header());
  const ReplayReader r((d / "with.ftr").string());
  EXPECT_TRUE(r.has_member_forces());
  EXPECT_TRUE(r.header().member_forces);
  ASSERT_EQ(r.frame_count(), static_cast<std::size_t>(kFrames));
  for (int i = 0; i < kFrames; ++i) {
    const auto got = r.member_forces(static_cast<std::size_t>(i));
    const auto want = forces_of(i);
    ASSERT_EQ(got.size(), kForces);
    for (std::size_t k = 0; k < kForces; ++k) EXPECT_EQ(bits(got[k]), bits(want[k])) << "frame " << i << " member " << k;
    EXPECT_EQ(r.frame(static_cast<std::size_t>(i)).t_s, i / 50.0);  // the frames are where they were
  }
  EXPECT_TRUE(std::isnan(r.member_forces(1)[kMembersPerModule * 3]));
  EXPECT_EQ(r.events().size(), 2u);
  EXPECT_THROW(r.member_forces(kFrames), std::out_of_range);
  // The largest finite |force|: the float maximum of frame 2 (the infinity and the NaNs left out).
  ASSERT_TRUE(r.largest_member_force_N().has_value());
  EXPECT_EQ(*r.largest_member_force_N(), static_cast<double>(std::numeric_limits<float>::max()));
  // The same run gives the same bytes.
  write(d / "again.ftr", forces_header());
  EXPECT_EQ(slurp(d / "with.ftr"), slurp(d / "again.ftr"));
  fs::remove_all(d);
}

TEST(ReplayMemberForces, AReplayWithoutThemHasNone) {
  const fs::path d = scratch();
  write(d / "without.ftr", forces_header(false));
  const ReplayReader r((d / "without.ftr").string());
  EXPECT_FALSE(r.has_member_forces());
  EXPECT_TRUE(r.member_forces(0).empty());
  EXPECT_THROW(r.member_forces(kFrames), std::out_of_range);
  EXPECT_FALSE(r.largest_member_force_N().has_value());
  // And one with them, none finite: no largest force.
  auto h = forces_header();
  ReplayWriter w((d / "nan.ftr").string(), h);
  const std::vector<double> pose(7 * kModules, 0.0), speed(4 * kModules, 0.0);
  w.write_frame(0.0, pose, std::vector<std::uint16_t>(kModules, 0), speed, std::vector<std::uint8_t>(4 * kModules, 0));
  w.write_member_forces(std::vector<float>(kForces, NAN));
  w.finish("ok");
  EXPECT_FALSE(ReplayReader((d / "nan.ftr").string()).largest_member_force_N().has_value());
  fs::remove_all(d);
}

TEST(ReplayMemberForces, TheWriterRefusesMisuse) {
  const fs::path d = scratch();
  std::vector<double> pose(7 * kModules, 0.0), speed(4 * kModules, 1000.0);
  const std::vector<std::uint16_t> body(kModules, 0);
  const std::vector<std::uint8_t> flags(4 * kModules, 0);
  const std::vector<float> forces(kForces, 1.0f);
  {
    // No key in the header: no forces at all.
    ReplayWriter w((d / "without.ftr").string(), forces_header(false));
    w.write_frame(0.0, pose, body, speed, flags);
    EXPECT_THROW(w.write_member_forces(forces), std::logic_error);
    w.finish("ok");
    EXPECT_FALSE(ReplayReader((d / "without.ftr").string()).has_member_forces());
  }
  ReplayWriter w((d / "with.ftr").string(), forces_header());
  EXPECT_THROW(w.write_member_forces(forces), std::logic_error);  // before the first frame
  w.write_frame(0.0, pose, body, speed, flags);
  // Owed: nothing else until the frame has its forces.
  EXPECT_THROW(w.write_frame(0.02, pose, body, speed, flags), std::logic_error);
  EXPECT_THROW(w.write_event(0.0, {{"type", "x"}}), std::logic_error);
  EXPECT_THROW(w.finish("ok"), std::logic_error);
  EXPECT_THROW(w.write_member_forces(std::vector<float>(kForces - 1, 1.0f)), std::invalid_argument);
  EXPECT_THROW(w.write_member_forces(std::vector<float>(kForces + 24, 1.0f)), std::invalid_argument);
  w.write_member_forces(forces);
  EXPECT_THROW(w.write_member_forces(forces), std::logic_error);  // twice for one frame
  w.write_event(0.0, {{"type", "x"}});
  w.finish("ok");
  EXPECT_THROW(w.write_member_forces(forces), std::logic_error);  // after finish
  // The refusals changed nothing: one frame, its forces, one event.
  const ReplayReader r((d / "with.ftr").string());
  EXPECT_EQ(r.frame_count(), 1u);
  EXPECT_EQ(r.member_forces(0)[0], 1.0f);
  EXPECT_EQ(r.events().size(), 1u);
  fs::remove_all(d);
}

// The records of the replay with forces, taken apart: records[i] is the LOAD of frame (i - 3) / 2
// for i = 3, 5, 8, 10 (after HEAD, EVNT, FRAM; an event after frame 1's forces).
struct Parts {
  fs::path dir;
  ReplayParts parts;
  std::vector<std::uint64_t> at;
};
Parts taken_apart() {
  Parts p;
  p.dir = scratch();
  write(p.dir / "with.ftr", forces_header());
  p.parts = ReplayParts::of(slurp(p.dir / "with.ftr"));
  p.at = p.parts.offsets();
  EXPECT_EQ(p.parts.bytes(), slurp(p.dir / "with.ftr"));  // put back byte for byte
  return p;
}

// "frame F at byte A is not followed by its member forces ...: the record after it, at byte B, is WHAT".
std::string not_followed(std::size_t frame, std::uint64_t frame_at, std::uint64_t next_at, const std::string& what) {
  return fmt::format("damaged: frame {} at byte {} is not followed by its member forces (the header says "
                     "member_forces: true): the record after it, at byte {}, is {}",
                     frame, frame_at, next_at, what);
}

TEST(ReplayMemberForces, AFrameWithoutItsForcesIsNamed) {
  Parts p = taken_apart();
  ReplayParts missing = p.parts;
  missing.records.erase(missing.records.begin() + 5);  // frame 1's: the event after them follows the frame
  EXPECT_EQ(refusal(p.dir, missing.bytes()), not_followed(1, p.at[4], p.at[5], "event 1"));
  ReplayParts last = p.parts;
  last.records.pop_back();  // the last frame's: the trailer follows it
  EXPECT_EQ(refusal(p.dir, last.bytes()), not_followed(3, p.at[9], p.at[10], "the trailer"));
  ReplayParts next = p.parts;
  next.records.erase(next.records.begin() + 8);  // frame 2's: frame 3 follows it
  EXPECT_EQ(refusal(p.dir, next.bytes()), not_followed(2, p.at[7], p.at[8], "frame 3"));
  // An event between a frame and its forces is as wrong as none.
  ReplayParts between = p.parts;
  std::swap(between.records[5], between.records[6]);
  EXPECT_EQ(refusal(p.dir, between.bytes()), not_followed(1, p.at[4], p.at[5], "event 1"));
  fs::remove_all(p.dir);
}

TEST(ReplayMemberForces, ForcesOfTheWrongFrameOrLengthAreNamed) {
  Parts p = taken_apart();
  ReplayParts seq = p.parts;
  seq.records[8].seq = 3;  // frame 2's, numbered as frame 3's
  EXPECT_EQ(refusal(p.dir, seq.bytes()),
            fmt::format("damaged: the member forces at byte {} are numbered 3 (seq), but follow frame 2", p.at[8]));
  for (const std::size_t length : std::vector<std::size_t>{0, 96 * kModules - 4, 96 * kModules + 8, 96}) {
    ReplayParts cut = p.parts;
    cut.records[5].payload.resize(length, '\0');
    EXPECT_EQ(refusal(p.dir, cut.bytes()),
              fmt::format("damaged: the member forces of frame 1 at byte {} are {} bytes long, not the 384 bytes of 24 "
                          "forces (float32) for each of 4 modules",
                          p.at[5], length))
        << length;
  }
  fs::remove_all(p.dir);
}

TEST(ReplayMemberForces, ForcesThatFollowNoFrameOrWithoutTheKeyAreNamed) {
  Parts p = taken_apart();
  // Without the key (or with it false) a LOAD record anywhere is damage.
  for (const json& value : {json(nullptr), json(false)}) {
    ReplayParts without = p.parts;
    json h = without.header();
    if (value.is_null())
      h.erase("member_forces");
    else
      h["member_forces"] = value;
    without.set_header(h);
    const std::uint64_t first_load = without.offsets()[3];
    EXPECT_EQ(refusal(p.dir, without.bytes()),
              fmt::format("damaged: member forces (a LOAD record, numbered 0) at byte {}, but the header does not "
                          "say member_forces: true",
                          first_load))
        << value;
  }
  // Twice after one frame: the second follows the first, not a frame.
  ReplayParts twice = p.parts;
  twice.records.insert(twice.records.begin() + 6, twice.records[5]);
  EXPECT_EQ(refusal(p.dir, twice.bytes()),
            fmt::format("damaged: member forces (a LOAD record, numbered 1) at byte {} that follow no frame: each comes "
                        "right after its own, and the record before it is the member forces of frame 1",
                        p.at[6]));
  // Before any frame.
  ReplayParts early = p.parts;
  early.records.insert(early.records.begin() + 1, early.records[3]);
  EXPECT_EQ(refusal(p.dir, early.bytes()),
            fmt::format("damaged: member forces (a LOAD record, numbered 0) at byte {} that follow no frame: each comes "
                        "right after its own, and the record before it is the header",
                        p.at[1]));
  fs::remove_all(p.dir);
}

TEST(ReplayMemberForces, TheKeyMustBeABoolean) {
  Parts p = taken_apart();
  for (const auto& [value, shown] : std::vector<std::pair<json, std::string>>{
           {json(1), "1"}, {json("true"), "\"true\""}, {json::array({true}), "[true]"}, {json(nullptr), "null"}}) {
    ReplayParts bad = p.parts;
    json h = bad.header();
    h["member_forces"] = value;
    bad.set_header(h);
    EXPECT_EQ(refusal(p.dir, bad.bytes()),
              "damaged: header field \"member_forces\" is " + shown + ": expected true or false (a JSON boolean)");
  }
  fs::remove_all(p.dir);
}

TEST(ReplayMemberForces, DamagedCutOrPointedAtForcesAreNamed) {
  Parts p = taken_apart();
  const std::string bytes = p.parts.bytes();
  // A flipped force: the LOAD record's checksum.
  std::string flipped = bytes;
  flipped[p.at[5] + 16 + 7] ^= 0x01;
  EXPECT_EQ(refusal(p.dir, flipped), fmt::format("damaged: checksum mismatch in the member forces of frame 1 at byte {}", p.at[5]));
  // Cut inside frame 2's forces: frame 2 is not complete, frame 1 is the last that is.
  const std::string cut = bytes.substr(0, p.at[8] + 100);
  EXPECT_EQ(refusal(p.dir, cut, ReplayProblem::Truncated),
            "truncated: no trailer; the last complete frame is at t = 0.02 s (frame 1)");
  // Cut right after frame 0, before its forces: no complete frame.
  EXPECT_EQ(refusal(p.dir, bytes.substr(0, p.at[3]), ReplayProblem::Truncated), "truncated: no trailer and no complete frame");
  // A footer pointing at a LOAD record says so.
  std::string pointed = bytes;
  const std::uint64_t load_at = p.at[5];
  std::memcpy(pointed.data() + pointed.size() - 16, &load_at, 8);
  EXPECT_NE(refusal(p.dir, pointed).find(fmt::format("says the trailer is at byte {}, which is the member forces of frame 1, "
                                                     "not a trailer record",
                                                     load_at)),
            std::string::npos);
  fs::remove_all(p.dir);
}

TEST(ReplayMemberForces, OlderMinorVersionsReadWithoutThem) {
  const fs::path d = scratch();
  write(d / "without.ftr", forces_header(false));
  for (const std::uint16_t minor : {0, 1, 2}) {
    // As a writer of that minor version wrote it: its version in the preamble and the header.
    ReplayParts parts = ReplayParts::of(slurp(d / "without.ftr"));
    json h = parts.header();
    h["version"] = {1, minor};
    if (minor < 2) {
      h.erase("obstacles");
      h.erase("planned_paths");
    }
    parts.set_header(h);
    parts.minor = minor;
    spit(d / "old.ftr", parts.bytes());
    const ReplayReader r((d / "old.ftr").string());
    EXPECT_EQ(r.version_minor(), minor);
    EXPECT_FALSE(r.has_member_forces()) << minor;
    EXPECT_TRUE(r.member_forces(0).empty()) << minor;
    EXPECT_EQ(r.frame_count(), static_cast<std::size_t>(kFrames)) << minor;
    EXPECT_EQ(r.events().size(), 2u) << minor;
  }
  fs::remove_all(d);
}

}  // namespace
