// Tests of engine/simulation's rotor faults: the motor obeys at once, the allocator on detection, events, the seeded draws.
#include "engine/simulation.h"

#include <cmath>
#include <functional>
#include <limits>

#include <gtest/gtest.h>

#include "assembly/fractal.h"
#include "engine/random_stream.h"
#include "tests/engine/test_scenarios.h"

namespace ftasim::engine {
namespace {

using scenario::FaultDetection;
using scenario::FaultMode;
using scenario::FaultPick;
using scenario::FaultSpec;

using testing::of_type;

// A 1-assembly (16 rotors) hovering at (0, 0, 3).
scenario::Scenario hovering_level1(double duration_s) {
  scenario::Scenario s;
  s.assembly.level = 1;
  scenario::InitialBody b;
  b.level = 1;
  b.position_m = {0.0, 0.0, 3.0};
  s.initial = {b};
  s.sim.duration_s = duration_s;
  return s;
}

FaultSpec off_at(double t_s, std::vector<int> rotors, FaultDetection detection = FaultDetection::Immediate, double delay_s = 0) {
  FaultSpec f;
  f.t_s = t_s;
  f.rotors = std::move(rotors);
  f.detection = detection;
  f.delay_s = delay_s;
  return f;
}

// `count` rotors drawn from the seed go off at a time drawn in [from_s, to_s], known at once.
FaultSpec random_off(double from_s, double to_s, int count) {
  FaultSpec f;
  f.random_time = true;
  f.from_s = from_s;
  f.to_s = to_s;
  f.pick = FaultPick::Random;
  f.random = count;
  return f;
}

// Index in the bank of the rotor with this flat id.
std::size_t bank_index(const Simulation& sim, int flat) {
  const auto ids = sim.rotors().rotor_id();
  return static_cast<std::size_t>(std::find(ids.begin(), ids.end(), flat) - ids.begin());
}

struct Flight;
Flight fly(Simulation& sim, double after_s, const std::function<void(const Simulation&)>& each_step = {});

// The rotors the run's fault events name, in order, and the time of the last.
std::pair<double, std::vector<int>> faulted_rotors(Simulation& sim);

struct Flight {
  std::vector<Event> events;
  double max_tilt_after_deg = 0, max_error_after_m = 0;
};

// Flies to the end, recording the events and the worst tilt and position error after `after_s`.
Flight fly(Simulation& sim, double after_s, const std::function<void(const Simulation&)>& each_step) {
  Flight f;
  while (!sim.finished()) {
    sim.step();
    for (Event& e : sim.take_events()) f.events.push_back(std::move(e));
    if (each_step) each_step(sim);
    if (sim.time_s() < after_s) continue;
    f.max_tilt_after_deg = std::max(f.max_tilt_after_deg, tilt_deg(sim.body_state(0).q_WB));
    f.max_error_after_m = std::max(f.max_error_after_m, sim.position_error_m());
  }
  return f;
}

std::pair<double, std::vector<int>> faulted_rotors(Simulation& sim) {
  std::vector<int> rotors;
  double t = -1;
  for (const auto& e : of_type<event::Fault>(fly(sim, 0.0).events)) {
    t = e.t_s;
    rotors.insert(rotors.end(), e.rotors.begin(), e.rotors.end());
  }
  return {t, rotors};
}

TEST(SimulationFaults, AnOffRotorDetectedAtOnceStopsAndTheAssemblyHoversOn) {
  scenario::Scenario s = hovering_level1(6.0);
  s.faults = {off_at(1.0, {5})};
  Simulation sim(s);
  const std::size_t r = bank_index(sim, 5);
  double speed_at_1_2 = -1;
  const Flight f = fly(sim, 1.0, [&](const Simulation& x) {
    if (std::abs(x.time_s() - 1.2) < 5e-4) speed_at_1_2 = x.rotor_state().speed_rad_s[r];
  });
  EXPECT_EQ(sim.status(), RunStatus::Ok);
  const auto faults = of_type<event::Fault>(f.events);
  const auto detected = of_type<event::FaultDetected>(f.events);
  ASSERT_EQ(faults.size(), 1u);
  ASSERT_EQ(detected.size(), 1u);
  EXPECT_DOUBLE_EQ(faults[0].t_s, 1.0);
  EXPECT_EQ(faults[0].module, 1);
  EXPECT_EQ(faults[0].rotors, std::vector<int>{5});
  EXPECT_EQ(faults[0].mode, "off");
  EXPECT_EQ(faults[0].detection, "immediate");
  EXPECT_DOUBLE_EQ(detected[0].t_s, 1.0);
  // The motor spins down through its lag (tau 30 ms: e^-6.7 of the hover speed 0.2 s later).
  EXPECT_LT(speed_at_1_2, 5.0);
  EXPECT_EQ(sim.rotor_state().command_rad_s[r], 0.0);
  EXPECT_EQ(sim.rotor_state().fault[r], kFaultOff);
  EXPECT_EQ(sim.rotor_state().known[r], kFaultOff);
  EXPECT_TRUE(sim.rotor_state().has_fault(r));
  EXPECT_LT(f.max_tilt_after_deg, 30.0);
  EXPECT_LT(sim.position_error_m(), 0.05);
}

TEST(SimulationFaults, ALoneTetracopterLosesHoverWithARotorOff) {
  // PHYSICS.md section 6: a single module cannot hover with any rotor failed. The allocator puts
  // roll and pitch first, then thrust, then yaw: on three rotors it keeps the module up and level
  // and gives up the yaw torque, so the module spins up about its axis (the bound for
  // hovering: yaw rate under 90 deg/s).
  scenario::Scenario s;
  scenario::InitialBody b;
  b.position_m = {0.0, 0.0, 5.0};
  s.initial = {b};
  s.sim.duration_s = 4.0;
  s.faults = {off_at(0.5, {2})};
  Simulation sim(s);
  double max_yaw_rate_deg_s = 0;
  fly(sim, 0.5, [&](const Simulation& x) {
    max_yaw_rate_deg_s = std::max(max_yaw_rate_deg_s, std::abs(x.body_state(0).omega_W.z()) * 180.0 / M_PI);
  });
  EXPECT_TRUE(sim.flight(0).saturated);
  std::printf("status %s, yaw rate up to %.0f deg/s, position error %.2f m\n", std::string(status_name(sim.status())).c_str(),
              max_yaw_rate_deg_s, sim.position_error_m());
  EXPECT_TRUE(sim.status() != RunStatus::Ok || max_yaw_rate_deg_s > 90.0);
  // The run's own accumulator (summary.json's max_yaw_rate_deg_s) saw the same spin: about the
  // body's z axis, which stays near the world's at this tilt.
  EXPECT_GT(sim.max_yaw_rate_deg_s(), 90.0);
  EXPECT_NEAR(sim.max_yaw_rate_deg_s(), max_yaw_rate_deg_s, 0.02 * max_yaw_rate_deg_s);
  // A healthy hover does not turn.
  scenario::Scenario healthy = s;
  healthy.faults.clear();
  Simulation calm(healthy);
  fly(calm, 0.0);
  EXPECT_LT(calm.max_yaw_rate_deg_s(), 0.1);
}

TEST(SimulationFaults, DetectionDelayedOrNeverKeepsTheRotorInTheAllocation) {
  for (const FaultDetection d : {FaultDetection::Delayed, FaultDetection::Never}) {
    scenario::Scenario s = hovering_level1(3.0);
    s.faults = {off_at(1.0, {0, 1, 8}, d, 0.25)};
    Simulation sim(s);
    const std::size_t r = bank_index(sim, 8);
    int known_at_1_1 = -1;
    const Flight f = fly(sim, 1.0, [&](const Simulation& x) {
      if (std::abs(x.time_s() - 1.1) < 5e-4) known_at_1_1 = x.rotor_state().known[r];
    });
    const auto faults = of_type<event::Fault>(f.events);
    const auto detected = of_type<event::FaultDetected>(f.events);
    // One event per module hit: rotors 0 and 1 of module 0, rotor 8 of module 2.
    ASSERT_EQ(faults.size(), 2u);
    EXPECT_EQ(faults[0].module, 0);
    EXPECT_EQ(faults[0].rotors, (std::vector<int>{0, 1}));
    EXPECT_EQ(faults[1].module, 2);
    EXPECT_EQ(faults[1].rotors, std::vector<int>{8});
    EXPECT_EQ(known_at_1_1, kNoFault) << "the allocator knows nothing before the detection";
    if (d == FaultDetection::Delayed) {
      ASSERT_EQ(detected.size(), 2u);
      EXPECT_NEAR(detected[0].t_s, 1.25, 1e-9);
      EXPECT_EQ(faults[0].detection, "delayed");
      EXPECT_EQ(sim.rotor_state().known[r], kFaultOff);
    } else {
      EXPECT_TRUE(detected.empty());
      EXPECT_EQ(faults[0].detection, "never");
      EXPECT_EQ(sim.rotor_state().known[r], kNoFault);
      EXPECT_EQ(sim.state().faults.size(), 1u) << "an undetected fault stays pending for good";
    }
    EXPECT_EQ(sim.rotor_state().fault[r], kFaultOff);
    EXPECT_LT(sim.rotor_state().speed_rad_s[r], 1.0);
  }
}

TEST(SimulationFaults, AStuckRotorHoldsItsSpeedWhateverItIsCommanded) {
  scenario::Scenario s = hovering_level1(3.0);
  FaultSpec f = off_at(1.0, {}, FaultDetection::Never);
  f.pick = FaultPick::ModuleRotor;
  f.rotors.clear();
  f.module = 3;
  f.k = 2;
  f.mode = FaultMode::Stuck;
  f.speed_rad_s = 1500.0;
  s.faults = {f};
  Simulation sim(s);
  const std::size_t r = bank_index(sim, 14);
  fly(sim, 1.0);
  EXPECT_EQ(sim.status(), RunStatus::Ok);
  EXPECT_NEAR(sim.rotor_state().speed_rad_s[r], 1500.0, 1e-6);
  EXPECT_EQ(sim.rotor_state().command_rad_s[r], 1500.0);
  EXPECT_EQ(sim.rotor_state().fault[r], kFaultStuck);
}

TEST(SimulationFaults, ADetectedDegradedRotorIsAllocatedItsReducedThrust) {
  // Half the thrust of every rotor of module 0, known at once: the allocator asks for its F = f w^2,
  // so the four rotors spin sqrt(2) faster for their share than an undetected half would give.
  scenario::Scenario s = hovering_level1(4.0);
  FaultSpec f = off_at(1.0, {});
  f.pick = FaultPick::Module;
  f.rotors.clear();
  f.module = 0;
  f.mode = FaultMode::Degraded;
  f.factor = 0.5;
  s.faults = {f};
  Simulation sim(s);
  fly(sim, 1.0);
  EXPECT_EQ(sim.status(), RunStatus::Ok);
  EXPECT_LT(sim.position_error_m(), 0.05);
  for (int k = 0; k < 4; ++k) {
    const std::size_t r = bank_index(sim, k);
    EXPECT_EQ(sim.rotor_state().thrust_factor[r], 0.5);
    EXPECT_EQ(sim.rotor_state().known_factor[r], 0.5);
    EXPECT_EQ(sim.rotor_state().known[r], kFaultDegraded);
  }
}

TEST(SimulationFaults, SeededDrawsFollowTheDocumentedGeneratorAndTheSeed) {
  scenario::Scenario s = hovering_level1(3.0);
  s.faults = {random_off(0.5, 1.5, 3)};
  const auto drawn = [&](std::uint64_t seed) {
    scenario::Scenario x = s;
    x.sim.seed = seed;
    Simulation sim(x);
    return faulted_rotors(sim);
  };
  // Independently: the time from the faults stream's first draw, the rotors a Fisher-Yates shuffle of
  // the next three; the fault strikes at the first step whose start is not before that time.
  for (const std::uint64_t seed : {1ull, 2ull, 12345ull}) {
    RandomStream rng(seed, RandomPurpose::Faults);
    const double t = rng.uniform(0.5, 1.5);
    std::vector<int> ids(16);
    for (int i = 0; i < 16; ++i) ids[static_cast<std::size_t>(i)] = i;
    for (int i = 0; i < 3; ++i) std::swap(ids[static_cast<std::size_t>(i)], ids[static_cast<std::size_t>(i) + rng.below(16 - i)]);
    std::vector<int> expected(ids.begin(), ids.begin() + 3);
    std::sort(expected.begin(), expected.end());
    const auto [t_seen, rotors] = drawn(seed);
    EXPECT_EQ(rotors, expected) << seed;
    EXPECT_GE(t_seen, t);
    EXPECT_LT(t_seen, t + 1e-3 + 1e-12);
  }
  EXPECT_EQ(drawn(7), drawn(7));
  EXPECT_NE(drawn(7), drawn(8));
}

TEST(SimulationFaults, ASavedStateBetweenFaultAndDetectionContinuesIdentically) {
  scenario::Scenario s = hovering_level1(3.0);
  s.faults = {off_at(1.0, {3}, FaultDetection::Delayed, 0.5), random_off(1.5, 2.0, 2)};
  const ScenarioSections sections = {{"all", 1}};
  Simulation original(s);
  while (original.time_s() < 1.2 - 1e-9) original.step();
  Simulation restored(s, original.save_state(sections), sections);
  ASSERT_EQ(restored.state().faults.size(), 1u);
  EXPECT_TRUE(restored.state().faults[0].struck);
  EXPECT_FALSE(restored.state().faults[0].detected);
  original.take_events();
  while (!original.finished()) {
    original.step();
    restored.step();
    ASSERT_EQ(restored.state_hash(), original.state_hash()) << original.time_s();
  }
  // With another seed, the entry armed after the state's time draws other rotors.
  scenario::Scenario other = s;
  other.sim.seed = 99;
  Simulation a(s), b(other);
  const std::vector<int> ra = faulted_rotors(a).second, rb = faulted_rotors(b).second;
  EXPECT_EQ(ra.front(), 3);
  EXPECT_EQ(rb.front(), 3);
  EXPECT_NE(ra, rb);
}

// A continued run takes the faults armed after the saved time from the scenario it continues
// with: a fault dropped from it does not happen, one added after the time does, one added
// before the time does not (it would have been armed already).
TEST(SimulationFaults, AContinuedRunArmsTheFaultsOfItsOwnScenarioAfterTheSavedTime) {
  scenario::Scenario s = hovering_level1(3.0);
  s.faults = {off_at(1.0, {3})};
  const ScenarioSections sections = {{"all", 1}};
  Simulation original(s);
  while (original.time_s() < 0.5 - 1e-9) original.step();
  const std::string saved = original.save_state(sections);
  scenario::Scenario other = s;
  other.faults = {off_at(0.2, {9}), off_at(2.0, {7})};
  Simulation continued(other, saved, sections);
  std::vector<int> hit;
  std::vector<double> when;
  for (const auto& e : of_type<event::Fault>(fly(continued, 0.0).events)) {
    hit.insert(hit.end(), e.rotors.begin(), e.rotors.end());
    when.push_back(e.t_s);
  }
  EXPECT_EQ(hit, std::vector<int>{7});
  ASSERT_EQ(when.size(), 1u);
  EXPECT_DOUBLE_EQ(when[0], 2.0);
  EXPECT_EQ(continued.rotor_state().fault[bank_index(continued, 3)], kNoFault);
}

}  // namespace
}  // namespace ftasim::engine
