// Tests of the scenario loader's take-off and landing keys: initial[i].on_ground, waypoint land, sim.landing_* and stop_on_crash.
#include "tools/scenario/scenario_loader.h"

#include <gtest/gtest.h>

#include <string>

#include "engine/initial_contacts.h"
#include "tests/tools/scenario/scenario_error_text.h"

namespace ftasim::scenario {
namespace {

const std::string kHead = "format: ftasim/1\n";

using testing::error_of;

TEST(ScenarioLoaderGround, DefaultsAreInTheAirWithTheDocumentedLandingEnvelope) {
  const Scenario s = parse_scenario(kHead, "x.yaml");
  EXPECT_FALSE(s.initial[0].on_ground);
  EXPECT_EQ(s.sim.landing_speed_m_s, 0.5);
  EXPECT_EQ(s.sim.landing_tilt_deg, 15.0);
  EXPECT_FALSE(s.sim.stop_on_crash);
}

TEST(ScenarioLoaderGround, OnGroundPutsTheLowestColliderOnTheGround) {
  const Scenario s = parse_scenario(
      kHead + "assembly: {level: 1}\ninitial:\n  - {level: 1, position_m: [2, -1], on_ground: true, rpy_deg: [0, 0, 30]}\n",
      "x.yaml");
  const InitialBody& b = s.initial[0];
  EXPECT_TRUE(b.on_ground);
  EXPECT_EQ(b.position_m[0], 2.0);
  EXPECT_EQ(b.position_m[1], -1.0);
  const double rest = engine::resting_centre_height_m(s.module, 1, b.rpy_deg);
  EXPECT_EQ(b.position_m[2], rest);
  // Independently: the lowest vertex of the 1-assembly (flat on its base at zero roll and pitch)
  // is a third of the assembly's circumradius below its centre, the margin above the ground.
  EXPECT_NEAR(b.position_m[2] - 0.002, engine::lowest_point_below_centre_m(s.module, 1, {0, 0, 0}) * -1.0, 1e-12);
  // Without position_m it rests at the origin; a z that is the resting height is accepted.
  const Scenario here = parse_scenario(kHead + "initial:\n  - {level: 0, on_ground: true}\n", "x.yaml");
  EXPECT_EQ(here.initial[0].position_m[0], 0.0);
  EXPECT_EQ(here.initial[0].position_m[2], engine::resting_centre_height_m(here.module, 0, {0, 0, 0}));
  const std::string z = std::to_string(here.initial[0].position_m[2]);
  EXPECT_EQ(error_of(kHead + "initial:\n  - {level: 0, on_ground: true, position_m: [1, 1, " + z + "]}\n"), "(no error)");
}

TEST(ScenarioLoaderGround, OnGroundRefusesAHeightThatIsNotTheRestingOne) {
  const std::string message = error_of(kHead + "initial:\n  - {level: 0, on_ground: true, position_m: [1, 1, 3]}\n");
  EXPECT_NE(message.find("x.yaml:3:52: initial[0].position_m[2]: with on_ground: true the body rests with its centre at z = "),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("give position_m as [x, y]"), std::string::npos) << message;
  EXPECT_EQ(error_of(kHead + "initial:\n  - {level: 0, position_m: [1, 1]}\n"),
            "x.yaml:3:16: initial[0].position_m: expected a list of 3 numbers, got 2 items");
  EXPECT_NE(error_of(kHead + "initial:\n  - {level: 0, on_ground: true, position_m: [1]}\n").find("initial[0].position_m: expected a list of 2 numbers [x, y]"),
            std::string::npos);
  EXPECT_EQ(error_of(kHead + "initial:\n  - {level: 0, on_ground: yes}\n"),
            "x.yaml:3:16: initial[0].on_ground: expected one of true, false, got yes");
}

TEST(ScenarioLoaderGround, LandingWaypointsAndTheLandingEnvelope) {
  const Scenario s = parse_scenario(kHead +
                                        "initial:\n  - level: 0\n    position_m: [0, 0, 2]\n    waypoints:\n"
                                        "      - {t_s: 1, position_m: [1, 0, 2]}\n"
                                        "      - {t_s: 3, position_m: [1, 0, 2], land: true}\n"
                                        "sim: {landing_speed_m_s: 0.3, landing_tilt_deg: 10, stop_on_crash: true}\n",
                                    "x.yaml");
  ASSERT_EQ(s.initial[0].waypoints.size(), 2u);
  EXPECT_FALSE(s.initial[0].waypoints[0].land);
  EXPECT_TRUE(s.initial[0].waypoints[1].land);
  EXPECT_EQ(s.sim.landing_speed_m_s, 0.3);
  EXPECT_EQ(s.sim.landing_tilt_deg, 10.0);
  EXPECT_TRUE(s.sim.stop_on_crash);
  EXPECT_EQ(error_of(kHead + "sim: {landing_speed_m_s: 0}\n"),
            "x.yaml:2:7: sim.landing_speed_m_s: expected a number from 0.001 to 100 m/s, got 0");
  EXPECT_EQ(error_of(kHead + "sim: {landing_tilt_deg: 95}\n"),
            "x.yaml:2:7: sim.landing_tilt_deg: expected a number from 0 to 90 degrees, got 95");
  EXPECT_EQ(error_of(kHead + "sim: {stop_on_crash: 1}\n"),
            "x.yaml:2:7: sim.stop_on_crash: expected one of true, false, got 1");
  EXPECT_EQ(error_of(kHead + "initial:\n  - level: 0\n    waypoints:\n      - {t_s: 1, land: no}\n"),
            "x.yaml:5:18: initial[0].waypoints[0].land: expected one of true, false, got no");
}

}  // namespace
}  // namespace ftasim::scenario
