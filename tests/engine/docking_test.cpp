// Tests of engine/docking: neighbours and slots on the lattice, the slot measure, the latch state machine and the coupling wrench.
#include "engine/docking.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "assembly/fractal.h"
#include "assembly/tetrahedron.h"

namespace ftasim::engine {
namespace {

using assembly::LatticePoint;
using assembly::ModuleId;
using scenario::DockingSpec;

constexpr double kDeg = std::numbers::pi / 180.0;

scenario::Scenario target(int level) {
  scenario::Scenario s;
  s.assembly.level = level;
  return s;
}

// A complete group (or a free module) as the loader's initial entries compile it.
BodyModel group_body(const scenario::Scenario& s, int level, int first_module) {
  scenario::InitialBody b;
  b.level = level;
  b.first_module = first_module;
  return compile_body(s, b);
}

// A partial group built by hand: the modules present of the level-`level` group at
// `first_module`, frame G at the group's centre, mass properties the sum of its modules' own.
BodyModel partial_body(const scenario::Scenario& s, int level, int first_module, const std::vector<int>& modules) {
  BodyModel p;
  p.level = level;
  p.first_module = first_module;
  std::vector<assembly::MassProperties> parts;
  const LatticePoint group = assembly::group_centre_lattice(level, first_module, s.assembly.level);
  for (const int m : modules) {
    const BodyModel one = group_body(s, 0, m);
    p.module_circumradius_m = one.module_circumradius_m;
    p.modules.push_back(ModuleId{m});
    LatticePoint offset = assembly::module_centre_lattice(ModuleId{m}, s.assembly.level);
    for (int i = 0; i < 3; ++i) offset.c[i] -= group.c[i];
    parts.push_back(assembly::translated(one.mass_G, offset.position(0.5 * one.module_circumradius_m)));
  }
  p.mass_G = assembly::combine(parts);
  return p;
}

LatticePoint minus(const LatticePoint& a, const LatticePoint& b) {
  LatticePoint d;
  for (int i = 0; i < 3; ++i) d.c[i] = a.c[i] - b.c[i];
  return d;
}

double r_a(const BodyModel& body) { return 0.5 * body.module_circumradius_m; }

// ---- docking_pair ----

TEST(DockingPair, TwoFreeModulesOfALevel1Target) {
  const scenario::Scenario s = target(1);
  const BodyModel m0 = group_body(s, 0, 0), m1 = group_body(s, 0, 1);
  const auto pair = docking_pair(m0, m1, 1);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->group_level, 1);
  EXPECT_EQ(pair->group_first_module, 0);
  EXPECT_EQ(pair->arriving, 1);  // same size: the higher sub-assembly arrives
  EXPECT_EQ(pair->receiving, 0);
  EXPECT_EQ(pair->arriving_sub, 1);
  EXPECT_LT((pair->axis - assembly::vertex_directions()[1]).norm(), 1e-15);
  ASSERT_EQ(pair->ports.size(), 1u);
  EXPECT_EQ(pair->ports[0].level, 1);
  EXPECT_EQ(pair->ports[0].module_a, ModuleId{0});
  EXPECT_EQ(pair->ports[0].module_b, ModuleId{1});
  // The slot: module 1's centre relative to module 0's, exactly.
  const LatticePoint expected =
      minus(assembly::module_centre_lattice(ModuleId{1}, 1), assembly::module_centre_lattice(ModuleId{0}, 1));
  EXPECT_EQ(pair->slot_lattice, expected);
  EXPECT_LT((pair->slot_offset_m - expected.position(r_a(m0))).norm(), 1e-15);
  // Two modules' centres are one module edge (2a) apart.
  EXPECT_NEAR(pair->slot_offset_m.norm(), 2.0 * s.module.geometry.submodule_edge_m, 1e-12);
  // The other order: the same bodies, the same roles.
  const auto swapped = docking_pair(m1, m0, 1);
  ASSERT_TRUE(swapped);
  EXPECT_EQ(swapped->arriving, 0);
  EXPECT_EQ(swapped->slot_lattice, expected);
}

TEST(DockingPair, ModulesOfDifferentGroupsOrWithoutAPortAreNot) {
  const scenario::Scenario s = target(2);
  // 0 = 00 and 5 = 11 in base 4: different 1-assemblies, and no port joins them.
  EXPECT_FALSE(docking_pair(group_body(s, 0, 0), group_body(s, 0, 5), 2));
  // 1 and 4 share the level-2 port of 1-assemblies 0 and 1, but neither 1-assembly is complete.
  EXPECT_FALSE(docking_pair(group_body(s, 0, 1), group_body(s, 0, 4), 2));
  // A free module and a complete 1-assembly of another group: the module's group is not complete.
  EXPECT_FALSE(docking_pair(group_body(s, 0, 4), group_body(s, 1, 0), 2));
  // Within one 1-assembly of the 2-assembly: a pair at level 1.
  const auto inner = docking_pair(group_body(s, 0, 8), group_body(s, 0, 9), 2);
  ASSERT_TRUE(inner);
  EXPECT_EQ(inner->group_level, 1);
  EXPECT_EQ(inner->group_first_module, 8);
  EXPECT_EQ(inner->ports.size(), 1u);
  // Bodies that share a module are no pair.
  const scenario::Scenario s1 = target(1);
  EXPECT_FALSE(docking_pair(partial_body(s1, 1, 0, {0, 1}), partial_body(s1, 1, 0, {1, 2}), 1));
}

TEST(DockingPair, TwoLevel1AssembliesDockAtALevel2Port) {
  const scenario::Scenario s = target(2);
  const BodyModel low = group_body(s, 1, 0), high = group_body(s, 1, 4);
  const auto pair = docking_pair(low, high, 2);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->group_level, 2);
  EXPECT_EQ(pair->arriving, 1);
  EXPECT_EQ(pair->arriving_sub, 1);
  ASSERT_EQ(pair->ports.size(), 1u);
  for (const auto& port : pair->ports) EXPECT_EQ(port.level, 2);
  EXPECT_EQ(pair->ports[0].module_a, ModuleId{1});  // 01: sub 0's corner towards sub 1
  EXPECT_EQ(pair->ports[0].module_b, ModuleId{4});  // 10: sub 1's corner towards sub 0
  // Cross-check: a group's centre is the mean of its modules' centres (p_1 + .. + p_4 = 0).
  Eigen::Vector3d mean_low = Eigen::Vector3d::Zero(), mean_high = Eigen::Vector3d::Zero();
  for (int m = 0; m < 4; ++m) {
    mean_low += assembly::module_centre_lattice(ModuleId{m}, 2).position(r_a(low)) / 4.0;
    mean_high += assembly::module_centre_lattice(ModuleId{m + 4}, 2).position(r_a(low)) / 4.0;
  }
  EXPECT_LT((pair->slot_offset_m - (mean_high - mean_low)).norm(), 1e-12);
  // Three complete 1-assemblies as one partial 2-assembly receive the fourth through three ports.
  const BodyModel three = partial_body(s, 2, 0, {0, 1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11});
  const auto last = docking_pair(group_body(s, 1, 12), three, 2);
  ASSERT_TRUE(last);
  EXPECT_EQ(last->arriving, 0);
  EXPECT_EQ(last->arriving_sub, 3);
  EXPECT_EQ(last->ports.size(), 3u);
  for (const auto& port : last->ports) EXPECT_EQ(port.level, 2);
  EXPECT_EQ(last->slot_lattice, assembly::group_centre_lattice(1, 12, 2));  // the receiver's G is the 2-assembly's centre
}

