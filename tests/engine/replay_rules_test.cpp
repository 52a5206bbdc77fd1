// Tests of what a valid replay holds (header fields, events, time order, UTF-8, regular files) and of its messages.
#include "engine/replay_file.h"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <future>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/un.h>
#include <unistd.h>

#include "tests/bound_socket.h"
#include "tests/engine/replay_parts.h"
#include "tests/scratch_folder.h"

namespace {

namespace fs = std::filesystem;
using ftasim::engine::ReplayError;
using ftasim::engine::ReplayHeader;
using ftasim::engine::ReplayProblem;
using ftasim::engine::ReplayReader;
using ftasim::engine::ReplayWriter;
using ftasim::testing::ReplayParts;
using nlohmann::json;

// A fresh folder for the running test.
fs::path scratch() {
  return ftasim::testing::scratch_folder("rules", ::testing::UnitTest::GetInstance()->current_test_info()->name());
}

std::string slurp(const fs::path& p) { return ftasim::testing::file_contents(p); }

void spit(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

// A level-1 assembly (4 modules) with two payloads, as the recorder would describe it.
ReplayHeader level1_header() {
  ReplayHeader h;
  h.scenario = "rules-test";
  h.seed = 7;
  h.level = 1;
  h.modules = 4;
  h.record_rate_hz = 50.0;
  h.duration_s = 0.24;
  h.rotor_hub_m = {{{0.1304, 0.0, -0.1}, {-0.0652, 0.1129, -0.1}, {-0.0652, -0.1129, -0.1}, {0.0, 0.0, 0.0688}}};
  h.payloads = {{"camera", 0.25, 0, 4}, {"probe", 0.1, 3, 2}};
  return h;
}

constexpr int kFrames = 12;
double frame_time(int i) { return i / 50.0; }

// Twelve frames with events as a run writes them: "start" before frame 0 at its time, a fault
// between frames 5 and 6, a capture at frame 8's time after it, a merge just after, "end" at
// the last frame's time before it. Events: 0 start, 1 fault, 2 capture, 3 merge, 4 end.
void write_run(const fs::path& path, const ReplayHeader& h = level1_header(), const std::string& status = "ok") {
  ReplayWriter w(path.string(), h);
  const auto m = static_cast<std::size_t>(h.modules);
  std::vector<double> pose(7 * m, 0.0), speed(4 * m, 1000.0);
  std::vector<std::uint16_t> body(m, 0);
  std::vector<std::uint8_t> flags(4 * m, 0);
  for (std::size_t k = 0; k < m; ++k) pose[7 * k + 3] = 1.0;
  w.write_event(0.0, {{"type", "start"}});
  for (int i = 0; i < kFrames; ++i) {
    if (i == kFrames - 1) w.write_event(frame_time(i), {{"type", "end"}, {"status", status}});
    w.write_frame(frame_time(i), pose, body, speed, flags);
    if (i == 5) w.write_event(frame_time(i) + 0.005, {{"type", "fault"}, {"rotor", 6}});
    if (i == 8) {
      w.write_event(frame_time(i), {{"type", "capture"}, {"bodies", {0, 1}}});
      w.write_event(frame_time(i) + 0.001, {{"type", "merge"}, {"bodies", {0, 1}}, {"into", 2}});
    }
  }
  w.finish(status);
}

// A written run, its bytes and its parts.
struct WrittenRun {
  fs::path dir;
  std::string bytes;
  ReplayParts parts;
};

WrittenRun written_run() {
  WrittenRun r;
  r.dir = scratch();
  write_run(r.dir / "run.ftr");
  r.bytes = slurp(r.dir / "run.ftr");
  r.parts = ReplayParts::of(r.bytes);
  return r;
}

// Opens `bytes` as a file, expecting a ReplayError of this kind, one line naming the file; its message.
std::string refusal(const fs::path& dir, const std::string& bytes, ReplayProblem expected = ReplayProblem::Damaged) {
  const fs::path p = dir / "bad.ftr";
  spit(p, bytes);
  try {
    ReplayReader r(p.string());
  } catch (const ReplayError& e) {
    const std::string what = e.what();
    EXPECT_EQ(static_cast<int>(e.problem()), static_cast<int>(expected)) << what;
    EXPECT_EQ(what.rfind(p.string() + ": ", 0), 0u) << "names the file first: " << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << "one line: " << what;
    return what.substr(p.string().size() + 2);
  }
  ADD_FAILURE() << "the reader accepted it";
  return "";
}

// The parts with one header field changed (null: removed).
std::string with_header_field(ReplayParts parts, const json::json_pointer& field, const json& value) {
  json h = parts.header();
  if (value.is_null())
    h.at(field.parent_pointer()).erase(field.back());
  else
    h[field] = value;
  parts.set_header(h);
  return parts.bytes();
}

TEST(ReplayParts, PutsAWrittenReplayBackByteForByte) {
  const WrittenRun r = written_run();
  EXPECT_EQ(r.parts.bytes(), r.bytes);  // so that every refusal below is of the one change a test makes
  EXPECT_EQ(r.parts.records.size(), 1u + kFrames + 5);
  fs::remove_all(r.dir);
}

TEST(ReplayHeaderRules, EachBadFieldIsNamedWithItsValueAndWhatIsExpected) {
  const WrittenRun r = written_run();
  const std::vector<std::tuple<std::string, json, std::string>> cases = {
      {"/record_rate_hz", 0, "header field \"record_rate_hz\" is 0: expected a positive number"},
      {"/record_rate_hz", -50, "header field \"record_rate_hz\" is -50: expected a positive number"},
      {"/record_rate_hz", "fast", "header field \"record_rate_hz\" is \"fast\": expected a positive number"},
      {"/level", 99, "header field \"level\" is 99: expected an integer 0..6"},
      {"/level", -1, "header field \"level\" is -1: expected an integer 0..6"},
      {"/level", 1.0, "header field \"level\" is 1.0: expected an integer 0..6"},
      {"/modules", 4.5, "header field \"modules\" is 4.5: expected an integer 1..4096"},
      {"/modules", 0, "header field \"modules\" is 0: expected an integer 1..4096"},
      {"/modules", 1ull << 62, "header field \"modules\" is 4611686018427387904: expected an integer 1..4096"},
      {"/modules", 8192, "header field \"modules\" is 8192: expected an integer 1..4096"},
      {"/rotors", 8, "header field \"rotors\" is 8: expected 4 x \"modules\" = 16"},
      {"/rotors", 16.0, "header field \"rotors\" is 16.0: expected an integer 4..16384"},
      {"/seed", -1, "header field \"seed\" is -1: expected an integer 0..18446744073709551615"},
      {"/seed", 1.5, "header field \"seed\" is 1.5: expected an integer 0..18446744073709551615"},
      {"/duration_s", 0, "header field \"duration_s\" is 0: expected a positive number"},
      {"/duration_s", -2.5, "header field \"duration_s\" is -2.5: expected a positive number"},
      {"/module_edge_m", 0.0, "header field \"module_edge_m\" is 0.0: expected a positive number"},
      {"/submodule_edge_m", -0.1, "header field \"submodule_edge_m\" is -0.1: expected a positive number"},
      {"/rotor_radius_m", json::array(), "header field \"rotor_radius_m\" is []: expected a positive number"},
      {"/rotor_speed_max_rad_s", 0, "header field \"rotor_speed_max_rad_s\" is 0: expected a positive number"},
      {"/rotor_hub_m", json::array({json::array({0, 0, 0})}),
       "header field \"rotor_hub_m\" is [[0,0,0]]: expected 4 points [x, y, z] of finite numbers, one per rotor"},
      {"/rotor_hub_m/1", json::array({0, 0}), "header field \"rotor_hub_m[1]\" is [0,0]: expected [x, y, z]"},
      {"/rotor_hub_m/1/2", "x", "header field \"rotor_hub_m[1][2]\" is \"x\": expected a finite number"},
      {"/rotor_axis/0", json::array({0, 0, 2}),
       "header field \"rotor_axis[0]\" is [0,0,2]: expected a unit vector (its length is 2)"},
      {"/rotor_axis/3", json::array({0, 0, 0}),
       "header field \"rotor_axis[3]\" is [0,0,0]: expected a unit vector (its length is 0)"},
      {"/rotor_spin/1", 0, "header field \"rotor_spin[1]\" is 0: expected +1 or -1"},
      {"/rotor_spin/2", 1.0, "header field \"rotor_spin[2]\" is 1.0: expected +1 or -1"},
      {"/rotor_spin", json::array({1, -1}), "header field \"rotor_spin\" is [1,-1]: expected 4 spins"},
      {"/payloads/1/module", 99,
       "header field \"payloads[1].module\" is 99: expected an integer 0..3 (a module of the 4 in the replay)"},
      {"/payloads/0/module", -1, "header field \"payloads[0].module\" is -1: expected an integer 0..3"},
      {"/payloads/0/vertex", 5, "header field \"payloads[0].vertex\" is 5: expected an integer 1..4"},
      {"/payloads/0/vertex", 0, "header field \"payloads[0].vertex\" is 0: expected an integer 1..4"},
      {"/payloads/0/mass_kg", 0, "header field \"payloads[0].mass_kg\" is 0: expected a positive number"},
      {"/payloads/1/mass_kg", -0.1, "header field \"payloads[1].mass_kg\" is -0.1: expected a positive number"},
      {"/payloads/0/name", 5, "header field \"payloads[0].name\" is 5: expected a string"},
      {"/payloads/0", "camera", "header field \"payloads[0]\" is \"camera\": expected an object"},
      {"/payloads", json::object(), "header field \"payloads\" is {}: expected an array of payloads"},
      {"/scenario", json::array({"a"}), "header field \"scenario\" is [\"a\"]: expected a string"},
      {"/format", "other-replay", "header field \"format\" is \"other-replay\": expected \"ftasim-replay\""},
      {"/version", json::array({2, 0}),
       "header field \"version\" is [2,0]: expected major version 1, as in the preamble"},
      {"/version", json::array({1}), "header field \"version\" is [1]: expected [major, minor]"},
      {"/extra", 5, "header field \"extra\" is 5: expected a JSON object"},
      {"/record_rate_hz", nullptr, "header field \"record_rate_hz\" is missing"},
      {"/payloads/0/vertex", nullptr, "header field \"payloads[0].vertex\" is missing"},
      {"/seed", nullptr, "header field \"seed\" is missing"},
  };
  for (const auto& [field, value, message] : cases) {
    const std::string what = refusal(r.dir, with_header_field(r.parts, json::json_pointer(field), value));
    EXPECT_EQ(what.rfind("damaged: " + message, 0), 0u) << field << " = " << value.dump() << ": " << what;
  }
  fs::remove_all(r.dir);
}

TEST(ReplayHeaderRules, ALongValueIsQuotedCutShort) {
  const WrittenRun r = written_run();
  const std::string what =
      refusal(r.dir, with_header_field(r.parts, json::json_pointer("/level"), std::string(500, 'x')));
  EXPECT_NE(what.find("header field \"level\" is \"xxxx"), std::string::npos) << what;
  EXPECT_NE(what.find("...: expected an integer 0..6"), std::string::npos) << what;
  EXPECT_LT(what.size(), 150u) << what;
  fs::remove_all(r.dir);
}

TEST(ReplayHeaderRules, TheHeaderTextMustBeAUtf8JsonObjectOfBoundedDepth) {
  WrittenRun r = written_run();
  const auto with_text = [&](const std::string& text) {
    ReplayParts p = r.parts;
    p.records[0].payload = text;
    return refusal(r.dir, p.bytes());
  };
  const std::string text = r.parts.records[0].payload;
  EXPECT_EQ(with_text("[1,2]"), "damaged: the header (record at byte 16) is a JSON array, not a JSON object");
  EXPECT_EQ(with_text("{\"format\":"),
            "damaged: the header (record at byte 16) is not valid JSON (a syntax error at byte 11 of its text)");
  EXPECT_EQ(with_text(""),
            "damaged: the header (record at byte 16) is not valid JSON (a syntax error at byte 1 of its text)");
  // A non-UTF-8 byte in the scenario's name ("rules-test" -> "rules\xfftest").
  std::string bad = text;
  const std::size_t name_at = bad.find("rules-test") + 5;
  bad[name_at] = '\xff';
  EXPECT_EQ(with_text(bad), "damaged: the header (record at byte 16) is not UTF-8 text: byte " +
                                std::to_string(name_at) + " of its JSON is 0xff");
  // A number beyond float64 ("record_rate_hz":1e400).
  std::string huge = text;
  huge.replace(huge.find("\"record_rate_hz\":50.0"), 21, "\"record_rate_hz\":1e400");
  EXPECT_EQ(
      with_text(huge),
      "damaged: the header (record at byte 16) is not valid JSON (a number in it is too large for a 64-bit float)");
  // Deep nesting in "extra": refused at the first level too deep, and a million levels do not
  // overflow the stack (nlohmann::json copies values recursively).
  const auto nested = [&](std::size_t levels) {
    std::string t = text;
    t.replace(t.find("\"extra\":{}"), 10,
              "\"extra\":{\"a\":" + std::string(levels, '[') + std::string(levels, ']') + "}");
    return t;
  };
  EXPECT_NO_THROW(ReplayReader([&] {
    ReplayParts p = r.parts;
    p.records[0].payload = nested(62);  // the header, "extra" and 62 arrays: 64 levels
    spit(r.dir / "deep_ok.ftr", p.bytes());
    return (r.dir / "deep_ok.ftr").string();
  }()));
  const std::size_t deep_at = text.find("\"extra\":{}") + 13 + 62;
  EXPECT_EQ(with_text(nested(63)),
            "damaged: the header (record at byte 16) nests JSON deeper than 64 levels (at byte " +
                std::to_string(deep_at) + " of its text)");
  EXPECT_NE(with_text(nested(1000000)).find("nests JSON deeper than 64 levels"), std::string::npos);
  fs::remove_all(r.dir);
}

TEST(ReplayHeaderRules, WhatTheWriterWritesAndReadersMayAddIsRead) {
  const WrittenRun r = written_run();
  const auto reads = [&](const std::string& bytes) {
    spit(r.dir / "ok.ftr", bytes);
    return ReplayReader((r.dir / "ok.ftr").string()).header();
  };
  // Unknown keys (a later minor version's additions) are ignored; "extra" may be left out.
  json h = r.parts.header();
  h["added_in_1_1"] = {{"anything", true}};
  ReplayParts p = r.parts;
  p.set_header(h);
  EXPECT_EQ(reads(p.bytes()), level1_header());
  h.erase("extra");
  p.set_header(h);
  EXPECT_EQ(reads(p.bytes()).extra, json::object());
  // A number may be written as an integer; a seed needs all 64 bits; a unit axis may be off by rounding.
  h = r.parts.header();
  h["record_rate_hz"] = 50;
  h["seed"] = std::numeric_limits<std::uint64_t>::max();
  h["rotor_axis"][1] = {0.0, std::sin(0.3), std::cos(0.3) * (1 + 1e-9)};
  p.set_header(h);
  const ReplayHeader back = reads(p.bytes());
  EXPECT_EQ(back.record_rate_hz, 50.0);
  EXPECT_EQ(back.seed, std::numeric_limits<std::uint64_t>::max());
  // The format's limits themselves: level 6, 4096 modules.
  h = r.parts.header();
  h["level"] = 6;
  p.set_header(h);
  EXPECT_EQ(reads(p.bytes()).level, 6);
  fs::remove_all(r.dir);
}

// The writer refuses each header the reader would refuse, with the same words.
TEST(ReplayHeaderRules, TheWriterRefusesWhatTheReaderWould) {
  const fs::path d = scratch();
  const std::vector<std::pair<std::function<void(ReplayHeader&)>, std::string>> cases = {
      {[](ReplayHeader& h) { h.record_rate_hz = -50; },
       "field \"record_rate_hz\" is -50.0: expected a positive number"},
      {[](ReplayHeader& h) { h.record_rate_hz = NAN; }, "field \"record_rate_hz\" is nan: expected a positive number"},
      {[](ReplayHeader& h) { h.duration_s = 0; }, "field \"duration_s\" is 0.0: expected a positive number"},
      {[](ReplayHeader& h) { h.duration_s = INFINITY; }, "field \"duration_s\" is inf: expected a positive number"},
      {[](ReplayHeader& h) { h.level = 99; }, "field \"level\" is 99: expected an integer 0..6"},
      {[](ReplayHeader& h) { h.modules = 0; }, "field \"modules\" is 0: expected an integer 1..4096"},
      {[](ReplayHeader& h) { h.modules = 65535; }, "field \"modules\" is 65535: expected an integer 1..4096"},
      {[](ReplayHeader& h) { h.rotor_radius_m = 0; }, "field \"rotor_radius_m\" is 0.0: expected a positive number"},
      {[](ReplayHeader& h) { h.rotor_hub_m[2][0] = NAN; },
       "field \"rotor_hub_m[2][0]\" is nan: expected a finite number"},
      {[](ReplayHeader& h) {
         h.rotor_axis[1] = {0, 0, 0.5};
       },
       "field \"rotor_axis[1]\" is [0.0,0.0,0.5]: expected a unit vector (its length is 0.5)"},
      {[](ReplayHeader& h) { h.rotor_spin[3] = 0; }, "field \"rotor_spin[3]\" is 0: expected +1 or -1"},
      {[](ReplayHeader& h) { h.payloads[1].module = 99; },
       "field \"payloads[1].module\" is 99: expected an integer 0..3 (a module of the 4 in the replay)"},
      {[](ReplayHeader& h) { h.payloads[0].vertex = 0; },
       "field \"payloads[0].vertex\" is 0: expected an integer 1..4"},
      {[](ReplayHeader& h) { h.payloads[0].mass_kg = -1; },
       "field \"payloads[0].mass_kg\" is -1.0: expected a positive number"},
      {[](ReplayHeader& h) { h.scenario = "bad\xff"; }, "field \"scenario\" is not UTF-8 text: byte 3 of it is 0xff"},
      {[](ReplayHeader& h) { h.payloads[1].name = std::string(1, '\xc3'); },
       "field \"payloads[1].name\" is not UTF-8 text: byte 0 of it is 0xc3"},
      {[](ReplayHeader& h) {
         h.extra = {{"note", "\xfe"}};
       },
       "field \"extra\" holds a string that is not UTF-8 text"},
      {[](ReplayHeader& h) { h.extra = json::array(); }, "field \"extra\" is []: expected a JSON object"},
      {[](ReplayHeader& h) {
         h.extra = {{"a", json::parse(std::string(63, '[') + std::string(63, ']'))}};
       },
       "field \"extra\" nests JSON deeper than the 64 levels a header may have"},
  };
  for (const auto& [change, message] : cases) {
    ReplayHeader h = level1_header();
    change(h);
    try {
      ReplayWriter w((d / "bad.ftr").string(), h);
      ADD_FAILURE() << "the writer accepted: " << message;
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()), "replay header: " + message);
    }
  }
  EXPECT_TRUE(fs::is_empty(d)) << "nothing written, not even a temporary";
  fs::remove_all(d);
}

