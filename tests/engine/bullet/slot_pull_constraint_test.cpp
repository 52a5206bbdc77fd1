// Tests of engine/bullet/slot_pull_constraint through PhysicsWorld: bounds per row and in norm, closing like the wrench, momentum, step independence, removal.
#include "engine/bullet/slot_pull_constraint.h"

#include <array>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>

#include <fmt/core.h>
#include <gtest/gtest.h>

#include "engine/docking.h"
#include "engine/merge.h"
#include "engine/bullet/physics_world.h"

namespace ftasim::engine {
namespace {

using scenario::Representation;

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kG = 9.80665;

const char* name(Representation r) { return r == Representation::Links ? "links" : "collapsed"; }

// Two neighbouring bodies of a target: free modules 0 and 1 of a 1-assembly (level 0), or the
// 1-assemblies 0..3 and 4..7 of a 2-assembly (level 1, four links each in the links
// representation). b arrives (the higher sub-assembly), a receives.
struct Pair {
  scenario::Scenario s;
  BodyModel a, b;
  DockingPair pair;
  explicit Pair(int level) {
    s.assembly.level = level + 1;
    scenario::InitialBody ia, ib;
    ia.level = ib.level = level;
    ib.first_module = 1 << (2 * level);
    a = compile_body(s, ia);
    b = compile_body(s, ib);
    pair = *docking_pair(a, b, level + 1);
  }
};

// The arriving body's state off its slot on `sr` by error_R (receiving frame) and turned by
// `turn` (relative to the slot attitude), moving with `v_W` and `omega_W` (world).
BodyState off_slot(const Pair& p, const BodyState& sr, const Eigen::Vector3d& error_R, const Eigen::Quaterniond& turn,
                   const Eigen::Vector3d& v_W = Eigen::Vector3d::Zero(),
                   const Eigen::Vector3d& omega_W = Eigen::Vector3d::Zero()) {
  const Eigen::Vector3d g_r = sr.com_W - sr.q_WB * p.a.mass_G.com_m;
  BodyState sa;
  sa.q_WB = sr.q_WB * turn;
  sa.com_W = g_r + sr.q_WB * (p.pair.slot_offset_m + error_R) + sa.q_WB * p.b.mass_G.com_m;
  sa.velocity_W = v_W;
  sa.omega_W = omega_W;
  return sa;
}

// The pair flying free (gravity balanced by an equal upward force at each com, no rotors, the
// pair not colliding), drawn together either by the constraint or by coupling_wrench.
struct Flight {
  PhysicsWorld world;
  const Pair& p;
  int a = 0, b = 0;
  PullId pull;
  bool wrench = false;
  Flight(const Pair& pair, double dt, Representation r, const BodyState& sa, const BodyState& sb, bool use_wrench,
         const scenario::DockingSpec& spec = {})
      : world(dt), p(pair), wrench(use_wrench) {
    a = world.add_body(p.a, sa, r);
    b = world.add_body(p.b, sb, r);
    world.set_pair_collision(a, b, false);
    if (!wrench) pull = world.add_pull(b, a, slot_pull_def(p.pair, p.a, p.b, spec));
  }
  void step(const scenario::DockingSpec& spec) {
    world.apply(a, Eigen::Vector3d(0, 0, kG * p.a.mass_kg()), Eigen::Vector3d::Zero());
    world.apply(b, Eigen::Vector3d(0, 0, kG * p.b.mass_kg()), Eigen::Vector3d::Zero());
    if (wrench) {
      const CouplingWrench w = coupling_wrench(p.pair, p.a, world.state(a), p.b, world.state(b), spec);
      world.apply(a, w.force_W[0], w.torque_W[0]);
      world.apply(b, w.force_W[1], w.torque_W[1]);
    }
    world.step();
  }
  DockingMeasure measure_now() const { return measure(p.pair, p.a, world.state(a), p.b, world.state(b)); }
};

// From a capture at this state, flown for `limit_s`: the time the latch gate has held for
// latch_hold_s, and the largest wrench the pull applied.
struct Closing {
  std::optional<double> latched_s;
  std::optional<double> within_1mm_s;  // the position error first below 1 mm and the attitude below 0.05 deg
  double max_force_N = 0, max_torque_Nm = 0;
  double min_gap_m = 1;
};

Closing close(Flight& f, const scenario::DockingSpec& spec, double dt, double limit_s) {
  Closing c;
  LatchPair latch;
  const int steps = static_cast<int>(std::lround(limit_s / dt));
  for (int i = 0; i <= steps; ++i) {
    const double t = i * dt;
    const DockingMeasure m = f.measure_now();
    c.min_gap_m = std::min(c.min_gap_m, m.axial_gap_m);
    if (!c.within_1mm_s && m.error_R.norm() < 1e-3 && m.attitude_deg < 0.05) c.within_1mm_s = t;
    if (latch.update(m, t, spec).event == LatchEvent::Latched) c.latched_s = t;
    EXPECT_NE(latch.state(), LatchState::Free) << t;
    f.step(spec);
    if (f.pull.valid()) {
      const PullWrench w = f.world.pull_wrench(f.pull);
      c.max_force_N = std::max(c.max_force_N, w.force_W.norm());
      c.max_torque_Nm = std::max(c.max_torque_Nm, w.torque_W.norm());
    }
  }
  return c;
}

TEST(SlotPullConstraint, RowBoundsKeepTheForceAndTorqueNormsWhateverTheError) {
  // Far off its slot, fast and turned: every row is pushed to its bound, and the norms stay
  // within the docking bounds: the box of the row bounds lies inside the ball.
  for (const auto r : {Representation::Collapsed, Representation::Links}) {
    SCOPED_TRACE(name(r));
    const Pair p(1);
    scenario::DockingSpec spec;
    BodyState sa;
    sa.com_W = Eigen::Vector3d(0, 0, 10);
    const BodyState sb = off_slot(p, sa, Eigen::Vector3d(0.3, -0.4, 0.2),
                                  Eigen::Quaterniond(Eigen::AngleAxisd(20 * kDeg, Eigen::Vector3d(1, 2, -1).normalized())),
                                  Eigen::Vector3d(0.5, 0.2, -0.1), Eigen::Vector3d(0.1, -0.3, 0.2));
    Flight f(p, 1e-3, r, sa, sb, false, spec);
    double max_force = 0, max_torque = 0;
    std::array<double, 6> max_share = {0, 0, 0, 0, 0, 0};  // of each row's bound
    for (int i = 0; i < 500; ++i) {
      f.step(spec);
      const PullWrench w = f.world.pull_wrench(f.pull);
      double sum_force_bound2 = 0, sum_torque_bound2 = 0;
      for (std::size_t row = 0; row < 6; ++row) {
        ASSERT_LE(std::abs(w.row_load[row]), w.row_bound[row] * (1 + 1e-12)) << "row " << row << " step " << i;
        max_share[row] = std::max(max_share[row], std::abs(w.row_load[row]) / w.row_bound[row]);
        (row < 3 ? sum_force_bound2 : sum_torque_bound2) += w.row_bound[row] * w.row_bound[row];
      }
      EXPECT_NEAR(std::sqrt(sum_force_bound2), spec.pull_force_N, 1e-12);
      EXPECT_NEAR(std::sqrt(sum_torque_bound2), spec.pull_torque_Nm, 1e-12);
      ASSERT_LE(w.force_W.norm(), spec.pull_force_N * (1 + 1e-12)) << i;
      ASSERT_LE(w.torque_W.norm(), spec.pull_torque_Nm * (1 + 1e-12)) << i;
      max_force = std::max(max_force, w.force_W.norm());
      max_torque = std::max(max_torque, w.torque_W.norm());
    }
    // The bounds are reached: the main rows carry nearly all of it.
    EXPECT_GT(max_force, 0.95 * spec.pull_force_N);
    EXPECT_GT(max_torque, 0.95 * spec.pull_torque_Nm);
    // Every row, the cross rows too, is clamped at its bound at some step, and the norms held
    // there as well.
    for (std::size_t row = 0; row < 6; ++row) EXPECT_GT(max_share[row], 1 - 1e-9) << "row " << row;
    // Another bound, the same rule (dock_timeout's tiny pull).
    spec.pull_force_N = 1e-4;
    spec.pull_torque_Nm = 1e-5;
    Flight weak(p, 1e-3, r, sa, sb, false, spec);
    for (int i = 0; i < 100; ++i) {
      weak.step(spec);
      const PullWrench w = weak.world.pull_wrench(weak.pull);
      ASSERT_LE(w.force_W.norm(), 1e-4 * (1 + 1e-12));
      ASSERT_LE(w.torque_W.norm(), 1e-5 * (1 + 1e-12));
      ASSERT_GT(w.force_W.norm(), 0.9e-4);
    }
  }
}

TEST(SlotPullConstraint, BelowTheBoundsTheRelativeMotionFollowsTheCriticallyDampedLaw) {
  // A 1 mm gap along the slot axis, at rest: x(t) = x0 (1 + w t) e^(-w t) for the relative
  // motion, whatever the two bodies weigh (Bullet's effective mass of each row).
  for (const int level : {0, 1}) {
    SCOPED_TRACE(level);
    const Pair p(level);
    const scenario::DockingSpec spec;
    BodyState sa;
    sa.com_W = Eigen::Vector3d(0, 0, 10);
    const double x0 = 1e-3, dt = 1e-3, w = spec.pull_frequency_rad_s;
    Flight f(p, dt, Representation::Collapsed, sa, off_slot(p, sa, x0 * p.pair.axis, Eigen::Quaterniond::Identity()),
             false, spec);
    double worst = 0;
    for (int i = 1; i <= 1500; ++i) {
      f.step(spec);
      const double t = i * dt;
      const double expected = x0 * (1 + w * t) * std::exp(-w * t);
      worst = std::max(worst, std::abs(f.measure_now().axial_gap_m - expected));
    }
    EXPECT_LT(worst, 2e-3 * x0);  // the integrator's O(w h); with Bullet's default sweeps it was 1.5e-2 off
    EXPECT_LT(f.measure_now().lateral_m, 1e-3 * x0);
    EXPECT_LT(f.measure_now().attitude_deg, 1e-6);
  }
}

TEST(SlotPullConstraint, ClosesATwoCentimetreTwoDegreeOffsetAsFastAsTheWrench) {
  // Captured 2 cm out along the slot axis, 1 cm across it and 2 deg turned, at rest: both pulls
  // latch, the constraint within a time comparable to the wrench's, without passing the slot.
  for (const auto& [level, r] : {std::pair{0, Representation::Collapsed}, std::pair{1, Representation::Collapsed},
                                 std::pair{1, Representation::Links}}) {
    const std::string what = fmt::format("level {} {}", level, name(r));
    SCOPED_TRACE(what);
    const Pair p(level);
    const scenario::DockingSpec spec;
    BodyState sa;
    sa.com_W = Eigen::Vector3d(0, 0, 10);
    const Eigen::Vector3d across = p.pair.axis.cross(Eigen::Vector3d::UnitZ()).normalized();
    const BodyState sb = off_slot(p, sa, 0.02 * p.pair.axis + 0.01 * across,
                                  Eigen::Quaterniond(Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d(1, 2, -0.5).normalized())));
    const double dt = 1e-3;
    Flight with_constraint(p, dt, r, sa, sb, false, spec), with_wrench(p, dt, r, sa, sb, true, spec);
    const Closing c = close(with_constraint, spec, dt, 3.0), w = close(with_wrench, spec, dt, 3.0);
    ASSERT_TRUE(c.latched_s);
    ASSERT_TRUE(w.latched_s);
    ASSERT_TRUE(c.within_1mm_s);
    EXPECT_LT(*c.latched_s, 1.5 * *w.latched_s);
    EXPECT_GT(*c.latched_s, 0.5 * *w.latched_s);
    EXPECT_LT(*c.latched_s, 1.5);  // well inside the 3 s timeout
    EXPECT_GT(c.min_gap_m, -1e-3);
    EXPECT_LE(c.max_force_N, spec.pull_force_N);
    EXPECT_LE(c.max_torque_Nm, spec.pull_torque_Nm);
    RecordProperty(what + " constraint_latch_s", fmt::format("{}", *c.latched_s));
    RecordProperty(what + " wrench_latch_s", fmt::format("{}", *w.latched_s));
  }
}

TEST(SlotPullConstraint, ClosingTimeBarelyDependsOnTheStep) {
  // The row targets are one implicit Euler step of the continuous law: the closing time at
  // 500 Hz and at 2 kHz differ by the integrator's O(w h) (an ERP pull's time constant, h / erp,
  // would change fourfold).
  const Pair p(0);
  const scenario::DockingSpec spec;
  BodyState sa;
  sa.com_W = Eigen::Vector3d(0, 0, 10);
  const Eigen::Vector3d across = p.pair.axis.cross(Eigen::Vector3d::UnitZ()).normalized();
  const BodyState sb = off_slot(p, sa, 0.02 * p.pair.axis - 0.01 * across,
                                Eigen::Quaterniond(Eigen::AngleAxisd(2 * kDeg, Eigen::Vector3d(0, 1, 1).normalized())));
  std::optional<double> latched[2], within[2];
  const double dts[2] = {1.0 / 500, 1.0 / 2000};
  for (int k = 0; k < 2; ++k) {
    Flight f(p, dts[k], Representation::Collapsed, sa, sb, false, spec);
    const Closing c = close(f, spec, dts[k], 3.0);
    latched[k] = c.latched_s;
    within[k] = c.within_1mm_s;
  }
  ASSERT_TRUE(latched[0] && latched[1] && within[0] && within[1]);
  RecordProperty("latch_s_500_2000_Hz", fmt::format("{} {}", *latched[0], *latched[1]));
  RecordProperty("within_1mm_s_500_2000_Hz", fmt::format("{} {}", *within[0], *within[1]));
  EXPECT_LT(std::abs(*latched[0] - *latched[1]), 0.01 * *latched[1]) << *latched[0] << " " << *latched[1];
  EXPECT_LT(std::abs(*within[0] - *within[1]), 0.01 * *within[1]) << *within[0] << " " << *within[1];
}

// Both bodies moving and turning, the arriving one 4 cm off its slot, 4 deg turned and 0.3 m/s
// off its slot's velocity: the pull starts at its bounds.
struct MovingPair {
  BodyState sa, sb;
  explicit MovingPair(const Pair& p) {
    sa.com_W = Eigen::Vector3d(1, -2, 10);
    sa.velocity_W = Eigen::Vector3d(0.1, 0.05, -0.02);
    sa.omega_W = Eigen::Vector3d(0.01, -0.02, 0.015);
    sb = off_slot(p, sa, Eigen::Vector3d(0.03, -0.02, 0.01),
                  Eigen::Quaterniond(Eigen::AngleAxisd(4 * kDeg, Eigen::Vector3d(1, 0, 1).normalized())),
                  Eigen::Vector3d(-0.2, 0.2, 0.03), Eigen::Vector3d(-0.02, 0.01, 0.03));
  }
};

// The pair's linear momentum and angular momentum about the world origin.
std::pair<Eigen::Vector3d, Eigen::Vector3d> momenta(const Pair& p, const PhysicsWorld& world, int a, int b) {
  const BodyState s0 = world.state(a), s1 = world.state(b);
  return {linear_momentum_kgm_s(p.a.mass_kg(), s0) + linear_momentum_kgm_s(p.b.mass_kg(), s1),
          angular_momentum_kgm2_s(p.a.mass_kg(), p.a.mass_G.inertia_kgm2, s0) +
              angular_momentum_kgm2_s(p.b.mass_kg(), p.b.mass_G.inertia_kgm2, s1)};
}

TEST(SlotPullConstraint, ThePairKeepsItsMomentum) {
  // No gravity (balanced), no rotors, no contacts: only the pull acts between the two, at its
  // bounds at first, for 2 s until the body sits in its slot. One base at each com (collapsed):
  // Bullet's integrator keeps a free body's momenta, so what is left is the pull's.
  for (const int level : {0, 1}) {
    SCOPED_TRACE(level);
    const Pair p(level);
    const scenario::DockingSpec spec;
    const MovingPair m(p);
    Flight f(p, 1e-3, Representation::Collapsed, m.sa, m.sb, false, spec);
    const auto [l0, h0] = momenta(p, f.world, f.a, f.b);
    double max_force = 0;
    for (int i = 0; i < 2000; ++i) {
      f.step(spec);
      max_force = std::max(max_force, f.world.pull_wrench(f.pull).force_W.norm());
    }
    const auto [l1, h1] = momenta(p, f.world, f.a, f.b);
    EXPECT_GT(max_force, (level == 0 ? 0.3 : 0.95) * spec.pull_force_N);  // two modules need less
    EXPECT_LT(f.measure_now().error_R.norm(), 2e-3);
    EXPECT_LT((l1 - l0).norm(), 1e-9 * l0.norm());
    EXPECT_LT((h1 - h0).norm(), 1e-9 * h0.norm());
  }
}

TEST(SlotPullConstraint, EachStepAddsNoNetImpulse) {
  // Both representations, step by step against the same pair flown on without the pull from
  // the same state: the pull changes the pair's momenta by nothing, though it applies up to
  // 2 N ms a step (2e-3 of the momentum). What is left is Bullet's integration of a free body,
  // first order in the step and dependent on the spin that the pull changes: the gyroscopic term
  // (1e-11 of the angular momentum), and for a links body, whose base is off its com, the
  // turning of that offset (4e-8 of either momentum; over many steps a free links body drifts
  // by 1e-5).
  for (const auto r : {Representation::Collapsed, Representation::Links}) {
    SCOPED_TRACE(name(r));
    const Pair p(1);
    const scenario::DockingSpec spec;
    const MovingPair m(p);
    scenario::DockingSpec none = spec;  // the wrench path with no pull: free flight
    none.pull_force_N = none.pull_torque_Nm = 0;
    Flight f(p, 1e-3, r, m.sa, m.sb, false, spec);
    double worst_l = 0, worst_h = 0, impulse = 0;
    for (int i = 0; i < 300; ++i) {
      Flight free(p, 1e-3, r, f.world.state(f.a), f.world.state(f.b), true, none);
      const auto [l0, h0] = momenta(p, f.world, f.a, f.b);
      f.step(spec);
      free.step(none);
      const auto [l1, h1] = momenta(p, f.world, f.a, f.b);
      const auto [lf, hf] = momenta(p, free.world, free.a, free.b);
      ASSERT_GT(f.world.pull_wrench(f.pull).force_W.norm(), 1e-3) << i;  // it pulls
      impulse = std::max(impulse, f.world.pull_wrench(f.pull).force_W.norm() * 1e-3 / l0.norm());
      worst_l = std::max(worst_l, ((l1 - l0) - (lf - l0)).norm() / l0.norm());
      worst_h = std::max(worst_h, ((h1 - h0) - (hf - h0)).norm() / h0.norm());
    }
    EXPECT_GT(impulse, 2e-3);
    const bool links = r == Representation::Links;
    EXPECT_LT(worst_l, links ? 1e-6 : 1e-14);
    EXPECT_LT(worst_h, links ? 1e-6 : 1e-10);
  }
}

TEST(SlotPullConstraint, RemovedWithEitherBodyAndOnItsOwn) {
  for (const auto r : {Representation::Collapsed, Representation::Links}) {
    SCOPED_TRACE(name(r));
    const Pair p(1);
    const scenario::DockingSpec spec;
    BodyState sa;
    sa.com_W = Eigen::Vector3d(0, 0, 10);
    const BodyState sb = off_slot(p, sa, Eigen::Vector3d(0.02, 0, 0), Eigen::Quaterniond::Identity());
    BodyState far = sa;
    far.com_W.x() += 5;
    PhysicsWorld world(1e-3);
    const int a = world.add_body(p.a, sa, r);
    const int b = world.add_body(p.b, sb, r);
    const int c = world.add_body(p.b, far, r);
    world.set_pair_collision(a, b, false);
    const PullId ab = world.add_pull(b, a, slot_pull_def(p.pair, p.a, p.b, spec));
    const PullId cb = world.add_pull(c, a, slot_pull_def(p.pair, p.a, p.b, spec));
    EXPECT_EQ(world.counts().multibody_constraints, 2);
    for (int i = 0; i < 10; ++i) world.step();
    EXPECT_GT(world.pull_wrench(ab).force_W.norm(), 0.0);
    // On its own: the other stays.
    world.remove_pull(cb);
    EXPECT_FALSE(world.has_pull(cb));
    EXPECT_TRUE(world.has_pull(ab));
    EXPECT_EQ(world.counts().multibody_constraints, 1);
    // With a body (the receiving one: as a merge removes it): gone before the multibody is.
    world.remove_body(a);
    EXPECT_FALSE(world.has_pull(ab));
    EXPECT_EQ(world.counts().multibody_constraints, 0);
    // The others fly on unpulled: b now falls freely, exactly.
    const Eigen::Vector3d v = world.state(b).velocity_W;
    world.step();
    EXPECT_LT((world.state(b).velocity_W - v - Eigen::Vector3d(0, 0, -kG * 1e-3)).norm(), 1e-12);
    // Handles are not reused; a new pull between the survivors works.
    const PullId bc = world.add_pull(b, c, slot_pull_def(p.pair, p.a, p.b, spec));
    EXPECT_EQ(bc.value, 2);
    world.set_pair_collision(b, c, false);
    world.step();
    EXPECT_GT(world.pull_wrench(bc).force_W.norm(), 0.0);
    world.remove_body(b);
    EXPECT_FALSE(world.has_pull(bc));
    EXPECT_EQ(world.counts().multibody_constraints, 0);
    world.step();
  }
}

}  // namespace
}  // namespace ftasim::engine