TEST(DockingPair, APartialGroupReceivesItsLastModuleClosingThreePorts) {
  const scenario::Scenario s = target(1);
  const BodyModel three = partial_body(s, 1, 0, {0, 1, 2});
  const BodyModel top = group_body(s, 0, 3);
  const auto pair = docking_pair(three, top, 1);
  ASSERT_TRUE(pair);
  EXPECT_EQ(pair->arriving, 1);
  EXPECT_EQ(pair->arriving_sub, 3);
  EXPECT_LT((pair->axis - Eigen::Vector3d::UnitZ()).norm(), 1e-15);  // p_4: it comes down from above
  ASSERT_EQ(pair->ports.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(pair->ports[i].module_a, ModuleId{i});
    EXPECT_EQ(pair->ports[i].module_b, ModuleId{3});
  }
  // The receiver's G is the group's centre, so the slot is module 3's centre in the group: 2 r p_4.
  EXPECT_EQ(pair->slot_lattice, assembly::module_centre_lattice(ModuleId{3}, 1));
  EXPECT_NEAR(pair->slot_offset_m.z(), 2.0 * s.module.geometry.submodule_edge_m * 0.5 * std::sqrt(1.5), 1e-12);
  EXPECT_NEAR(pair->slot_offset_m.head<2>().norm(), 0.0, 1e-15);
  // A pair of modules receives the third through two ports.
  const auto third = docking_pair(group_body(s, 0, 2), partial_body(s, 1, 0, {0, 1}), 1);
  ASSERT_TRUE(third);
  EXPECT_EQ(third->arriving, 0);
  EXPECT_EQ(third->arriving_sub, 2);
  EXPECT_EQ(third->ports.size(), 2u);
  // Two halves close four ports at once; the higher half arrives along (p_3 + p_4), into the same G.
  const auto halves = docking_pair(partial_body(s, 1, 0, {0, 1}), partial_body(s, 1, 0, {2, 3}), 1);
  ASSERT_TRUE(halves);
  EXPECT_EQ(halves->arriving, 1);
  EXPECT_EQ(halves->arriving_sub, -1);
  EXPECT_EQ(halves->ports.size(), 4u);
  const auto& p = assembly::vertex_directions();
  EXPECT_LT((halves->axis - (p[2] + p[3]).normalized()).norm(), 1e-15);
  EXPECT_EQ(halves->slot_lattice, LatticePoint{});
}

// ---- measure ----