TEST(ReplayEventRules, EventsAndFramesOutOfTimeOrderAreNamed) {
  const WrittenRun r = written_run();
  const std::vector<std::uint64_t> at = r.parts.offsets();
  const auto frame_at = [&](std::size_t k) { return std::to_string(at[r.parts.frame_record(k)]); };
  // The parts with event k at time t; the refusal is compared with `expected(offsets of those parts)`.
  const auto with_event_time = [&](std::size_t k, const json& t,
                                   const std::function<std::string(const ReplayParts&)>& expected) {
    ReplayParts p = r.parts;
    json e = p.event(k);
    e["t"] = t;
    p.set_event(k, e);
    EXPECT_EQ(refusal(r.dir, p.bytes()), expected(p)) << "event " << k << " at " << t;
  };
  const auto byte_of = [](const ReplayParts& p, std::size_t record) { return std::to_string(p.offsets()[record]); };
  // The fault (event 1, after frame 5 at 0.1 s) moved before that frame.
  with_event_time(1, 0.05, [&](const ReplayParts& p) {
    return "damaged: event 1 (record at byte " + byte_of(p, p.event_record(1)) +
           ") has time 0.05 s, earlier than frame 5 before it (0.1 s)";
  });
  // ... or past frame 6, which follows it.
  with_event_time(1, 0.5, [&](const ReplayParts& p) {
    return "damaged: frame 6 at byte " + byte_of(p, p.frame_record(6)) +
           " has time 0.12 s, earlier than event 1 before it (0.5 s)";
  });
  // The start event (before frame 0) later than frame 0: an event before the first frame in the
  // file may not be after it in time.
  with_event_time(0, 0.01, [&](const ReplayParts& p) {
    return "damaged: frame 0 at byte " + byte_of(p, p.frame_record(0)) +
           " has time 0 s, earlier than event 0 before it (0.01 s)";
  });
  with_event_time(0, -1, [&](const ReplayParts& p) {
    return "damaged: event 0 (record at byte " + byte_of(p, p.event_record(0)) +
           ") has time -1 s: expected a finite time of at least 0 s";
  });
  // The merge (event 3) earlier than the capture before it, both after frame 8 (0.16 s).
  {
    ReplayParts p = r.parts;
    json capture = p.event(2);
    capture["t"] = 0.1605;
    p.set_event(2, capture);
    json merge = p.event(3);
    merge["t"] = 0.1601;
    p.set_event(3, merge);
    EXPECT_EQ(refusal(r.dir, p.bytes()), "damaged: event 3 (record at byte " + byte_of(p, p.event_record(3)) +
                                             ") has time 0.1601 s, earlier than event 2 before it (0.1605 s)");
  }
  // A frame's time that is not finite, or goes back.
  const auto with_frame_time = [&](std::size_t k, double t) {
    ReplayParts p = r.parts;
    p.set_frame_time(k, t);
    return refusal(r.dir, p.bytes());
  };
  EXPECT_EQ(with_frame_time(3, NAN),
            "damaged: frame 3 at byte " + frame_at(3) + " has time nan s: expected a finite time of at least 0 s");
  EXPECT_EQ(with_frame_time(3, INFINITY),
            "damaged: frame 3 at byte " + frame_at(3) + " has time inf s: expected a finite time of at least 0 s");
  EXPECT_EQ(with_frame_time(0, -0.02),
            "damaged: frame 0 at byte " + frame_at(0) + " has time -0.02 s: expected a finite time of at least 0 s");
  EXPECT_EQ(with_frame_time(3, 0.04),
            "damaged: frame 3 at byte " + frame_at(3) + " has time 0.04 s, not after frame 2 before it (0.04 s)");
  fs::remove_all(r.dir);
}

