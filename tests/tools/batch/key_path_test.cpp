// Tests of tools/batch/key_path: parsing and its errors, [*] expanded over the lists a scenario has, scalars set with the maps and entries on the way made, and a scenario reloaded with the value in it.
#include "tools/batch/key_path.h"

#include <gtest/gtest.h>

#include "tools/scenario/scenario_loader.h"
#include "tools/scenario/scenario_writer.h"

namespace ftasim::batch {
namespace {

TEST(KeyPath, ParsesNamesIndicesAndStars) {
  const KeyPath p = parse_key_path("uncertainty.modules[*].thrust_factor[2]");
  ASSERT_EQ(p.size(), 5u);
  EXPECT_EQ(p[0], (KeyStep{KeyStep::Kind::Key, "uncertainty", 0}));
  EXPECT_EQ(p[2].kind, KeyStep::Kind::All);
  EXPECT_EQ(p[4], (KeyStep{KeyStep::Kind::Index, "", 2}));
  EXPECT_EQ(key_path_text(p), "uncertainty.modules[*].thrust_factor[2]");
  for (const auto& [bad, message] : {std::pair{"", "expected a key name at character 1"}, std::pair{"a..b", "expected a key name at character 3"},
                                     std::pair{"a[x]", "expected an index (0 to 999999999) or * at character 3"},
                                     std::pair{"a[1", "expected ] at character 4"}, std::pair{"a b", "unexpected ' ' at character 2"},
                                     std::pair{"2a", "expected a key name at character 1"}}) {
    try {
      parse_key_path(bad);
      ADD_FAILURE() << bad << " parsed";
    } catch (const KeyPathError& e) {
      EXPECT_NE(std::string(e.what()).find(message), std::string::npos) << e.what();
    }
  }
}

TEST(KeyPath, StarsExpandOverTheListsThereInOrder) {
  const YAML::Node root = YAML::Load("initial:\n  - {position_m: [0, 0, 1]}\n  - {position_m: [1, 0, 1]}\n  - {position_m: [2, 0, 1]}\n");
  const std::vector<KeyPath> all = expand(root, parse_key_path("initial[*].position_m[*]"));
  ASSERT_EQ(all.size(), 9u);
  EXPECT_EQ(key_path_text(all[0]), "initial[0].position_m[0]");
  EXPECT_EQ(key_path_text(all[8]), "initial[2].position_m[2]");
  EXPECT_EQ(expand(root, parse_key_path("sim.seed")).size(), 1u);  // no star: itself, present or not
  EXPECT_THROW(expand(root, parse_key_path("payloads[*].mass_kg")), KeyPathError);
}

TEST(KeyPath, SettingMakesTheMapsAndEntriesOnTheWay) {
  YAML::Node root = YAML::Load("sim: {duration_s: 5}\ninitial: [{level: 0}]\n");
  set_scalar(root, parse_key_path("sim.seed"), "42");
  set_scalar(root, parse_key_path("uncertainty.modules[2].thrust_factor"), "[0.9, 1, 1, 1]");
  set_scalar(root, parse_key_path("initial[0].position_m"), "[0, 0, 3]");
  EXPECT_EQ(root["sim"]["seed"].as<std::string>(), "42");
  EXPECT_EQ(root["sim"]["duration_s"].as<std::string>(), "5");
  ASSERT_TRUE(root["uncertainty"]["modules"].IsSequence());
  EXPECT_EQ(root["uncertainty"]["modules"].size(), 3u);
  EXPECT_TRUE(root["uncertainty"]["modules"][0].IsMap());
  EXPECT_THROW(set_scalar(root, parse_key_path("sim.seed.x"), "1"), KeyPathError);
  EXPECT_THROW(set_scalar(root, parse_key_path("initial.level"), "1"), KeyPathError);
  EXPECT_THROW(set_scalar(root, parse_key_path("sim[0]"), "1"), KeyPathError);
}

// Into the resolved file of a scenario and back through the loader: the value is where the path
// says, every other value as it was.
TEST(KeyPath, AScenarioReloadsWithTheValueSet) {
  // Every module's entry written out (the resolved file lists each one's factors), as a batch
  // prepares its base before setting values.
  const scenario::Scenario base =
      scenario::parse_scenario("format: ftasim/1\nassembly: {level: 1}\nuncertainty: {modules: [{}, {}, {}, {}]}\n", "b.yaml");
  YAML::Node root = YAML::Load(scenario::resolved_yaml(base));
  set_scalar(root, expand(root, parse_key_path("initial[0].position_m[2]"))[0], "3.25");
  set_scalar(root, parse_key_path("uncertainty.modules[3].torque_factor[1]"), "1.1");
  YAML::Emitter e;
  e << root;
  const scenario::Scenario s = scenario::parse_scenario(e.c_str(), "b.yaml");
  EXPECT_EQ(s.initial[0].position_m[2], 3.25);
  ASSERT_EQ(s.uncertainty.modules.size(), 4u);
  EXPECT_EQ(s.uncertainty.modules[3].torque_factor[1], 1.1);
  EXPECT_EQ(s.uncertainty.modules[0], scenario::ModuleUncertainty{});
  scenario::Scenario expected = base;
  expected.initial[0].position_m[2] = 3.25;
  expected.uncertainty = s.uncertainty;
  EXPECT_EQ(s, expected);
}

}  // namespace
}  // namespace ftasim::batch