// Pose and velocity of the arriving body so that its G sits at `error_R` from its slot point
// (receiving frame), turned by `turn` relative to the receiving body, moving at `v_rel_R`
// relative to the receiving body's velocity field (receiving frame) and turning at
// omega_receiving + `omega_rel_W`.
BodyState place_arriving(const DockingPair& pair, const BodyModel& arr, const BodyModel& rec, const BodyState& sr,
                         const Eigen::Vector3d& error_R, const Eigen::Quaterniond& turn = Eigen::Quaterniond::Identity(),
                         const Eigen::Vector3d& v_rel_R = Eigen::Vector3d::Zero(),
                         const Eigen::Vector3d& omega_rel_W = Eigen::Vector3d::Zero()) {
  const Eigen::Vector3d g_r = sr.com_W - sr.q_WB * rec.mass_G.com_m;
  const Eigen::Vector3d g_a = g_r + sr.q_WB * (pair.slot_offset_m + error_R);
  BodyState sa;
  sa.q_WB = sr.q_WB * turn;
  sa.com_W = g_a + sa.q_WB * arr.mass_G.com_m;
  sa.omega_W = sr.omega_W + omega_rel_W;
  const Eigen::Vector3d v_g = sr.velocity_W + sr.omega_W.cross(g_a - sr.com_W) + sr.q_WB * v_rel_R;
  sa.velocity_W = v_g + sa.omega_W.cross(sa.com_W - g_a);
  return sa;
}

BodyState moving_receiver() {
  BodyState sr;
  sr.com_W = Eigen::Vector3d(0.4, -1.2, 2.5);
  sr.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, -2, 3).normalized()));
  sr.velocity_W = Eigen::Vector3d(0.3, 0.1, -0.2);
  sr.omega_W = Eigen::Vector3d(0.2, -0.1, 0.4);
  return sr;
}

TEST(DockingMeasure, GapLateralAndSpeedsInTheSlotFrame) {
  const scenario::Scenario s = target(1);
  const BodyModel m0 = group_body(s, 0, 0), m1 = group_body(s, 0, 1);
  const DockingPair pair = *docking_pair(m0, m1, 1);
  const BodyState sr = moving_receiver();
  // A unit vector across the axis.
  const Eigen::Vector3d across = pair.axis.cross(Eigen::Vector3d::UnitZ()).normalized();
  const BodyState sa = place_arriving(pair, m1, m0, sr, 0.02 * pair.axis + 0.01 * across,
                                      Eigen::Quaterniond::Identity(), -0.1 * pair.axis);
  const DockingMeasure m = measure(pair, m0, sr, m1, sa);
  EXPECT_NEAR(m.axial_gap_m, 0.02, 1e-12);
  EXPECT_NEAR(m.lateral_m, 0.01, 1e-12);
  EXPECT_NEAR(m.attitude_deg, 0.0, 1e-6);
  EXPECT_NEAR(m.closing_speed_m_s, 0.1, 1e-12);
  EXPECT_NEAR(m.relative_speed_m_s, 0.1, 1e-12);
  EXPECT_NEAR(m.relative_rate_deg_s, 0.0, 1e-12);
  // Inside its slot (farther in): a negative gap; moving away: a negative closing speed.
  const DockingMeasure in = measure(pair, m0, sr, m1, place_arriving(pair, m1, m0, sr, -0.004 * pair.axis,
                                                                     Eigen::Quaterniond::Identity(), 0.05 * across));
  EXPECT_NEAR(in.axial_gap_m, -0.004, 1e-12);
  EXPECT_NEAR(in.lateral_m, 0.0, 1e-12);
  EXPECT_NEAR(in.closing_speed_m_s, 0.0, 1e-12);
  EXPECT_NEAR(in.relative_speed_m_s, 0.05, 1e-12);
  // Turned by 3 degrees and turning at 5 deg/s relative to the receiving body.
  const Eigen::Quaterniond turn(Eigen::AngleAxisd(3.0 * kDeg, Eigen::Vector3d(1, 1, 0).normalized()));
  const DockingMeasure t = measure(pair, m0, sr, m1,
                                   place_arriving(pair, m1, m0, sr, Eigen::Vector3d::Zero(), turn,
                                                  Eigen::Vector3d::Zero(), 5.0 * kDeg * Eigen::Vector3d::UnitY()));
  EXPECT_NEAR(t.attitude_deg, 3.0, 1e-9);
  EXPECT_NEAR(t.relative_rate_deg_s, 5.0, 1e-9);
  EXPECT_NEAR(t.axial_gap_m, 0.0, 1e-12);
  // The order of the bodies given does not matter.
  const DockingPair swapped = *docking_pair(m1, m0, 1);
  EXPECT_NEAR(measure(swapped, m1, sa, m0, sr).axial_gap_m, 0.02, 1e-12);
}

// Rigid motion of a state over h (constant velocities), for finite differences.
BodyState advanced(const BodyState& s, double h) {
  BodyState n = s;
  n.com_W += h * s.velocity_W;
  const double w = s.omega_W.norm();
  if (w > 0) n.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(w * h, s.omega_W / w)) * s.q_WB;
  return n;
}