TEST(ReplayEventRules, AnEventMustBeAUtf8JsonObjectWithAStringTypeAndANumberT) {
  const WrittenRun r = written_run();
  const std::vector<std::uint64_t> at = r.parts.offsets();
  const std::string where = "damaged: event 1 (record at byte " + std::to_string(at[r.parts.event_record(1)]) + ")";
  const auto with_text = [&](const std::string& text) {
    ReplayParts p = r.parts;
    p.records[p.event_record(1)].payload = text;
    return refusal(r.dir, p.bytes());
  };
  EXPECT_EQ(with_text(R"({"t":0.105,"type":5})"), where + ": field \"type\" is 5: expected a string");
  EXPECT_EQ(with_text(R"({"t":0.105})"), where + ": field \"type\" is missing");
  EXPECT_EQ(with_text(R"({"type":"fault"})"), where + ": field \"t\" is missing");
  EXPECT_EQ(with_text(R"({"t":"0.105","type":"fault"})"),
            where + ": field \"t\" is \"0.105\": expected a number (the time in s)");
  EXPECT_EQ(with_text(R"({"t":null,"type":"fault"})"),
            where + ": field \"t\" is null: expected a number (the time in s)");
  EXPECT_EQ(with_text(R"(["fault",0.105])"), where + " is a JSON array, not a JSON object");
  EXPECT_EQ(with_text(R"({"t":0.105,"type":"fault")"),
            where + " is not valid JSON (a syntax error at byte 26 of its text)");
  EXPECT_EQ(with_text(R"({"t":1e999,"type":"fault"})"),
            where + " is not valid JSON (a number in it is too large for a 64-bit float)");
  EXPECT_EQ(with_text("{\"t\":0.105,\"type\":\"fa\xc0\xafult\"}"),
            where + " is not UTF-8 text: byte 21 of its JSON is 0xc0");
  EXPECT_EQ(with_text(R"({"t":0.105,"type":"fault","x":)" + std::string(64, '[') + std::string(64, ']') + "}"),
            where + " nests JSON deeper than 64 levels (at byte 93 of its text)");
  EXPECT_NE(with_text(R"({"t":0.105,"type":"fault","x":)" + std::string(4000000, '[') + std::string(4000000, ']') + "}")
                .find("nests JSON deeper than 64 levels"),
            std::string::npos);
  fs::remove_all(r.dir);
}

