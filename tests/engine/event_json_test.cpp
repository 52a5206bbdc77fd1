// Tests of engine/event_json: each event type's line, its keys and numbers as events.jsonl documents them.
#include "engine/event_json.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace ftasim::engine {
namespace {

TEST(EventJson, EachTypeHasItsDocumentedLine) {
  EXPECT_EQ(event_json(event::Start{0.0, 2, 8, 32}), R"({"type":"start","t":0,"bodies":2,"modules":8,"rotors":32})");
  EXPECT_EQ(event_json(event::Waypoint{1.5, BodyId{3}, 2}), R"({"type":"waypoint","t":1.5,"body":3,"waypoint":2})");
  EXPECT_EQ(event_json(event::Capture{2.0, {BodyId{0}, BodyId{1}}, 0.01, 0.002, 0.5, 0.1}),
            R"({"type":"capture","t":2,"bodies":[0,1],"gap_m":0.01,"lateral_m":0.002,"attitude_deg":0.5,"closing_speed_m_s":0.1})");
  EXPECT_EQ(event_json(event::Release{3.25, {BodyId{4}, BodyId{2}}, "timeout", -0.001}),
            R"({"type":"release","t":3.25,"bodies":[4,2],"why":"timeout","gap_m":-0.001})");
  EXPECT_EQ(event_json(event::BackedOff{4.0, {BodyId{4}, BodyId{2}}, 0.3}),
            R"({"type":"backed_off","t":4,"bodies":[4,2],"gap_m":0.3})");
  EXPECT_EQ(event_json(event::Latch{5.0, {BodyId{0}, BodyId{1}}, 1e-4, 2e-4, 0.25}),
            R"({"type":"latch","t":5,"bodies":[0,1],"gap_m":0.0001,"lateral_m":0.0002,"attitude_deg":0.25})");
  EXPECT_EQ(event_json(event::End{6.0, RunStatus::LostControl, kNoBody, "tilt 91 deg"}),
            R"({"type":"end","t":6,"status":"lost_control","body":-1,"why":"tilt 91 deg"})");
}

TEST(EventJson, AMergeListsItsPortsModulesAndMomenta) {
  event::Merge m;
  m.t_s = 7.125;
  m.bodies = {BodyId{0}, BodyId{1}};
  m.body = BodyId{4};
  m.level = 1;
  assembly::Port p;
  p.level = 1;
  p.module_a = assembly::ModuleId{0};
  p.module_b = assembly::ModuleId{1};
  p.vertex_a = 1;
  p.vertex_b = 0;
  m.ports = {p, p};
  m.modules = {assembly::ModuleId{0}, assembly::ModuleId{1}};
  m.correction_m = 0.003;
  m.linear_momentum_before = {1, 2, 3};
  m.linear_momentum_after = {1, 2, 3.5};
  const nlohmann::json j = nlohmann::json::parse(event_json(m));
  EXPECT_EQ(j["type"], "merge");
  EXPECT_EQ(j["t"], 7.125);
  EXPECT_EQ(j["bodies"], nlohmann::json::parse("[0,1]"));
  EXPECT_EQ(j["body"], 4);
  ASSERT_EQ(j["ports"].size(), 2u);
  EXPECT_EQ(j["ports"][0]["modules"], nlohmann::json::parse("[0,1]"));
  EXPECT_EQ(j["ports"][0]["vertices"], nlohmann::json::parse("[2,1]"));  // vertices are 1-based in the outputs
  EXPECT_EQ(j["modules"], nlohmann::json::parse("[0,1]"));
  EXPECT_EQ(j["linear_momentum_after"][2], 3.5);
  EXPECT_EQ(j["correction_m"], 0.003);
}

TEST(EventJson, TimesAndTypesOfTheVariant) {
  const Event e = event::Waypoint{2.5, BodyId{1}, 0};
  EXPECT_EQ(event_time_s(e), 2.5);
  EXPECT_EQ(event_type(e), "waypoint");
  EXPECT_EQ(event_type(Event{event::BackedOff{}}), "backed_off");
  EXPECT_EQ(event_type(Event{event::End{}}), "end");
  // Numbers round-trip: the recorder parses the line again for the replay's event block.
  const double awkward = 0.1 + 0.2;
  const nlohmann::json j = nlohmann::json::parse(event_json(event::Waypoint{awkward, BodyId{0}, 0}));
  EXPECT_EQ(j["t"].get<double>(), awkward);
}

}  // namespace
}  // namespace ftasim::engine