TEST(DockingMeasure, ClosingSpeedIsTheRateOfTheGapWhileBothTurn) {
  const scenario::Scenario s = target(2);
  const BodyModel low = group_body(s, 1, 0), high = group_body(s, 1, 4);  // coms off G
  const DockingPair pair = *docking_pair(low, high, 2);
  const BodyState sr = moving_receiver();
  const BodyState sa = place_arriving(pair, high, low, sr, Eigen::Vector3d(0.01, -0.02, 0.015),
                                      Eigen::Quaterniond(Eigen::AngleAxisd(0.05, Eigen::Vector3d::UnitX())),
                                      Eigen::Vector3d(-0.03, 0.02, 0.07), Eigen::Vector3d(0.1, 0.3, -0.2));
  const DockingMeasure m = measure(pair, low, sr, high, sa);
  const double h = 1e-5;
  const double gap_plus = measure(pair, low, advanced(sr, h), high, advanced(sa, h)).axial_gap_m;
  const double gap_minus = measure(pair, low, advanced(sr, -h), high, advanced(sa, -h)).axial_gap_m;
  EXPECT_NEAR(m.closing_speed_m_s, -(gap_plus - gap_minus) / (2 * h), 1e-8);
  const Eigen::Vector3d e_plus = measure(pair, low, advanced(sr, h), high, advanced(sa, h)).error_R;
  const Eigen::Vector3d e_minus = measure(pair, low, advanced(sr, -h), high, advanced(sa, -h)).error_R;
  EXPECT_NEAR(m.relative_speed_m_s, ((e_plus - e_minus) / (2 * h)).norm(), 1e-8);
}

// ---- the latch state machine ----

DockingMeasure at(double gap_m, double closing_m_s = 0.0, double lateral_m = 0.0, double attitude_deg = 0.0,
                  double rate_deg_s = 0.0) {
  DockingMeasure m;
  m.axial_gap_m = gap_m;
  m.closing_speed_m_s = closing_m_s;
  m.relative_speed_m_s = std::abs(closing_m_s);
  m.lateral_m = lateral_m;
  m.attitude_deg = attitude_deg;
  m.relative_rate_deg_s = rate_deg_s;
  return m;
}