TEST(ReplayEventRules, WhatTheWriterAllowsIsRead) {
  const fs::path d = scratch();
  {
    ReplayWriter w((d / "late.ftr").string(), level1_header());
    std::vector<double> pose(28, 0.0), speed(16, 0.0);
    std::vector<std::uint16_t> body(4, 0);
    std::vector<std::uint8_t> flags(16, 0);
    w.write_event(0.0, {{"type", "a"}});
    w.write_event(0.0, {{"type", "b"}});           // events at one time
    w.write_frame(0.0, pose, body, speed, flags);  // a frame at the time of the events before it
    w.write_event(0.0, {{"type", "c"}});           // and an event at the time of the frame before it
    w.write_frame(0.02, pose, body, speed, flags);
    w.write_event(7.5, {{"type", "after the last frame"}});  // any time after the last frame
    w.finish("ok");
  }
  const ReplayReader r((d / "late.ftr").string());
  ASSERT_EQ(r.events().size(), 4u);
  EXPECT_EQ(r.events()[3].t_s, 7.5);
  EXPECT_EQ(r.duration_s(), 0.02);
  fs::remove_all(d);
}

TEST(ReplayEventRules, TheWriterRefusesWhatTheReaderWould) {
  const fs::path d = scratch();
  ReplayWriter w((d / "run.ftr").string(), level1_header());
  std::vector<double> pose(28, 0.0), speed(16, 0.0);
  std::vector<std::uint16_t> body(4, 0);
  std::vector<std::uint8_t> flags(16, 0);
  const std::string path = (d / "run.ftr").string();
  const auto refused = [&](const std::function<void()>& write) {
    try {
      write();
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(refused([&] {
              w.write_event(-1.0, {{"type", "early"}});
            }),
            path + ": event 0 has time -1 s: expected a finite time of at least 0 s");
  EXPECT_EQ(refused([&] {
              w.write_event(NAN, {{"type", "never"}});
            }),
            path + ": event 0 has time nan s: expected a finite time of at least 0 s");
  EXPECT_EQ(refused([&] { w.write_frame(-0.5, pose, body, speed, flags); }),
            path + ": frame 0 has time -0.5 s: expected a finite time of at least 0 s");
  EXPECT_EQ(refused([&] {
              w.write_event(0.0, {{"type", 5}});
            }),
            path + ": event 0: field \"type\" is 5: expected a string");
  EXPECT_EQ(refused([&] { w.write_event(0.0, {{"kind", "untyped"}}); }), path + ": event 0: field \"type\" is missing");
  EXPECT_EQ(refused([&] { w.write_event(0.0, json::array({"merge"})); }),
            path + ": event 0 is a JSON array, not a JSON object with a string \"type\"");
  EXPECT_EQ(refused([&] {
              w.write_event(0.0, {{"type", "bad\xff"}});
            }),
            path + ": event 0: field \"type\" is not UTF-8 text: byte 3 of it is 0xff");
  EXPECT_EQ(refused([&] {
              w.write_event(0.0, {{"type", "x"}, {"why", "\xff"}});
            }),
            path + ": event 0 holds a string that is not UTF-8 text");
  EXPECT_EQ(refused([&] {
              w.write_event(0.0, {{"type", "x"}, {"deep", json::parse(std::string(64, '[') + std::string(64, ']'))}});
            }),
            path + ": event 0 nests JSON deeper than 64 levels");
  w.write_frame(0.1, pose, body, speed, flags);
  EXPECT_EQ(refused([&] {
              w.write_event(0.05, {{"type", "late"}});
            }),
            path + ": event 0 has time 0.05 s, earlier than frame 0 before it (0.1 s)");
  w.write_event(0.2, {{"type", "x"}});
  EXPECT_EQ(refused([&] { w.write_frame(0.15, pose, body, speed, flags); }),
            path + ": frame 1 has time 0.15 s, earlier than event 0 before it (0.2 s)");
  EXPECT_EQ(refused([&] { w.finish("ok\xff"); }), path + ": the final status is not UTF-8 text: byte 2 of it is 0xff");
  EXPECT_FALSE(fs::exists(d / "run.ftr"));
  w.finish("ok");  // a refused status leaves the writer as it was
  const ReplayReader r((d / "run.ftr").string());
  EXPECT_EQ(r.frame_count(), 1u);
  EXPECT_EQ(r.events().size(), 1u);
  fs::remove_all(d);
}

TEST(ReplayStrings, ANonUtf8StatusIsDamage) {
  WrittenRun r = written_run();
  ReplayParts p = r.parts;
  p.status =
      "crash\xe9"
      "d";  // Latin-1, not UTF-8
  EXPECT_EQ(refusal(r.dir, p.bytes()), "damaged: the trailer (record at byte " + std::to_string(p.trailer_at()) +
                                           ") has a final status that is not UTF-8 text: byte 5 of it is 0xe9");
  fs::remove_all(r.dir);
}

TEST(ReplayStrings, ControlCharactersInValidUtf8AreReadAsTheyAre) {
  // They are text: escaping them is for whoever prints them (ftasim replay info does).
  const fs::path d = scratch();
  ReplayHeader h = level1_header();
  h.scenario = "\x1b[31mred\x1b[0m\n\u009b2J";
  write_run(d / "run.ftr", h, "ok\x07");
  const ReplayReader r((d / "run.ftr").string());
  EXPECT_EQ(r.header().scenario, h.scenario);
  EXPECT_EQ(r.status(), "ok\x07");
  fs::remove_all(d);
}

TEST(ReplayMessages, TheFooterSaysWhatItsOffsetPointsAt) {
  const WrittenRun r = written_run();
  const std::size_t size = r.bytes.size(), footer = size - 16;
  const std::uint64_t trailer = r.parts.trailer_at();
  const std::vector<std::uint64_t> at = r.parts.offsets();
  const auto pointing_at = [&](std::uint64_t offset) {
    std::string b = r.bytes;
    std::memcpy(b.data() + footer, &offset, 8);
    return refusal(r.dir, b);
  };
  const auto says = [&](std::uint64_t offset, const std::string& what) {
    return "damaged: the footer at byte " + std::to_string(footer) + " says the trailer is at byte " +
           std::to_string(offset) + ", which is " + what + ", not a trailer record (the trailer is at byte " +
           std::to_string(trailer) + ")";
  };
  const std::uint64_t frame3 = at[r.parts.frame_record(3)], event2 = at[r.parts.event_record(2)];
  EXPECT_EQ(pointing_at(frame3), says(frame3, "frame 3"));
  EXPECT_EQ(pointing_at(event2), says(event2, "event 2"));
  EXPECT_EQ(pointing_at(16), says(16, "the header"));
  EXPECT_EQ(pointing_at(4), says(4, "inside the preamble"));
  EXPECT_EQ(pointing_at(frame3 + 8), says(frame3 + 8, "not the start of a frame, an event or the header"));
  EXPECT_EQ(pointing_at(1u << 30), says(1u << 30, "past the end of the file (" + std::to_string(size) + " bytes)"));
  // The end marker itself changed; bytes after the footer.
  std::string b = r.bytes;
  b[size - 1] = 'X';
  EXPECT_EQ(refusal(r.dir, b), "damaged: the end marker at byte " + std::to_string(size - 8) + " is not FTREPEND");
  EXPECT_EQ(refusal(r.dir, r.bytes + std::string(8, '\0')),
            "damaged: 8 stray bytes after the footer (the trailer's footer is at byte " + std::to_string(footer) +
                ", so the file should end at byte " + std::to_string(size) + ")");
  EXPECT_EQ(refusal(r.dir, r.bytes.substr(0, size - 5), ReplayProblem::Truncated),
            "truncated: the file ends inside the footer at byte " + std::to_string(footer) +
                " (the trailer's offset and the end marker, 16 bytes; 11 are there)");
  fs::remove_all(r.dir);
}

TEST(ReplayMessages, TheTrailerSaysWhichCountOrIndexEntryDisagrees) {
  const WrittenRun r = written_run();
  const std::string t = r.parts.trailer(),
                    where = "damaged: the trailer (record at byte " + std::to_string(r.parts.trailer_at()) + ") ";
  const std::vector<std::uint64_t> at = r.parts.offsets();
  const auto with = [&](std::size_t offset, std::uint64_t value) {
    std::string changed = t;
    std::memcpy(changed.data() + offset, &value, 8);
    return refusal(r.dir, r.parts.bytes(changed));
  };
  EXPECT_EQ(with(0, 11), where + "counts 11 frames and 5 events, but the file holds 12 and 5");
  EXPECT_EQ(with(8, 6), where + "counts 12 frames and 6 events, but the file holds 12 and 5");
  const std::uint64_t frame2 = at[r.parts.frame_record(2)], event4 = at[r.parts.event_record(4)];
  EXPECT_EQ(with(16 + 8 * 2, frame2 + 8), where + "has frame 2 at byte " + std::to_string(frame2 + 8) +
                                              " in its index, but it is at byte " + std::to_string(frame2));
  EXPECT_EQ(with(16 + 8 * (12 + 4), 16),
            where + "has event 4 at byte 16 in its index, but it is at byte " + std::to_string(event4));
  std::string longer = t;
  const std::uint32_t length = 99;
  std::memcpy(longer.data() + 16 + 8 * 17, &length, 4);
  EXPECT_EQ(refusal(r.dir, r.parts.bytes(longer)),
            where + "gives its status a length of 99 bytes, but 2 bytes follow the length");
  EXPECT_EQ(refusal(r.dir, r.parts.bytes(t.substr(0, 12))),
            where + "is 12 bytes long, too short for its counts and status length (20 bytes)");
  EXPECT_EQ(refusal(r.dir, r.parts.bytes(t.substr(0, 40))),
            where + "is 40 bytes long, too short for an index of 12 frames and 5 events (156 bytes)");
  fs::remove_all(r.dir);
}

TEST(ReplayMessages, RecordsAreNamedWithTheirByte) {
  const WrittenRun r = written_run();
  const std::vector<std::uint64_t> at = r.parts.offsets();
  {  // The first record not the header.
    ReplayParts p = r.parts;
    std::swap(p.records[0], p.records[1]);  // event 0 first
    EXPECT_EQ(refusal(r.dir, p.bytes()), "damaged: the first record (at byte 16) is event 0, not the header");
  }
  {  // A second header.
    ReplayParts p = r.parts;
    p.records.insert(p.records.begin() + 3, p.records[0]);
    EXPECT_EQ(refusal(r.dir, p.bytes()), "damaged: a second header at byte " + std::to_string(p.offsets()[3]) +
                                             " (the header is the first record, at byte 16)");
  }
  {  // A frame of the wrong length; a frame out of sequence.
    ReplayParts p = r.parts;
    p.records[p.frame_record(4)].payload += std::string(8, '\0');
    EXPECT_EQ(refusal(r.dir, p.bytes()), "damaged: frame 4 at byte " + std::to_string(at[p.frame_record(4)]) +
                                             " has length 216, not the 208 bytes of a frame of 4 modules");
    p = r.parts;
    p.records[p.frame_record(4)].seq = 7;
    EXPECT_EQ(refusal(r.dir, p.bytes()), "damaged: frame 7 at byte " + std::to_string(at[p.frame_record(4)]) +
                                             " is out of sequence (expected frame 4)");
  }
  {  // A record of a later version with a bad checksum, named by its tag (escaped: tags are bytes).
    ReplayParts p = r.parts;
    p.records.insert(p.records.begin() + 2, {"X\nT\x1b", 0, "hello"});
    std::string b = p.bytes();
    b[p.offsets()[2] + 16] ^= 1;
    EXPECT_EQ(refusal(r.dir, b),
              "damaged: checksum mismatch in record \"X\\nT\\x1b\" at byte " + std::to_string(p.offsets()[2]));
  }
  {  // In a finished file, a length that runs past the end (its checksum cannot be checked).
    std::string b = r.bytes;
    const std::uint64_t event3 = at[r.parts.event_record(3)];
    const std::uint32_t length = 1u << 20;
    std::memcpy(b.data() + event3 + 8, &length, 4);
    EXPECT_EQ(refusal(r.dir, b), "damaged: event 3 at byte " + std::to_string(event3) +
                                     " runs past the end of the file (" + std::to_string(b.size()) +
                                     " bytes), though the file ends with a footer pointing at "
                                     "a trailer (at byte " +
                                     std::to_string(r.parts.trailer_at()) + ")");
    const std::uint32_t huge = 1u << 25;
    std::memcpy(b.data() + event3 + 8, &huge, 4);
    EXPECT_EQ(refusal(r.dir, b), "damaged: event 3 at byte " + std::to_string(event3) +
                                     " has length 33554432, more than the 16 MiB an event may be");
  }
  {  // Version 0; a damaged preamble.
    ReplayParts p = r.parts;
    p.major = 0;
    EXPECT_EQ(refusal(r.dir, p.bytes()),
              "damaged: the preamble gives format version 0, which does not exist (versions start at 1)");
    std::string b = r.bytes;
    b[9] ^= 0x01;
    EXPECT_EQ(refusal(r.dir, b),
              "damaged: checksum mismatch in the preamble at byte 0 (its bytes 12..15 do not match bytes 0..11)");
  }
  fs::remove_all(r.dir);
}

// Opens `path` in a thread and waits at most 5 s: a reader that blocks fails the test instead of hanging it.
std::string refusal_within_seconds(const std::string& path) {
  auto opened = std::async(std::launch::async, [path]() -> std::string {
    try {
      ReplayReader r(path);
      return "opened";
    } catch (const ReplayError& e) {
      return e.problem() == ReplayProblem::Unreadable ? std::string(e.what())
                                                      : "wrong problem: " + std::string(e.what());
    }
  });
  if (opened.wait_for(std::chrono::seconds(5)) == std::future_status::timeout) {
    // Release the reader blocked in open(): a writer on the FIFO lets the open return.
    const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK);
    ADD_FAILURE() << path << ": the reader did not return within 5 s";
    opened.wait();
    if (fd >= 0) ::close(fd);
    return "blocked";
  }
  return opened.get();
}

TEST(ReplayReaderInput, OnlyRegularFilesAreOpenedAndNothingBlocks) {
  const fs::path d = scratch();
  const std::string fifo = (d / "pipe.ftr").string();
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  EXPECT_EQ(refusal_within_seconds(fifo), fifo + ": is a FIFO, not a regular file");
  EXPECT_EQ(refusal_within_seconds("/dev/zero"), "/dev/zero: is a character device, not a regular file");
  EXPECT_EQ(refusal_within_seconds("/dev/null"), "/dev/null: is a character device, not a regular file");
  EXPECT_EQ(refusal_within_seconds(d.string()), d.string() + ": is a folder, not a file");
  EXPECT_EQ(refusal_within_seconds((d / "none.ftr").string()),
            (d / "none.ftr").string() + ": cannot open file: No such file or directory");
  const std::string socket_path = (d / "sock.ftr").string();
  {
    const ftasim::testing::BoundSocket socket(socket_path);
    ASSERT_TRUE(socket.ok());
    EXPECT_EQ(refusal_within_seconds(socket_path), socket_path + ": is a socket, not a regular file");
  }
  fs::remove_all(d);
}

}  // namespace
