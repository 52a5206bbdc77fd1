// Tests of the replay file: round trip, determinism, seeking, and each way a file can be cut, damaged or foreign.
#include "engine/replay_file.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>
#include <zlib.h>

#include "tests/scratch_folder.h"

namespace {

namespace fs = std::filesystem;
using ftasim::engine::ReplayError;
using ftasim::engine::ReplayHeader;
using ftasim::engine::ReplayProblem;
using ftasim::engine::ReplayReader;
using ftasim::engine::ReplayWriter;
using nlohmann::json;

// A fresh folder for the running test.
fs::path scratch() {
  return ftasim::testing::scratch_folder("replay", ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

std::string slurp(const fs::path& p) { return ftasim::testing::file_contents(p); }

void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream out(p, std::ios::binary | std::ios::trunc);
  out << bytes;
}

std::uint64_t u64_at(const std::string& b, std::size_t at) {
  std::uint64_t v;
  std::memcpy(&v, b.data() + at, 8);
  return v;
}

ReplayHeader test_header(int level) {
  ReplayHeader h;
  h.scenario = "replay-test";
  h.seed = 18446744073709551557ull;  // needs all 64 bits
  h.level = level;
  h.modules = 1 << (2 * level);
  h.record_rate_hz = 50.0;
  h.duration_s = 0.4;
  h.module_edge_m = 0.4891;
  h.submodule_edge_m = 0.24455;
  h.rotor_radius_m = 0.0635;
  h.rotor_hub_m = {{{0.1304, 0.0, -0.1}, {-0.0652, 0.1129, -0.1}, {-0.0652, -0.1129, -0.1}, {0.0, 0.0, 0.0688}}};
  h.rotor_spin = {+1, -1, +1, -1};
  h.rotor_speed_max_rad_s = 2930.0;
  h.payloads = {{"camera", 0.25, 0, 4}, {"probe", 0.1, h.modules - 1, 2}};
  h.extra = {{"note", "written by replay_file_test"}, {"gravity_m_s2", 9.81}};
  return h;
}

// Deterministic, awkward values: positions far from the origin, unit quaternions, speeds near the maximum.
struct Flight {
  int modules = 0;
  std::vector<double> t_s;
  std::vector<std::vector<double>> pose, speed;
  std::vector<std::vector<std::uint16_t>> body;
  std::vector<std::vector<std::uint8_t>> flags;
};

Flight make_flight(int modules, int frames) {
  Flight f;
  f.modules = modules;
  for (int i = 0; i < frames; ++i) {
    f.t_s.push_back(i / 50.0);
    std::vector<double> pose, speed;
    std::vector<std::uint16_t> body;
    std::vector<std::uint8_t> flags;
    for (int m = 0; m < modules; ++m) {
      const double a = 0.1 * i + 0.7 * m;
      pose.insert(pose.end(), {1000.0 + 0.123456789 * m + 1e-3 * i, -250.0 * std::sin(a), 1.0 + 0.01 * i,
                               std::cos(a / 2), 0.0, 0.0, std::sin(a / 2)});
      body.push_back(static_cast<std::uint16_t>(i < frames / 2 ? m : 0));  // all docked into body 0 half-way
      for (int k = 0; k < 4; ++k) {
        speed.push_back(2930.0 * std::abs(std::sin(a + k)) + 1.0 / 3.0);
        flags.push_back(static_cast<std::uint8_t>((m == 1 && k == 2 && i > 5 ? ftasim::engine::kRotorFailed : 0) |
                                                  (k == 0 && i % 3 == 0 ? ftasim::engine::kRotorSaturated : 0)));
      }
    }
    f.pose.push_back(pose);
    f.speed.push_back(speed);
    f.body.push_back(body);
    f.flags.push_back(flags);
  }
  return f;
}

// Frames with events between them (a capture and a merge half-way, a fault), then the trailer.
void write_flight(const fs::path& path, const ReplayHeader& h, const Flight& f, const std::string& status = "ok") {
  ReplayWriter w(path.string(), h);
  w.write_event(0.0, {{"type", "start"}});
  for (std::size_t i = 0; i < f.t_s.size(); ++i) {
    w.write_frame(f.t_s[i], f.pose[i], f.body[i], f.speed[i], f.flags[i]);
    if (i == f.t_s.size() / 2) {
      w.write_event(f.t_s[i], {{"type", "capture"}, {"a", 1}, {"b", 2}});
      w.write_event(f.t_s[i] + 0.001, {{"type", "merge"}, {"bodies", {1, 2}}, {"into", 0}});
    }
    if (i == 5) w.write_event(f.t_s[i] + 0.005, {{"type", "fault"}, {"rotor", 6}, {"kind", "motor"}});
  }
  w.finish(status);
}

// A finished flight of a 1-assembly, 20 frames, as a file and as bytes.
struct Fixture {
  fs::path dir, path;
  ReplayHeader header;
  Flight flight;
  std::string bytes;
};

Fixture written_flight(int frames = 20) {
  Fixture x;
  x.dir = scratch();
  x.path = x.dir / "flight.ftr";
  x.header = test_header(1);
  x.flight = make_flight(x.header.modules, frames);
  write_flight(x.path, x.header, x.flight);
  x.bytes = slurp(x.path);
  return x;
}

// Opens the file, expecting a ReplayError of this kind; returns its message.
std::string open_error(const fs::path& p, ReplayProblem expected) {
  try {
    ReplayReader r(p.string());
  } catch (const ReplayError& e) {
    EXPECT_EQ(static_cast<int>(e.problem()), static_cast<int>(expected)) << e.what();
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(p.string() + ": ", 0), 0u) << "names the file first: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    return what;
  }
  ADD_FAILURE() << p << " opened, expected an error";
  return "";
}

TEST(ReplayFile, RoundTripKeepsEveryValueToFloat32) {
  const Fixture x = written_flight();
  const ReplayReader r(x.path.string());
  EXPECT_EQ(r.header(), x.header);  // doubles exactly: JSON numbers round-trip
  EXPECT_EQ(r.header().rotors(), 16);
  EXPECT_EQ(r.version_minor(), ftasim::engine::kReplayVersionMinor);
  EXPECT_EQ(r.status(), "ok");
  EXPECT_EQ(r.file_size_bytes(), fs::file_size(x.path));
  ASSERT_EQ(r.frame_count(), x.flight.t_s.size());
  EXPECT_EQ(r.duration_s(), x.flight.t_s.back());
  for (std::size_t i = 0; i < r.frame_count(); ++i) {
    const auto v = r.frame(i);
    EXPECT_EQ(v.t_s, x.flight.t_s[i]);  // time stays double
    EXPECT_EQ(r.frame_time_s(i), x.flight.t_s[i]);
    ASSERT_EQ(v.module_pose.size(), 7u * 4);
    ASSERT_EQ(v.module_body.size(), 4u);
    ASSERT_EQ(v.rotor_speed_rad_s.size(), 16u);
    ASSERT_EQ(v.rotor_flags.size(), 16u);
    for (std::size_t k = 0; k < v.module_pose.size(); ++k)
      ASSERT_EQ(v.module_pose[k], static_cast<float>(x.flight.pose[i][k])) << "frame " << i << " value " << k;
    for (std::size_t k = 0; k < v.rotor_speed_rad_s.size(); ++k)
      ASSERT_EQ(v.rotor_speed_rad_s[k], static_cast<float>(x.flight.speed[i][k]));
    for (std::size_t k = 0; k < v.module_body.size(); ++k) ASSERT_EQ(v.module_body[k], x.flight.body[i][k]);
    for (std::size_t k = 0; k < v.rotor_flags.size(); ++k) ASSERT_EQ(v.rotor_flags[k], x.flight.flags[i][k]);
  }
  // float32 keeps a position 1 km out to a tenth of a millimetre.
  EXPECT_NEAR(r.frame(3).module_pose[0], x.flight.pose[3][0], 1e-4);

  const auto& events = r.events();
  ASSERT_EQ(events.size(), 4u);
  EXPECT_EQ(events[0].type, "start");
  EXPECT_EQ(events[1].type, "fault");
  EXPECT_EQ(events[1].t_s, x.flight.t_s[5] + 0.005);
  EXPECT_EQ(events[1].data["rotor"], 6);
  EXPECT_EQ(events[1].data["kind"], "motor");
  EXPECT_EQ(events[1].data["t"].get<double>(), events[1].t_s);
  EXPECT_EQ(events[2].type, "capture");
  EXPECT_EQ(events[3].type, "merge");
  EXPECT_EQ(events[3].data["bodies"], json({1, 2}));
  for (std::size_t i = 1; i < events.size(); ++i) EXPECT_LE(events[i - 1].t_s, events[i].t_s);
  EXPECT_THROW(r.frame(r.frame_count()), std::out_of_range);
  fs::remove_all(x.dir);
}

TEST(ReplayFile, IdenticalRunsGiveIdenticalBytes) {
  const fs::path d = scratch();
  const ReplayHeader h = test_header(1);
  const Flight f = make_flight(h.modules, 12);
  write_flight(d / "a.ftr", h, f);
  write_flight(d / "b.ftr", h, f);
  const std::string a = slurp(d / "a.ftr");
  EXPECT_GT(a.size(), 12u * 200);
  EXPECT_EQ(a, slurp(d / "b.ftr"));
  // Records start 8-aligned so that readers can view float32 and float64 in place.
  const ReplayReader r((d / "a.ftr").string());
  EXPECT_EQ(a.size() % 8, 0u);
  fs::remove_all(d);
}

TEST(ReplayFile, FrameAtTimeIsTheLastFrameAtOrBefore) {
  const Fixture x = written_flight();
  const ReplayReader r(x.path.string());
  for (std::size_t i = 0; i < r.frame_count(); ++i) {
    EXPECT_EQ(r.frame_at_time(x.flight.t_s[i]), i);
    EXPECT_EQ(r.frame_at_time(x.flight.t_s[i] + 0.019), i);
    if (i > 0) {
      EXPECT_EQ(r.frame_at_time(std::nextafter(x.flight.t_s[i], 0.0)), i - 1);
    }
  }
  EXPECT_EQ(r.frame_at_time(-1.0), 0u);
  EXPECT_EQ(r.frame_at_time(1e9), r.frame_count() - 1);
  fs::remove_all(x.dir);
}

TEST(ReplayFile, AReplayWithoutFramesOpens) {
  const fs::path d = scratch();
  {
    ReplayWriter w((d / "empty.ftr").string(), test_header(0));
    w.write_event(0.0, {{"type", "crash"}, {"why", "no lift"}});
    w.finish("crashed");
  }
  const ReplayReader r((d / "empty.ftr").string());
  EXPECT_EQ(r.frame_count(), 0u);
  EXPECT_EQ(r.duration_s(), 0.0);
  EXPECT_EQ(r.status(), "crashed");
  ASSERT_EQ(r.events().size(), 1u);
  EXPECT_THROW(r.frame_at_time(0.0), std::out_of_range);
  fs::remove_all(d);
}

TEST(ReplayFile, TruncatedFilesAreReportedWithTheLastCompleteFrame) {
  const Fixture x = written_flight();
  const std::size_t size = x.bytes.size();
  const std::size_t trailer_at = u64_at(x.bytes, size - 16);
  const std::size_t frame_record_bytes = 16 + 8 + 50 * 4;  // 224: already a multiple of 8
  const fs::path cut = x.dir / "cut.ftr";
  const auto cut_at = [&](std::size_t n) {
    spit(cut, x.bytes.substr(0, n));
    return open_error(cut, ReplayProblem::Truncated);
  };
  // At the trailer: every frame is whole.
  EXPECT_NE(cut_at(trailer_at).find("truncated: no trailer; the last complete frame is at t = 0.38 s (frame 19)"),
            std::string::npos);
  // Inside the last frame (the last record before the trailer).
  EXPECT_NE(cut_at(trailer_at - 100).find("the last complete frame is at t = 0.36 s (frame 18)"), std::string::npos);
  EXPECT_NE(cut_at(trailer_at - frame_record_bytes).find("(frame 18)"), std::string::npos);
  EXPECT_NE(cut_at(trailer_at - frame_record_bytes - 1).find("(frame 17)"), std::string::npos);
  // Inside the trailer, inside the footer, just before the end.
  EXPECT_NE(cut_at(trailer_at + 20).find("truncated"), std::string::npos);
  EXPECT_NE(cut_at(size - 9).find("end marker"), std::string::npos);
  EXPECT_NE(cut_at(size - 1).find("truncated"), std::string::npos);
  // Inside the preamble and the header.
  EXPECT_NE(cut_at(5).find("preamble"), std::string::npos);
  EXPECT_NE(cut_at(16).find("inside its header"), std::string::npos);
  EXPECT_NE(cut_at(100).find("inside its header"), std::string::npos);
  // Every cut at all is truncation, never accepted and never mistaken for damage.
  for (std::size_t n = 1; n < size; n += 17) cut_at(n);
  fs::remove_all(x.dir);
}

TEST(ReplayFile, FlippedBytesAreReportedAsDamage) {
  const Fixture x = written_flight(6);
  const fs::path bad = x.dir / "bad.ftr";
  // Every byte of the preamble and header, then every 5th: each file is written and mapped, so
  // all of them would take seconds for no more coverage (records repeat the same layout).
  for (std::size_t i = 0; i < x.bytes.size(); i += (i < 256 ? 1 : 5)) {
    std::string b = x.bytes;
    b[i] = static_cast<char>(b[i] ^ 0x10);
    spit(bad, b);
    const std::string what = open_error(bad, i < 8 ? ReplayProblem::Foreign : ReplayProblem::Damaged);
    if (::testing::Test::HasFailure()) FAIL() << "flipping byte " << i << ": " << what;
    // Where: the byte of the record, field or marker concerned.
    if (i >= 8) {
      EXPECT_NE(what.find(" byte "), std::string::npos) << "flipping byte " << i << ": " << what;
    }
  }
  fs::remove_all(x.dir);
}

TEST(ReplayFile, ADamagedFrameIsNamedWithItsByte) {
  const Fixture x = written_flight();
  const std::size_t trailer_at = u64_at(x.bytes, x.bytes.size() - 16);
  const std::size_t frame12_at = u64_at(x.bytes, trailer_at + 16 + 16 + 8 * 12);  // trailer record header, counts
  std::string b = x.bytes;
  b[frame12_at + 16 + 40] ^= 0x01;  // a pose float of frame 12
  spit(x.dir / "bad.ftr", b);
  EXPECT_NE(open_error(x.dir / "bad.ftr", ReplayProblem::Damaged)
                .find("damaged: checksum mismatch in frame 12 at byte " + std::to_string(frame12_at)),
            std::string::npos);
  fs::remove_all(x.dir);
}

TEST(ReplayFile, ForeignFilesAreNotReplays) {
  const fs::path d = scratch();
  spit(d / "notes.txt", "hello, this is not a replay at all\n");
  EXPECT_NE(open_error(d / "notes.txt", ReplayProblem::Foreign)
                .find("not an ftasim replay (bad magic: its first 8 bytes are not FTREPLAY)"),
            std::string::npos);
  spit(d / "empty.ftr", "");
  EXPECT_NE(open_error(d / "empty.ftr", ReplayProblem::Foreign).find("not an ftasim replay"), std::string::npos);
  EXPECT_NE(open_error(d / "missing.ftr", ReplayProblem::Unreadable).find("cannot open"), std::string::npos);
  EXPECT_NE(open_error(d, ReplayProblem::Unreadable).find("folder"), std::string::npos);
  fs::remove_all(d);
}

// Rewrites the preamble's version and its checksum, as a later writer would.
std::string with_version(std::string b, std::uint16_t major, std::uint16_t minor) {
  std::memcpy(b.data() + 8, &major, 2);
  std::memcpy(b.data() + 10, &minor, 2);
  const auto crc = static_cast<std::uint32_t>(crc32(0, reinterpret_cast<const Bytef*>(b.data()), 12));
  std::memcpy(b.data() + 12, &crc, 4);
  return b;
}

TEST(ReplayFile, ANewerMajorVersionIsRejectedAndANewerMinorRead) {
  const Fixture x = written_flight(4);
  spit(x.dir / "v7.ftr", with_version(x.bytes, 7, 0));
  EXPECT_NE(open_error(x.dir / "v7.ftr", ReplayProblem::NewerVersion)
                .find("replay format version 7 is newer than this ftasim reads (1)"),
            std::string::npos);
  const std::uint16_t newer = ftasim::engine::kReplayVersionMinor + 1;
  spit(x.dir / "newer.ftr", with_version(x.bytes, 1, newer));
  const ReplayReader r((x.dir / "newer.ftr").string());
  EXPECT_EQ(r.version_minor(), newer);
  EXPECT_EQ(r.frame_count(), 4u);
  // Replays of minor versions 0 (before the rotor-fault flag bits), 1 (before obstacles) and 2
  // (before member forces) read as they always did.
  for (const std::uint16_t minor : {0, 1, 2}) {
    spit(x.dir / "old.ftr", with_version(x.bytes, 1, minor));
    const ReplayReader old((x.dir / "old.ftr").string());
    EXPECT_EQ(old.version_minor(), minor);
    EXPECT_EQ(old.frame_count(), 4u);
    EXPECT_EQ(old.frame(3).rotor_flags[0], r.frame(3).rotor_flags[0]);
    EXPECT_FALSE(old.has_member_forces());
  }
  fs::remove_all(x.dir);
}

TEST(ReplayFile, RecordsOfALaterMinorVersionAreSkipped) {
  const Fixture x = written_flight(4);
  const std::size_t trailer_at = u64_at(x.bytes, x.bytes.size() - 16);
  // An "XTRA" record of 5 bytes (padded to 8) just before the trailer; only the footer moves.
  std::string rec(16 + 8, '\0');
  const std::uint32_t seq = 0, length = 5;
  std::memcpy(rec.data(), "XTRA", 4);
  std::memcpy(rec.data() + 4, &seq, 4);
  std::memcpy(rec.data() + 8, &length, 4);
  std::memcpy(rec.data() + 16, "hello", 5);
  auto crc = crc32(0, reinterpret_cast<const Bytef*>(rec.data()), 12);
  crc = crc32(crc, reinterpret_cast<const Bytef*>(rec.data() + 16), 8);
  const auto crc32_value = static_cast<std::uint32_t>(crc);
  std::memcpy(rec.data() + 12, &crc32_value, 4);
  std::string b = x.bytes.substr(0, trailer_at) + rec + x.bytes.substr(trailer_at);
  const std::uint64_t moved = trailer_at + rec.size();
  std::memcpy(b.data() + b.size() - 16, &moved, 8);
  spit(x.dir / "extra.ftr", b);
  const ReplayReader r((x.dir / "extra.ftr").string());
  EXPECT_EQ(r.frame_count(), 4u);
  EXPECT_EQ(r.status(), "ok");
  fs::remove_all(x.dir);
}

TEST(ReplayWriter, NothingAppearsAtThePathBeforeFinish) {
  const fs::path d = scratch();
  const fs::path target = d / "sub" / "run.ftr";  // missing folders are created
  const ReplayHeader h = test_header(0);
  const Flight f = make_flight(1, 3);
  {
    ReplayWriter w(target.string(), h);
    for (std::size_t i = 0; i < 3; ++i) w.write_frame(f.t_s[i], f.pose[i], f.body[i], f.speed[i], f.flags[i]);
    EXPECT_FALSE(fs::exists(target));
    EXPECT_TRUE(fs::exists(target.string() + ".tmp." + std::to_string(::getpid())));
    w.finish("ok");
    EXPECT_TRUE(fs::exists(target));
  }
  EXPECT_EQ(std::distance(fs::directory_iterator(d / "sub"), fs::directory_iterator()), 1) << "no temporary left";
  fs::remove_all(d);
}

TEST(ReplayWriter, WithoutFinishItLeavesNothing) {
  const fs::path d = scratch();
  const ReplayHeader h = test_header(0);
  const Flight f = make_flight(1, 3);
  {
    ReplayWriter w((d / "run.ftr").string(), h);
    for (std::size_t i = 0; i < 3; ++i) w.write_frame(f.t_s[i], f.pose[i], f.body[i], f.speed[i], f.flags[i]);
  }
  EXPECT_TRUE(fs::is_empty(d));
  fs::remove_all(d);
}

TEST(ReplayWriter, RejectsMisuse) {
  const fs::path d = scratch();
  ReplayHeader h = test_header(0);
  const Flight f = make_flight(1, 3);
  ReplayWriter w((d / "run.ftr").string(), h);
  const std::vector<double> short_pose(6, 0.0);
  EXPECT_THROW(w.write_frame(0.0, short_pose, f.body[0], f.speed[0], f.flags[0]), std::invalid_argument);
  w.write_frame(0.1, f.pose[0], f.body[0], f.speed[0], f.flags[0]);
  EXPECT_THROW(w.write_frame(0.1, f.pose[0], f.body[0], f.speed[0], f.flags[0]), std::invalid_argument);
  EXPECT_THROW(w.write_frame(NAN, f.pose[0], f.body[0], f.speed[0], f.flags[0]), std::invalid_argument);
  EXPECT_THROW(w.write_event(0.05, {{"type", "late"}}), std::invalid_argument);  // before the last frame
  EXPECT_THROW(w.write_event(0.2, {{"kind", "untyped"}}), std::invalid_argument);
  EXPECT_THROW(w.write_event(0.2, json("merge")), std::invalid_argument);
  w.write_event(0.1, {{"type", "same time as the frame"}});
  EXPECT_THROW(w.write_frame(0.09, f.pose[0], f.body[0], f.speed[0], f.flags[0]), std::invalid_argument);
  w.finish("ok");
  EXPECT_THROW(w.finish("ok"), std::logic_error);
  EXPECT_THROW(w.write_frame(1.0, f.pose[0], f.body[0], f.speed[0], f.flags[0]), std::logic_error);
  h.modules = 0;
  EXPECT_THROW(ReplayWriter((d / "bad.ftr").string(), h), std::invalid_argument);
  h = test_header(0);
  h.payloads[1].module = 5;
  EXPECT_THROW(ReplayWriter((d / "bad.ftr").string(), h), std::invalid_argument);
  EXPECT_FALSE(fs::exists(d / "bad.ftr"));
  fs::remove_all(d);
}

}  // namespace