TEST(LatchPair, CapturesThenLatchesAfterTheHoldNotBefore) {
  const DockingSpec spec;
  LatchPair latch;
  EXPECT_EQ(latch.update(at(0.10, 0.1), 0.0, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.update(at(0.031, 0.1), 0.69, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.update(at(0.03, 0.1), 0.70, spec).event, LatchEvent::Captured);
  EXPECT_EQ(latch.state(), LatchState::Captured);
  EXPECT_EQ(latch.capture_time_s(), 0.70);
  EXPECT_FALSE(latch.hold_start_s());
  EXPECT_EQ(latch.update(at(0.01, 0.04), 0.9, spec).event, LatchEvent::None);
  // In the gate from t = 1 s, at 1 kHz; the time summed step by step, as a simulation does.
  double t = 1.0;
  int steps_in_gate = 0;
  LatchStep step;
  while ((step = latch.update(at(0.004, 0.01), t, spec)).event == LatchEvent::None) {
    ASSERT_EQ(latch.hold_start_s(), 1.0);
    ++steps_in_gate;
    t += 0.001;
    ASSERT_LT(t, 2.0);
  }
  EXPECT_EQ(step.event, LatchEvent::Latched);
  EXPECT_EQ(steps_in_gate, 100);  // latched at 1.1 s: after holding 0.1 s, not before
  EXPECT_NEAR(*latch.latch_time_s(), 1.1, 1e-9);
  EXPECT_EQ(latch.state(), LatchState::Latched);
  EXPECT_EQ(latch.failed_captures(), 0);
  // Latched is final.
  EXPECT_EQ(latch.update(at(0.2, -1.0), 1.2, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.state(), LatchState::Latched);
}

TEST(LatchPair, TheHoldRestartsWhenTheGateIsLeft) {
  const DockingSpec spec;
  LatchPair latch;
  EXPECT_EQ(latch.update(at(0.004), 0.0, spec).event, LatchEvent::Captured);  // captured in the gate: the hold starts
  EXPECT_EQ(latch.hold_start_s(), 0.0);
  EXPECT_EQ(latch.update(at(0.004), 0.05, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.update(at(0.004, 0.0, 0.0, 0.6), 0.06, spec).event, LatchEvent::None);  // attitude out of the gate
  EXPECT_FALSE(latch.hold_start_s());
  EXPECT_EQ(latch.update(at(0.004, 0.06), 0.07, spec).event, LatchEvent::None);  // too fast for the gate
  EXPECT_EQ(latch.update(at(0.0, 0.0, 0.006), 0.08, spec).event, LatchEvent::None);  // lateral out of the gate
  EXPECT_EQ(latch.update(at(-0.004), 0.09, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.hold_start_s(), 0.09);
  EXPECT_EQ(latch.update(at(0.003), 0.15, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.update(at(0.003), 0.19, spec).event, LatchEvent::Latched);
}

TEST(LatchPair, ATooFastApproachNeverCaptures) {
  const DockingSpec spec;
  LatchPair latch;
  for (double gap = 0.1; gap > -0.01; gap -= 0.001)
    EXPECT_EQ(latch.update(at(gap, 0.2), 1.0 - gap, spec).event, LatchEvent::None) << gap;
  EXPECT_EQ(latch.state(), LatchState::Free);
  EXPECT_EQ(latch.captures(), 0);
  // Receding as fast: not either.
  EXPECT_EQ(latch.update(at(0.01, -0.16), 2.0, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.update(at(0.01, 0.15), 2.1, spec).event, LatchEvent::Captured);  // the bound itself captures
}

TEST(LatchPair, AMisalignedApproachNeverCaptures) {
  const DockingSpec spec;
  for (const DockingMeasure& m : {at(0.02, 0.1, 0.031), at(0.02, 0.1, 0.0, 5.5), at(0.02, 0.1, 0.0, 0.0, 10.5),
                                  at(0.031, 0.1), at(-0.031, 0.1)}) {
    LatchPair latch;
    for (double t = 0; t < 5.0; t += 0.01) EXPECT_EQ(latch.update(m, t, spec).event, LatchEvent::None);
    EXPECT_EQ(latch.state(), LatchState::Free);
  }
}

TEST(LatchPair, ACaptureThatCannotCloseTimesOutAndRetriesOnlyAfterBackingOff) {
  const DockingSpec spec;
  LatchPair latch;
  EXPECT_EQ(latch.update(at(0.02, 0.1), 1.0, spec).event, LatchEvent::Captured);
  double t = 1.0;
  LatchStep step;
  while ((step = latch.update(at(0.02), t += 0.01, spec)).event == LatchEvent::None) ASSERT_LT(t, 5.0);
  EXPECT_EQ(step.event, LatchEvent::Released);
  EXPECT_EQ(step.reason, "timeout");
  EXPECT_NEAR(t, 4.0, 1e-6);  // 3 s after the capture
  EXPECT_EQ(latch.state(), LatchState::Free);
  EXPECT_TRUE(latch.backing_off());
  EXPECT_EQ(latch.failed_captures(), 1);
  EXPECT_EQ(latch.last_release_reason(), "timeout");
  // Backing off through the capture envelope does not capture.
  for (double gap = 0.02; gap < 0.4995; gap += 0.001) {
    ASSERT_EQ(latch.update(at(gap, -0.05), t += 0.01, spec).event, LatchEvent::None) << gap;
    ASSERT_TRUE(latch.backing_off());
  }
  // Nor turning back before the stand-off.
  EXPECT_EQ(latch.update(at(0.02, 0.1), t += 0.01, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.update(at(0.5), t += 0.01, spec).event, LatchEvent::BackedOff);
  EXPECT_FALSE(latch.backing_off());
  EXPECT_EQ(latch.update(at(0.2, 0.1), t += 0.01, spec).event, LatchEvent::None);
  EXPECT_EQ(latch.update(at(0.025, 0.1), t += 0.01, spec).event, LatchEvent::Captured);  // the retry
  EXPECT_EQ(latch.captures(), 2);
  EXPECT_EQ(*latch.capture_time_s(), t);
}

TEST(LatchPair, ACaptureReleasesWhenTheGapOpens) {
  DockingSpec spec;
  LatchPair latch;
  EXPECT_EQ(latch.update(at(0.03), 0.0, spec).event, LatchEvent::Captured);
  EXPECT_EQ(latch.update(at(0.05), 0.5, spec).event, LatchEvent::None);  // at the bound: still held
  const LatchStep step = latch.update(at(0.0501, -0.1), 0.6, spec);
  EXPECT_EQ(step.event, LatchEvent::Released);
  EXPECT_EQ(step.reason, "gap_opened");
  EXPECT_TRUE(latch.backing_off());
  // The thresholds are the spec's.
  spec.release_gap_m = 0.2;
  spec.standoff_m = 1.0;
  LatchPair wide;
  EXPECT_EQ(wide.update(at(0.03), 0.0, spec).event, LatchEvent::Captured);
  EXPECT_EQ(wide.update(at(0.15), 0.5, spec).event, LatchEvent::None);
  EXPECT_EQ(wide.update(at(0.25), 0.6, spec).event, LatchEvent::Released);
  EXPECT_EQ(wide.update(at(0.6), 0.7, spec).event, LatchEvent::None);
  EXPECT_EQ(wide.update(at(1.0), 0.8, spec).event, LatchEvent::BackedOff);
}

// ---- the coupling wrench ----

struct Bodies {
  scenario::Scenario s = target(2);
  BodyModel low = group_body(s, 1, 0), high = group_body(s, 1, 4);
  DockingPair pair = *docking_pair(low, high, 2);
};

// Sum of the two wrenches: force, and torque about the world origin.
std::pair<Eigen::Vector3d, Eigen::Vector3d> totals(const CouplingWrench& w, const BodyState& s0, const BodyState& s1) {
  const Eigen::Vector3d force = w.force_W[0] + w.force_W[1];
  const Eigen::Vector3d torque =
      s0.com_W.cross(w.force_W[0]) + w.torque_W[0] + s1.com_W.cross(w.force_W[1]) + w.torque_W[1];
  return {force, torque};
}

TEST(CouplingWrench, ZeroAtTheSlotPose) {
  const Bodies b;
  const DockingSpec spec;
  const BodyState sr = moving_receiver();  // moving and turning together, rigidly
  const BodyState sa = place_arriving(b.pair, b.high, b.low, sr, Eigen::Vector3d::Zero());
  const CouplingWrench w = coupling_wrench(b.pair, b.low, sr, b.high, sa, spec);
  for (int i = 0; i < 2; ++i) {
    EXPECT_LT(w.force_W[i].norm(), 1e-12);
    EXPECT_LT(w.torque_W[i].norm(), 1e-12);
  }
}

TEST(CouplingWrench, OpposesTheErrorAsASpringDamperOnTheReducedMass) {
  const Bodies b;
  const DockingSpec spec;
  BodyState sr;
  sr.com_W = Eigen::Vector3d(0, 0, 3);
  const Eigen::Vector3d e(0.002, -0.001, 0.003);  // small: below the clamp
  const BodyState sa = place_arriving(b.pair, b.high, b.low, sr, e);
  const CouplingWrench w = coupling_wrench(b.pair, b.low, sr, b.high, sa, spec);
  const double mu = b.low.mass_kg() * b.high.mass_kg() / (b.low.mass_kg() + b.high.mass_kg());
  const double k = mu * spec.pull_frequency_rad_s * spec.pull_frequency_rad_s;
  EXPECT_LT((w.force_W[1] + k * e).norm(), 1e-12);  // the arriving body (index 1) is pulled back
  EXPECT_LT(w.force_W[1].dot(e), 0.0);
  EXPECT_LT(w.torque_W[1].norm(), 1e-12);  // no attitude error
  // A relative velocity alone: the damper opposes it, c = 2 z w mu.
  const Eigen::Vector3d v(0.01, 0.0, -0.02);
  const BodyState moving = place_arriving(b.pair, b.high, b.low, sr, Eigen::Vector3d::Zero(),
                                          Eigen::Quaterniond::Identity(), v);
  const double c = 2.0 * spec.pull_damping_ratio * spec.pull_frequency_rad_s * mu;
  EXPECT_LT((coupling_wrench(b.pair, b.low, sr, b.high, moving, spec).force_W[1] + c * v).norm(), 1e-12);
  // An attitude error alone: a restoring torque.
  const Eigen::Vector3d axis = Eigen::Vector3d(1, -2, 0.5).normalized();
  const BodyState turned = place_arriving(b.pair, b.high, b.low, sr, Eigen::Vector3d::Zero(),
                                          Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * kDeg, axis)));
  const CouplingWrench t = coupling_wrench(b.pair, b.low, sr, b.high, turned, spec);
  EXPECT_LT(t.torque_W[1].dot(axis), 0.0);
  EXPECT_LT(t.force_W[1].norm(), 1e-12);
  EXPECT_GT(t.torque_W[1].norm(), 0.0);
  EXPECT_LE(t.torque_W[1].norm(), spec.pull_torque_Nm);
}

TEST(CouplingWrench, BoundedByThePullLimits) {
  const Bodies b;
  const DockingSpec spec;
  const BodyState sr = moving_receiver();
  const BodyState far = place_arriving(b.pair, b.high, b.low, sr, Eigen::Vector3d(0.3, -0.4, 0.2),
                                       Eigen::Quaterniond(Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d::UnitZ())),
                                       Eigen::Vector3d(1, 0, 0), Eigen::Vector3d(0, 1, 0));
  const CouplingWrench w = coupling_wrench(b.pair, b.low, sr, b.high, far, spec);
  EXPECT_NEAR(w.force_W[1].norm(), spec.pull_force_N, 1e-12);
  EXPECT_NEAR(w.torque_W[1].norm(), spec.pull_torque_Nm, 1e-12);
  EXPECT_NEAR(w.force_W[0].norm(), spec.pull_force_N, 1e-12);
}

TEST(CouplingWrench, ConservesLinearAndAngularMomentum) {
  const Bodies b;
  const DockingSpec spec;
  const BodyState sr = moving_receiver();
  for (const double scale : {0.001, 0.02, 0.5}) {  // unclamped, partly clamped, clamped
    const BodyState sa = place_arriving(b.pair, b.high, b.low, sr, scale * Eigen::Vector3d(1, 2, -1),
                                        Eigen::Quaterniond(Eigen::AngleAxisd(scale, Eigen::Vector3d(0, 1, 1).normalized())),
                                        scale * Eigen::Vector3d(-1, 0, 2), scale * Eigen::Vector3d(1, 1, 0));
    const CouplingWrench w = coupling_wrench(b.pair, b.low, sr, b.high, sa, spec);
    const auto [force, torque] = totals(w, sr, sa);
    EXPECT_LT(force.norm(), 1e-15) << scale;
    EXPECT_LT(torque.norm(), 1e-12) << scale;
    EXPECT_GT(w.force_W[1].norm(), 0.0);
    // The same pair given the other way round: the same wrench per body.
    const CouplingWrench swapped = coupling_wrench(*docking_pair(b.high, b.low, 2), b.high, sa, b.low, sr, spec);
    EXPECT_LT((swapped.force_W[0] - w.force_W[1]).norm(), 1e-15);
    EXPECT_LT((swapped.torque_W[1] - w.torque_W[0]).norm(), 1e-15);
  }
}

// The default pull on two free modules (0.775 kg each with the latch hardware), attitudes held
// by their controllers: from a 3 cm gap at rest, and from a capture at 3 cm approaching at the
// nominal 0.1 m/s, it closes to the latch without overshoot, within the force bound, and
// latches well inside the 3 s timeout.
TEST(CouplingWrench, TheDefaultPullClosesACaptureWithoutOvershoot) {
  const scenario::Scenario s = target(1);
  const BodyModel m0 = group_body(s, 0, 0), m1 = group_body(s, 0, 1);
  EXPECT_NEAR(m1.mass_kg(), 0.775, 1e-9);
  const DockingPair pair = *docking_pair(m0, m1, 1);
  const DockingSpec spec;
  for (const double approach_m_s : {0.0, 0.1}) {
    SCOPED_TRACE(approach_m_s);
    BodyState sr;
    BodyState sa = place_arriving(pair, m1, m0, sr, 0.02999 * pair.axis, Eigen::Quaterniond::Identity(),
                                  -approach_m_s * pair.axis);
    LatchPair latch;
    const double dt = 1e-3;
    double max_force = 0, min_gap = 1;
    std::optional<double> latched;
    for (int i = 0; i <= 3000 && !latched; ++i) {
      const double t = i * dt;
      const DockingMeasure m = measure(pair, m0, sr, m1, sa);
      min_gap = std::min(min_gap, m.axial_gap_m);
      if (latch.update(m, t, spec).event == LatchEvent::Latched) latched = t;
      ASSERT_NE(latch.state(), LatchState::Free) << t;
      const CouplingWrench w = coupling_wrench(pair, m0, sr, m1, sa, spec);
      max_force = std::max(max_force, w.force_W[1].norm());
      // Translation only (semi-implicit Euler): the attitude controllers hold both attitudes.
      sr.velocity_W += dt * w.force_W[0] / m0.mass_kg();
      sa.velocity_W += dt * w.force_W[1] / m1.mass_kg();
      sr.com_W += dt * sr.velocity_W;
      sa.com_W += dt * sa.velocity_W;
    }
    ASSERT_TRUE(latched);
    EXPECT_LT(*latched, 1.2);
    EXPECT_GT(min_gap, -1e-4);  // never past the slot (critically damped from at most w x0 closing)
    EXPECT_LT(max_force, 0.5 * spec.pull_force_N);
    // Linear momentum of the pair is kept.
    const Eigen::Vector3d p0 = -approach_m_s * m1.mass_kg() * pair.axis;
    EXPECT_LT((m0.mass_kg() * sr.velocity_W + m1.mass_kg() * sa.velocity_W - p0).norm(), 1e-12);
  }
}

// The same for the attitude pull on its own: a 5 degree relative attitude at rest closes into the
// 0.5 degree gate without overshoot, both bodies free to turn under +-T (positions held, so the
// moment of the force pair, which the full test below includes, is left out here).
TEST(CouplingWrench, TheDefaultPullAlignsACaptureWithoutOvershoot) {
  const scenario::Scenario s = target(1);
  const BodyModel m0 = group_body(s, 0, 0), m1 = group_body(s, 0, 1);
  const DockingPair pair = *docking_pair(m0, m1, 1);
  const DockingSpec spec;
  const Eigen::Vector3d axis = Eigen::Vector3d(1, 2, -0.5).normalized();
  BodyState sr;
  BodyState sa =
      place_arriving(pair, m1, m0, sr, Eigen::Vector3d::Zero(), Eigen::Quaterniond(Eigen::AngleAxisd(5 * kDeg, axis)));
  const double dt = 1e-3;
  std::optional<double> in_gate;
  double min_along = 1;
  for (int i = 0; i < 3000; ++i) {
    const DockingMeasure m = measure(pair, m0, sr, m1, sa);
    if (!in_gate && m.attitude_deg <= spec.latch_attitude_deg) in_gate = i * dt;
    const Eigen::Quaterniond rel = sa.q_WB * sr.q_WB.conjugate();
    min_along = std::min(min_along, rel.vec().dot(axis) * (rel.w() < 0 ? -1 : 1));
    const CouplingWrench w = coupling_wrench(pair, m0, sr, m1, sa, spec);
    EXPECT_LE(w.torque_W[1].norm(), spec.pull_torque_Nm + 1e-15);
    // Euler's equations in the world frame, then the attitudes; the coms stay where they are.
    BodyState* states[2] = {&sr, &sa};
    const BodyModel* models[2] = {&m0, &m1};
    for (int j = 0; j < 2; ++j) {
      BodyState& st = *states[j];
      const Eigen::Matrix3d R = st.q_WB.toRotationMatrix();
      const Eigen::Matrix3d I = R * models[j]->mass_G.inertia_kgm2 * R.transpose();
      const Eigen::Vector3d torque = j == 1 ? w.torque_W[1] : Eigen::Vector3d(-w.torque_W[1]);
      st.omega_W += dt * I.inverse() * (torque - st.omega_W.cross(I * st.omega_W));
      const double wn = st.omega_W.norm();
      if (wn > 0) st.q_WB = (Eigen::Quaterniond(Eigen::AngleAxisd(wn * dt, st.omega_W / wn)) * st.q_WB).normalized();
    }
  }
  ASSERT_TRUE(in_gate);
  EXPECT_LT(*in_gate, 1.2);
  EXPECT_GT(min_along, -1e-5);  // the error never turns past zero
  EXPECT_LT(measure(pair, m0, sr, m1, sa).attitude_deg, 0.01);
}

// Both bodies free in six degrees of freedom under the full coupling wrench (no gravity, no
// rotors): captures at the edge of the envelope latch well inside the timeout, within the bounds.
TEST(CouplingWrench, TheDefaultPullLatchesTwoFreeModules) {
  const scenario::Scenario s = target(1);
  const BodyModel m0 = group_body(s, 0, 0), m1 = group_body(s, 0, 1);
  const DockingPair pair = *docking_pair(m0, m1, 1);
  const DockingSpec spec;
  const Eigen::Vector3d turn_axis = Eigen::Vector3d(1, 2, -0.5).normalized();
  const Eigen::Vector3d across = pair.axis.cross(Eigen::Vector3d::UnitZ()).normalized();
  struct Case {
    Eigen::Vector3d error_R;
    double turn_deg;
    double approach_m_s;
  };
  for (const Case& c : {Case{Eigen::Vector3d::Zero(), 4.99, 0.0}, Case{0.02999 * pair.axis + 0.02 * across, 0.0, 0.1},
                        Case{0.02 * pair.axis - 0.02 * across, 4.0, 0.1}}) {
    SCOPED_TRACE(c.error_R.transpose());
    BodyState sr;
    BodyState sa = place_arriving(pair, m1, m0, sr, c.error_R,
                                  Eigen::Quaterniond(Eigen::AngleAxisd(c.turn_deg * kDeg, turn_axis)),
                                  -c.approach_m_s * pair.axis);
    const Eigen::Vector3d p0 = m0.mass_kg() * sr.velocity_W + m1.mass_kg() * sa.velocity_W;
    LatchPair latch;
    const double dt = 1e-3;
    std::optional<double> latched;
    double min_gap = 1;
    for (int i = 0; i <= 3000 && !latched; ++i) {
      const DockingMeasure m = measure(pair, m0, sr, m1, sa);
      min_gap = std::min(min_gap, m.axial_gap_m);
      if (latch.update(m, i * dt, spec).event == LatchEvent::Latched) latched = i * dt;
      ASSERT_NE(latch.state(), LatchState::Free) << i * dt;
      const CouplingWrench w = coupling_wrench(pair, m0, sr, m1, sa, spec);
      ASSERT_LE(w.force_W[1].norm(), spec.pull_force_N + 1e-12);
      ASSERT_LE(w.torque_W[1].norm(), spec.pull_torque_Nm + 1e-12);
      BodyState* states[2] = {&sr, &sa};
      const BodyModel* models[2] = {&m0, &m1};
      for (int j = 0; j < 2; ++j) {  // semi-implicit Euler, Euler's equations in the world frame
        BodyState& st = *states[j];
        const Eigen::Matrix3d R = st.q_WB.toRotationMatrix();
        const Eigen::Matrix3d I = R * models[j]->mass_G.inertia_kgm2 * R.transpose();
        st.omega_W += dt * I.inverse() * (w.torque_W[j] - st.omega_W.cross(I * st.omega_W));
        st.velocity_W += dt * w.force_W[j] / models[j]->mass_kg();
        st.com_W += dt * st.velocity_W;
        const double wn = st.omega_W.norm();
        if (wn > 0) st.q_WB = (Eigen::Quaterniond(Eigen::AngleAxisd(wn * dt, st.omega_W / wn)) * st.q_WB).normalized();
      }
    }
    ASSERT_TRUE(latched);
    EXPECT_LT(*latched, 1.5);
    EXPECT_GT(min_gap, -1e-3);
    EXPECT_LT((m0.mass_kg() * sr.velocity_W + m1.mass_kg() * sa.velocity_W - p0).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace ftasim::engine
