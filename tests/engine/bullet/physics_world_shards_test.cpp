// Tests of PhysicsWorld's shards (engine/bullet/shard_layout.h): free bodies move as in one world, bodies of two shards still collide and pull, penetrations and counts see every shard, a saved state with shards steps on identically.
#include "engine/bullet/physics_world.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <memory>
#include <vector>

#include <gtest/gtest.h>

#include "engine/bullet/shard_layout.h"
#include "tests/engine/test_scenarios.h"

namespace ftasim::engine {
namespace {

using testing::scenario_of_level;

constexpr double kDt = 1e-3;
constexpr double kSpacing_m = 1.5;
constexpr int kColumns = 16;  // kShardMinBodies bodies on a grid 16 wide, 32 deep: split across y

BodyModel tetracopter() {
  const scenario::Scenario s = scenario_of_level(0);
  return compile_body(s, s.initial[0]);
}

BodyState on_grid(int i, double z_m = 10.0) {
  BodyState s;
  s.com_W = Eigen::Vector3d(kSpacing_m * (i % kColumns), kSpacing_m * (i / kColumns), z_m);
  s.q_WB = Eigen::Quaterniond(Eigen::AngleAxisd(0.01 * i, Eigen::Vector3d(1, 2, 3).normalized()));
  return s;
}

// A different force and torque on every body, changing with time: nearly its weight.
void push(PhysicsWorld& w, int world_index, int body, int step, double mass_kg) {
  const double k = 1.0 + 0.05 * std::sin(0.37 * body + 0.01 * step);
  w.apply(world_index, Eigen::Vector3d(0.1 * std::cos(body + 0.02 * step), 0.05 * std::sin(body), k * mass_kg * 9.80665),
          Eigen::Vector3d(0.001 * std::sin(0.1 * step), 0.002, -0.001 * std::cos(body)));
}

bool same_bits(const BodyState& a, const BodyState& b) {
  return std::memcmp(a.com_W.data(), b.com_W.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.velocity_W.data(), b.velocity_W.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.omega_W.data(), b.omega_W.data(), sizeof(double) * 3) == 0 &&
         std::memcmp(a.q_WB.coeffs().data(), b.q_WB.coeffs().data(), sizeof(double) * 4) == 0;
}

TEST(ShardLayout, CountDependsOnTheBodiesAlone) {
  EXPECT_EQ(shard_count_for(1), 1);
  EXPECT_EQ(shard_count_for(kShardMinBodies - 1), 1);
  EXPECT_EQ(shard_count_for(kShardMinBodies), 2);
  EXPECT_EQ(shard_count_for(1023), 2);
  EXPECT_EQ(shard_count_for(1024), 4);
  EXPECT_EQ(shard_count_for(2048), 8);
  EXPECT_EQ(shard_count_for(100000), kMaxShards);
}

TEST(ShardLayout, SpatialSplitIsBalancedAndNumberedByLowestBody) {
  // 32 x 32 bodies by rows: quadrants, numbered so that the low rows come first.
  std::vector<BodySphere> spheres;
  std::vector<int> bodies;
  for (int i = 0; i < 1024; ++i) {
    spheres.push_back({Eigen::Vector3d(i % 32, i / 32, 0.0), 0.6});
    bodies.push_back(i);
  }
  const std::vector<int> shard = spatial_split(bodies, spheres, 4);
  std::vector<int> count(4, 0);
  for (int i = 0; i < 1024; ++i) ++count[static_cast<std::size_t>(shard[static_cast<std::size_t>(i)])];
  EXPECT_EQ(count, std::vector<int>({256, 256, 256, 256}));
  EXPECT_EQ(shard[0], 0);
  EXPECT_EQ(shard[31], 1);     // row 0, the other half in x
  EXPECT_EQ(shard[32 * 31], 2);
  EXPECT_EQ(shard[1023], 3);
  // Bodies whose spheres overlap may touch; those apart by more do not.
  EXPECT_TRUE(may_touch(spheres[0], spheres[1]));
  EXPECT_FALSE(may_touch(spheres[0], spheres[2]));
}

TEST(PhysicsWorldShards, FreeBodiesInShardsMoveExactlyAsInOneWorld) {
  // kShardMinBodies free bodies in one sharded world against the same bodies in two worlds of
  // half as many (each one Bullet world): bodies that share no contact do not feel each other,
  // and neither do their worlds, to the last bit.
  const BodyModel body = tetracopter();
  const int n = kShardMinBodies;
  PhysicsWorld sharded(kDt);
  PhysicsWorld low(kDt), high(kDt);
  for (int i = 0; i < n; ++i) {
    sharded.add_body(body, on_grid(i));
    (i < n / 2 ? low : high).add_body(body, on_grid(i));
  }
  for (int step = 0; step < 300; ++step) {
    for (int i = 0; i < n; ++i) {
      push(sharded, i, i, step, body.mass_kg());
      push(i < n / 2 ? low : high, i < n / 2 ? i : i - n / 2, i, step, body.mass_kg());
    }
    sharded.step();
    low.step();
    high.step();
  }
  EXPECT_EQ(sharded.shards(), 2);
  EXPECT_EQ(low.shards(), 1);
  int differ = 0;
  for (int i = 0; i < n; ++i)
    if (!same_bits(sharded.state(i), (i < n / 2 ? low : high).state(i < n / 2 ? i : i - n / 2))) ++differ;
  EXPECT_EQ(differ, 0);
  const WorldCounts c = sharded.counts();
  EXPECT_EQ(c.bodies_live, n);
  EXPECT_EQ(c.collision_objects, n + 1);  // one collider each and the ground, once
  EXPECT_EQ(sharded.last_step_changes().bodies_moved, 0);
}

// Two bodies of the grid's middle column, one on each side of the split, flying at each other.
struct HeadOn {
  int a = 7 * kColumns + 3 + 8 * kColumns;  // row 15
  int b = a + kColumns;                      // row 16
};

void fly_head_on(PhysicsWorld& w, const BodyModel& body, bool spectators) {
  const HeadOn h;
  for (int i = 0; i < kShardMinBodies; ++i) {
    if (!spectators && i != h.a && i != h.b) continue;
    BodyState s = on_grid(i);
    if (i == h.a) s.velocity_W = Eigen::Vector3d(0, 3.0, 0);
    if (i == h.b) s.velocity_W = Eigen::Vector3d(0, -3.0, 0);
    w.add_body(body, s);
  }
}

TEST(PhysicsWorldShards, BodiesOfTwoShardsThatFlyIntoEachOtherCollideAsInOneWorld) {
  const BodyModel body = tetracopter();
  const HeadOn h;
  PhysicsWorld sharded(kDt), pair(kDt);
  fly_head_on(sharded, body, true);
  fly_head_on(pair, body, false);
  sharded.step();
  pair.step();
  ASSERT_EQ(sharded.shards(), 2);
  ASSERT_NE(sharded.shard_of(h.a), sharded.shard_of(h.b));
  bool touched = false, moved = false;
  for (int step = 0; step < 600; ++step) {
    for (int i = 0; i < sharded.bodies_added(); ++i) sharded.apply(i, Eigen::Vector3d(0, 0, body.mass_kg() * 9.80665), Eigen::Vector3d::Zero());
    for (int i = 0; i < 2; ++i) pair.apply(i, Eigen::Vector3d(0, 0, body.mass_kg() * 9.80665), Eigen::Vector3d::Zero());
    sharded.step();
    pair.step();
    touched = touched || sharded.touches(h.a, h.b);
    moved = moved || sharded.last_step_changes().bodies_moved > 0;
    EXPECT_EQ(sharded.touches(h.a, h.b), pair.touches(0, 1)) << "step " << step;
  }
  EXPECT_TRUE(touched);
  EXPECT_TRUE(moved);
  EXPECT_EQ(sharded.shard_of(h.a), sharded.shard_of(h.b));
  // They bounced off each other, exactly as the two alone in one world did.
  EXPECT_LT(sharded.state(h.a).velocity_W.y(), 0.5);
  EXPECT_TRUE(same_bits(sharded.state(h.a), pair.state(0)));
  EXPECT_TRUE(same_bits(sharded.state(h.b), pair.state(1)));
}

TEST(PhysicsWorldShards, AGroupThatMayTouchMovesWhole) {
  // A chain across the split, column 3: p2 and p below it, q and r above, each within reach of
  // the next and r out of p's. p-q seeds the group; two bodies on each side: the lower shard
  // takes it, r included, though r may touch only q.
  const BodyModel body = tetracopter();
  double radius_m = 0;
  for (const Eigen::Vector3d& c : body.module_centres_B) radius_m = std::max(radius_m, c.norm());
  radius_m += body.module_circumradius_m + kModuleColliderMargin_m;
  const double reach_m = radius_m + contact_margin_m(radius_m);
  const double gap_m = 0.9 * 2 * reach_m;  // within reach of the next; twice that is out of reach
  const int p2 = 14 * kColumns + 3, p = p2 + kColumns, q = p + kColumns, r = q + kColumns;
  ASSERT_LT(2 * gap_m, kSpacing_m - 0.1);  // r stays out of reach of row 16's other bodies
  const auto chain = [&](double p_offset_m) {
    auto w = std::make_unique<PhysicsWorld>(kDt);
    for (int i = 0; i < kShardMinBodies; ++i) {
      BodyState s = on_grid(i);
      const double y0 = kSpacing_m * 15;
      if (i == p2) s.com_W.y() = y0 - gap_m;
      if (i == p) s.com_W.y() = y0 + p_offset_m;
      if (i == q) s.com_W.y() = y0 + gap_m;
      if (i == r) s.com_W.y() = y0 + 2 * gap_m;
      w->add_body(body, s);
    }
    w->begin_step();  // the split, then the proximity pass
    w->end_step();
    return w;
  };
  // With p out of q's reach, the split leaves q and r in the upper shard ...
  const auto apart = chain(-0.5 * gap_m);
  ASSERT_EQ(apart->shards(), 2);
  for (const int b : {p2, p}) EXPECT_EQ(apart->shard_of(b), 0) << b;
  for (const int b : {q, r}) EXPECT_EQ(apart->shard_of(b), 1) << b;
  // ... and with it within reach, the group moves to the lower one whole.
  const auto joined = chain(0.0);
  for (const int b : {p2, p, q, r}) EXPECT_EQ(joined->shard_of(b), 0) << b;
  EXPECT_EQ(joined->shard_of(q - 1), 1);  // row 16's others stay
}

TEST(PhysicsWorldShards, PenetrationsAndPullsJoinTheShardsOfTheirBodies) {
  const BodyModel body = tetracopter();
  PhysicsWorld w(kDt);
  for (int i = 0; i < kShardMinBodies; ++i) w.add_body(body, on_grid(i));
  w.step();
  ASSERT_EQ(w.shards(), 2);
  const int far = kShardMinBodies - 1;  // the high shard's last body
  ASSERT_EQ(w.shard_of(far), 1);
  // A new body goes into the shard with the fewest (the low one, on a tie), here inside the high one's body.
  BodyState s = on_grid(far);
  s.com_W.x() += 0.05;
  const int added = w.add_body(body, s);
  EXPECT_EQ(w.shard_of(added), 0);
  const std::vector<BodyPenetration> p = w.body_penetrations();
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(p[0].body_a, far);
  EXPECT_EQ(p[0].body_b, added);
  EXPECT_GT(p[0].depth_m, 0.0);
  EXPECT_EQ(w.shard_of(added), w.shard_of(far));
  w.remove_body(added);
  // A pull between bodies of two shards: into one.
  const int a = 0, b = far - 1;
  ASSERT_NE(w.shard_of(a), w.shard_of(b));
  const PullId pull = w.add_pull(a, b, SlotPullDef{Eigen::Vector3d(-0.5, 0, 0), SlotPullLaw{2.0, 1.0, 3.0, 1.0}});
  EXPECT_EQ(w.shard_of(a), w.shard_of(b));
  EXPECT_EQ(w.counts().multibody_constraints, 1);
  w.step();
  EXPECT_GT(w.pull_wrench(pull).force_W.norm(), 0.0);
  const WorldCounts c = w.counts();
  EXPECT_EQ(c.bodies_live, kShardMinBodies);
  EXPECT_EQ(c.collision_objects, kShardMinBodies + 1);
}

TEST(PhysicsWorldShards, ASavedStateWithShardsStepsOnIdentically) {
  // After a collision across shards (moved bodies, their contacts' warm start) and with a pull
  // between bodies that came from two shards.
  const BodyModel body = tetracopter();
  const HeadOn h;
  PhysicsWorld original(kDt);
  fly_head_on(original, body, true);
  const SlotPullDef def{Eigen::Vector3d(-0.5, 0, 0), SlotPullLaw{2.0, 1.0, 3.0, 1.0}};
  const auto weights = [&](PhysicsWorld& w) {
    for (int i = 0; i < w.bodies_added(); ++i)
      if (!w.removed(i)) w.apply(i, Eigen::Vector3d(0, 0, body.mass_kg() * 9.80665), Eigen::Vector3d::Zero());
  };
  PullId pull;
  for (int step = 0; step < 400; ++step) {
    if (step == 5) pull = original.add_pull(0, kShardMinBodies - 1, def);
    if (step == 7) original.remove_body(20);
    weights(original);
    original.step();
  }
  ASSERT_EQ(original.shard_of(h.a), original.shard_of(h.b));
  const WorldState saved = original.save_state();
  EXPECT_EQ(saved.shards, 2);
  PhysicsWorld restored(kDt);
  for (int i = 0; i < original.bodies_added(); ++i)
    if (!original.removed(i)) restored.add_body_at(i, body, original.state(i), scenario::Representation::Collapsed);
  restored.restore_pull(pull, 0, kShardMinBodies - 1, def);
  restored.restore_state(saved);
  EXPECT_EQ(restored.shards(), 2);
  for (int i = 0; i < original.bodies_added(); ++i) {
    if (!original.removed(i)) {
      EXPECT_EQ(restored.shard_of(i), original.shard_of(i));
    }
  }
  for (int step = 0; step < 200; ++step) {
    weights(original);
    weights(restored);
    original.step();
    restored.step();
  }
  int differ = 0;
  for (int i = 0; i < original.bodies_added(); ++i)
    if (!original.removed(i) && !same_bits(original.state(i), restored.state(i))) ++differ;
  EXPECT_EQ(differ, 0);
  EXPECT_EQ(restored.save_state().manifolds.size(), original.save_state().manifolds.size());
}

}  // namespace
}  // namespace ftasim::engine
