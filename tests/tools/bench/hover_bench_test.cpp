// Tests of tools/bench/hover_bench: the benchmark scenes are valid Specs of the intended shape; the timing loop counts right.
#include "tools/bench/hover_bench.h"

#include <cmath>
#include <set>
#include <stdexcept>

#include <gtest/gtest.h>

#include "tools/scenario/scenario_loader.h"
#include "tools/scenario/scenario_writer.h"

namespace ftasim::bench {
namespace {

// The loader's checks (every module of the target assembly in exactly one aligned body, rates
// that divide, ...) hold for a scene built in code when its resolved file loads back as itself.
void expect_loads_back(const scenario::Scenario& s) {
  const scenario::Scenario back = scenario::parse_scenario(scenario::resolved_yaml(s), s.name);
  scenario::Scenario expected = s;
  expected.source = back.source;
  EXPECT_EQ(back, expected) << s.name;
}

TEST(HoverBench, HoverSceneIsOneAssemblyAtTheHoverAltitude) {
  for (const auto rep : {scenario::Representation::Collapsed, scenario::Representation::Links}) {
    const scenario::Scenario s = hover_scenario(3, rep, 2.0);
    EXPECT_EQ(s.assembly.level, 3);
    EXPECT_EQ(s.assembly.representation, rep);
    ASSERT_EQ(s.initial.size(), 1u);
    EXPECT_EQ(s.initial[0].level, 3);
    EXPECT_EQ(s.initial[0].position_m[2], kHoverAltitude_m);
    EXPECT_EQ(s.sim.physics_rate_hz, 1000.0);
    EXPECT_EQ(s.sim.control_rate_hz, 500.0);
    EXPECT_EQ(s.sim.duration_s, 2.0);
    EXPECT_TRUE(s.sim.rotor_commands.empty());  // closed loop
    expect_loads_back(s);
  }
  EXPECT_THROW(hover_scenario(scenario::kMaxLevel + 1, scenario::Representation::Collapsed, 1.0), std::invalid_argument);
  EXPECT_THROW(hover_scenario(1, scenario::Representation::Collapsed, 0.0), std::invalid_argument);
}

TEST(HoverBench, FreeSceneIsOneBodyPerModuleApartOnAGrid) {
  const scenario::Scenario s = free_scenario(64, 1.0);
  EXPECT_EQ(s.assembly.level, 3);
  ASSERT_EQ(s.initial.size(), 64u);
  std::set<std::pair<double, double>> spots;
  for (std::size_t i = 0; i < s.initial.size(); ++i) {
    const auto& b = s.initial[i];
    EXPECT_EQ(b.level, 0);
    EXPECT_EQ(b.first_module, static_cast<int>(i));
    EXPECT_EQ(b.position_m[2], kHoverAltitude_m);
    for (std::size_t j = 0; j < i; ++j) {
      const auto& o = s.initial[j];
      EXPECT_GE(std::hypot(b.position_m[0] - o.position_m[0], b.position_m[1] - o.position_m[1]),
                kFreeSpacing_m - 1e-12);
    }
  }
  expect_loads_back(s);
  expect_loads_back(free_scenario(1, 1.0));
  for (const int bad : {0, 2, 5, 63, 65, -4}) EXPECT_THROW(free_scenario(bad, 1.0), std::invalid_argument) << bad;
}

TEST(HoverBench, TimingCountsEveryStepAndRotor) {
  engine::StageProfile profile;
  const FlightTiming t = time_ftasim(free_scenario(4, 0.05), &profile);
  EXPECT_EQ(t.status, "ok");
  EXPECT_EQ(t.bodies, 4);
  EXPECT_EQ(t.modules, 4);
  EXPECT_EQ(t.rotors, 16u);
  EXPECT_EQ(t.steps, 50);
  EXPECT_DOUBLE_EQ(t.sim_s, 0.05);
  EXPECT_GT(t.wall_s, 0.0);
  EXPECT_EQ(profile.calls(engine::Stage::Integrate), 50);
  EXPECT_EQ(profile.calls(engine::Stage::Control), 25);  // 500 Hz of 1 kHz
  EXPECT_DOUBLE_EQ(t.rotor_steps_per_s(), 16.0 * t.steps_per_s());
  EXPECT_DOUBLE_EQ(t.real_time_factor(), t.sim_s / t.wall_s);
}

}  // namespace
}  // namespace ftasim::bench
