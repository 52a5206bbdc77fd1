// Tests of the scenario loader's `obstacles` section: boxes and cylinders read, their errors, bodies that start inside one, and the resolved file.
#include "tools/scenario/scenario_loader.h"

#include <gtest/gtest.h>

#include <string>

#include <fmt/format.h>

#include "engine/initial_contacts.h"
#include "tests/tools/scenario/scenario_error_text.h"
#include "tools/scenario/scenario_writer.h"

namespace ftasim::scenario {
namespace {

const std::string kHead = "format: ftasim/1\n";

using testing::error_of;

TEST(ScenarioLoaderObstacles, ReadsBoxesAndCylinders) {
  const Scenario s = parse_scenario(kHead +
                                        "obstacles:\n"
                                        "  - {shape: box, centre_m: [4, -2, 1], size_m: [2, 0.5, 2], yaw_deg: 30}\n"
                                        "  - {shape: cylinder, centre_m: [0, 3, 3], radius_m: 0.3, height_m: 6}\n"
                                        "  - {shape: box, centre_m: [-4, 0, 0.5], size_m: [1, 1, 1]}\n",
                                    "x.yaml");
  ASSERT_EQ(s.obstacles.size(), 3u);
  EXPECT_EQ(s.obstacles[0].shape, ObstacleShape::Box);
  EXPECT_EQ(s.obstacles[0].centre_m, (std::array<double, 3>{4, -2, 1}));
  EXPECT_EQ(s.obstacles[0].size_m, (std::array<double, 3>{2, 0.5, 2}));
  EXPECT_EQ(s.obstacles[0].yaw_deg, 30.0);
  EXPECT_EQ(s.obstacles[1].shape, ObstacleShape::Cylinder);
  EXPECT_EQ(s.obstacles[1].radius_m, 0.3);
  EXPECT_EQ(s.obstacles[1].height_m, 6.0);
  EXPECT_EQ(s.obstacles[2].yaw_deg, 0.0);  // the default
  EXPECT_TRUE(parse_scenario(kHead, "x.yaml").obstacles.empty());
}

TEST(ScenarioLoaderObstacles, TheResolvedFileReadsBackTheSame) {
  const Scenario s = parse_scenario(kHead +
                                        "obstacles:\n"
                                        "  - {shape: box, centre_m: [4, -2, 1], size_m: [2, 0.5, 2], yaw_deg: 30}\n"
                                        "  - {shape: cylinder, centre_m: [0, 3, 3], radius_m: 0.3, height_m: 6}\n",
                                    "x.yaml");
  const std::string text = resolved_yaml(s);
  Scenario again = parse_scenario(text, "x.yaml");
  again.source = s.source;
  again.name = s.name;
  EXPECT_EQ(again.obstacles, s.obstacles);
  // No obstacles: no section (a file without them resolves as before).
  EXPECT_EQ(resolved_yaml(parse_scenario(kHead, "x.yaml")).find("obstacles"), std::string::npos);
}

TEST(ScenarioLoaderObstacles, EachMistakeNamesItsKey) {
  EXPECT_EQ(error_of(kHead + "obstacles:\n  - {centre_m: [0, 0, 1], size_m: [1, 1, 1]}\n"),
            "x.yaml:3:5: obstacles[0].shape: required key is missing");
  EXPECT_NE(error_of(kHead + "obstacles:\n  - {shape: sphere, centre_m: [0, 0, 1]}\n").find("obstacles[0].shape: expected one of"),
            std::string::npos);
  EXPECT_EQ(error_of(kHead + "obstacles:\n  - {shape: box, centre_m: [0, 0, 1]}\n"),
            "x.yaml:3:5: obstacles[0].size_m: required key is missing");
  EXPECT_NE(error_of(kHead + "obstacles:\n  - {shape: box, centre_m: [0, 0, 1], size_m: [1, 0, 1]}\n")
                .find("obstacles[0].size_m[1]: expected a number from 0.01 to 1000 m"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "obstacles:\n  - {shape: box, centre_m: [0, 0, 1], size_m: [1, 1, 1], radius_m: 1}\n")
                .find("obstacles[0].radius_m: a box has no `radius_m`"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "obstacles:\n  - {shape: cylinder, centre_m: [0, 0, 1], radius_m: 1, height_m: 2, yaw_deg: 5}\n")
                .find("obstacles[0].yaw_deg: a cylinder has no `yaw_deg`"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "obstacles:\n  - {shape: cylinder, centre_m: [0, 0, 1], radius_m: 1, hieght_m: 2}\n")
                .find("obstacles[0]: unknown key \"hieght_m\""),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "obstacles:\n  - {shape: cylinder, centre_m: [0, 0, -2], radius_m: 1, height_m: 2}\n")
                .find("obstacles[0].centre_m: the obstacle lies wholly under the ground (its top at z = -1 m)"),
            std::string::npos);
  EXPECT_NE(error_of(kHead + "obstacles: {shape: box}\n").find("obstacles: expected a list"), std::string::npos);
}

// Not even resting on one: a flying body strikes what it touches, and bodies land on the ground only.
// (Bullet's hull meets a face about 3 mm below where the vertices say, as on the ground: 4 mm
// under the resting height it touches.)
TEST(ScenarioLoaderObstacles, ABodyMayNotStartOnAnObstacle) {
  const Scenario free_start = parse_scenario(kHead, "x.yaml");
  const double rest_z = engine::resting_centre_height_m(free_start.module, 0, {0, 0, 0});
  const std::string on_box = kHead + "obstacles:\n  - {shape: box, centre_m: [0, 0, 0.5], size_m: [2, 2, 1]}\ninitial:\n"
                                     "  - {position_m: [0, 0, " + fmt::format("{}", 1.0 + rest_z - 0.004) + "]}\n";
  const std::string message = error_of(on_box);
  EXPECT_NE(message.find("initial[0]: starts against obstacles[0]"), std::string::npos) << message;
  EXPECT_NE(message.find("a body may not start touching an obstacle"), std::string::npos) << message;
  // A centimetre above it: clear.
  EXPECT_EQ(error_of(kHead + "obstacles:\n  - {shape: box, centre_m: [0, 0, 0.5], size_m: [2, 2, 1]}\ninitial:\n"
                             "  - {position_m: [0, 0, " + fmt::format("{}", 1.01 + rest_z) + "]}\n"),
            "(no error)");
}

TEST(ScenarioLoaderObstacles, ABodyMayNotStartInsideAnObstacle) {
  // The default start: the module's lowest point 1 m up, its centre above the origin.
  const std::string message =
      error_of(kHead + "obstacles:\n  - {shape: box, centre_m: [5, 5, 1], size_m: [1, 1, 2]}\n"
                       "  - {shape: cylinder, centre_m: [0, 0, 1], radius_m: 0.5, height_m: 2.5}\n");
  EXPECT_NE(message.find("initial[0]: starts"), std::string::npos) << message;
  EXPECT_NE(message.find("starts against obstacles[1]"), std::string::npos) << message;
  // Beside it, touching nothing: fine.
  EXPECT_EQ(error_of(kHead + "obstacles:\n  - {shape: cylinder, centre_m: [3, 0, 1], radius_m: 0.5, height_m: 2.5}\n"),
            "(no error)");
}

}  // namespace
}  // namespace ftasim::scenario
