// Tests of engine/bullet/physics_world's obstacles (static boxes and cylinders in every shard) and of its touching body pairs.
#include "engine/bullet/physics_world.h"

#include <cmath>

#include <gtest/gtest.h>

#include "engine/initial_contacts.h"
#include "tests/engine/test_scenarios.h"
#include "tests/obstacle_shapes.h"

namespace ftasim::engine {
namespace {

using testing::scenario_of_level;
using ftasim::testing::box;
using ftasim::testing::cylinder;

GroundDef field(std::vector<scenario::Obstacle> obstacles) {
  GroundDef g;
  g.obstacles = std::move(obstacles);
  return g;
}

// A module dropped onto the second of two boxes comes to rest on its top face, as it would on
// the ground raised to that height: its centre at the box's top plus the resting height.
TEST(PhysicsWorldObstacles, BodyRestsOnABoxTopAsOnTheGround) {
  const scenario::Scenario s = scenario_of_level(0);
  const BodyModel body = compile_body(s, s.initial[0]);
  const double top_m = 1.2;
  PhysicsWorld world(1e-3, field({box({5, 5, 0.5}, {1, 1, 1}), box({0, 0, 0.6}, {2, 1.5, top_m}, 30.0)}));
  BodyState start;
  start.com_W = Eigen::Vector3d(0.1, -0.1, top_m + 0.3);
  const int b = world.add_body(body, start);
  for (int i = 0; i < 3000; ++i) world.step();
  const ObstacleContact c = world.obstacle_contact(b);
  EXPECT_TRUE(c.touching);
  EXPECT_EQ(c.obstacle, 1);
  EXPECT_FALSE(world.ground_contact(b).near());
  // The same drop onto the ground.
  PhysicsWorld flat(1e-3);
  start.com_W.z() -= top_m;
  const int g = flat.add_body(body, start);
  for (int i = 0; i < 3000; ++i) flat.step();
  ASSERT_TRUE(flat.ground_contact(g).touching);
  const double rest_z = top_m + resting_centre_height_m(s.module, 0, {0, 0, 0});
  EXPECT_NEAR(world.state(b).com_W.z(), rest_z, 5e-3);  // Bullet's contact slop: a few mm
  EXPECT_NEAR(world.state(b).com_W.z() - flat.state(g).com_W.z(), top_m, 1e-4);
  EXPECT_LT(world.state(b).velocity_W.norm(), 1e-3);
}

// A body pushed sideways into a vertical cylinder stops against it: its nearest point on the
// cylinder's surface, at the radius from the axis.
TEST(PhysicsWorldObstacles, CylinderStopsABodyAtItsRadius) {
  const scenario::Scenario s = scenario_of_level(0);
  const BodyModel body = compile_body(s, s.initial[0]);
  const double radius = 0.4;
  PhysicsWorld world(1e-3, field({cylinder({2.0, 0.0, 2.0}, radius, 4.0)}));
  BodyState start;
  start.com_W = Eigen::Vector3d(0.0, 0.0, 2.0);
  const int b = world.add_body(body, start);
  bool met = false;
  for (int i = 0; i < 3000 && !met; ++i) {
    // Against gravity and pushed along +x at about 1 m/s^2.
    world.apply(b, Eigen::Vector3d(body.mass_kg() * 1.0, 0.0, body.mass_kg() * 9.80665), Eigen::Vector3d::Zero());
    world.step();
    met = world.obstacle_contact(b).touching;
  }
  ASSERT_TRUE(met);
  const ObstacleContact c = world.obstacle_contact(b);
  EXPECT_EQ(c.obstacle, 0);
  EXPECT_NEAR(std::hypot(c.point_W.x() - 2.0, c.point_W.y()), radius + c.distance_m, 3e-3);
  EXPECT_LT(world.state(b).com_W.x(), 2.0 - radius);
}

// Obstacles are not bodies: counts() leaves them out; a body far from them has no contact.
TEST(PhysicsWorldObstacles, CountsLeaveObstaclesOutAndFarBodiesHaveNoContact) {
  const scenario::Scenario s = scenario_of_level(0);
  const BodyModel body = compile_body(s, s.initial[0]);
  PhysicsWorld plain(1e-3), with(1e-3, field({box({0, 3, 1}, {1, 1, 2}), cylinder({3, 0, 1}, 0.3, 2)}));
  BodyState start;
  start.com_W = Eigen::Vector3d(0, 0, 2);
  const int a = plain.add_body(body, start), b = with.add_body(body, start);
  plain.step();
  with.step();
  EXPECT_EQ(plain.counts().collision_objects, with.counts().collision_objects);
  EXPECT_FALSE(with.obstacle_contact(b).near());
  EXPECT_EQ(with.obstacle_contact(b).obstacle, -1);
  // Far from them, the obstacles change nothing of the flight.
  EXPECT_EQ(plain.state(a).com_W, with.state(b).com_W);
}

// obstacle_penetrations: a module whose lowest vertex is placed 2 cm, then 3 cm, into a box's
// top face. Bullet's narrow phase finds the hull about 3 mm less deep than its vertices say (a
// module rests on the ground as much lower than resting_centre_height_m: the same offset, see
// BodyRestsOnABoxTopAsOnTheGround); one more centimetre down is one more of depth.
TEST(PhysicsWorldObstacles, PenetrationIntoABoxGrowsWithTheDepth) {
  const scenario::Scenario s = scenario_of_level(0);
  const BodyModel body = compile_body(s, s.initial[0]);
  const double below_m = resting_centre_height_m(s.module, 0, {0, 0, 0}) - kModuleColliderMargin_m;
  std::vector<double> depth;
  for (const double into : {0.02, 0.03}) {
    PhysicsWorld world(1e-3, field({box({0, 0, 0.5}, {2, 2, 1})}));
    BodyState start;
    start.com_W = Eigen::Vector3d(0, 0, 1.0 + below_m - into);
    world.add_body(body, start);
    const std::vector<ObstaclePenetration> p = world.obstacle_penetrations();
    ASSERT_EQ(p.size(), 1u);
    EXPECT_EQ(p[0].body, 0);
    EXPECT_EQ(p[0].obstacle, 0);
    EXPECT_NEAR(p[0].depth_m, into, 4e-3);
    depth.push_back(p[0].depth_m);
  }
  EXPECT_NEAR(depth[1] - depth[0], 0.01, 1e-4);
}

// touching_pairs: two modules pushed into each other touch; apart, none.
TEST(PhysicsWorldObstacles, TouchingPairsListBodiesInContact) {
  const scenario::Scenario s = scenario_of_level(0);
  const BodyModel body = compile_body(s, s.initial[0]);
  PhysicsWorld world(1e-3);
  BodyState a, b;
  a.com_W = Eigen::Vector3d(0, 0, 3);
  b.com_W = Eigen::Vector3d(0.6, 0, 3);
  BodyState far;
  far.com_W = Eigen::Vector3d(5, 5, 3);
  const int ia = world.add_body(body, a), ib = world.add_body(body, b), ic = world.add_body(body, far);
  world.step();
  EXPECT_TRUE(world.touching_pairs().empty());
  bool met = false;
  for (int i = 0; i < 2000 && !met; ++i) {
    const double hold = body.mass_kg() * 9.80665;
    world.apply(ia, Eigen::Vector3d(body.mass_kg() * 2.0, 0, hold), Eigen::Vector3d::Zero());
    world.apply(ib, Eigen::Vector3d(-body.mass_kg() * 2.0, 0, hold), Eigen::Vector3d::Zero());
    world.apply(ic, Eigen::Vector3d(0, 0, hold), Eigen::Vector3d::Zero());
    world.step();
    met = !world.touching_pairs().empty();
  }
  ASSERT_TRUE(met);
  ASSERT_EQ(world.touching_pairs().size(), 1u);
  EXPECT_EQ(world.touching_pairs()[0], (std::uint64_t(std::uint32_t(ia)) << 32) | std::uint32_t(ib));
  EXPECT_TRUE(world.touches(ia, ib));
  // Collisions off: no contact, no pair.
  world.set_pair_collision(ia, ib, false);
  world.step();
  EXPECT_TRUE(world.touching_pairs().empty());
}

// Obstacles stand in every shard: 512 modules in a grid split into shards, one of them dropped
// onto a box in the far corner; it rests there as it does alone in a world of one shard.
TEST(PhysicsWorldObstacles, EveryShardHasTheObstacles) {
  const scenario::Scenario s = scenario_of_level(0);
  const BodyModel body = compile_body(s, s.initial[0]);
  const scenario::Obstacle block = box({30.5, 30.5, 0.5}, {1.5, 1.5, 1});
  PhysicsWorld many(1e-3, field({block})), alone(1e-3, field({block}));
  BodyState dropped;
  dropped.com_W = Eigen::Vector3d(30.5, 30.5, 1.3);
  int on_box = -1;
  for (int i = 0; i < 512; ++i) {
    BodyState st;
    st.com_W = Eigen::Vector3d(1.5 * (i % 23), 1.5 * (i / 23), 3.0);
    const int k = many.add_body(body, i == 511 ? dropped : st);
    if (i == 511) on_box = k;
  }
  const int single = alone.add_body(body, dropped);
  for (int i = 0; i < 400; ++i) {
    many.step();
    alone.step();
  }
  ASSERT_GT(many.shards(), 1);
  EXPECT_TRUE(alone.obstacle_contact(single).touching);
  EXPECT_TRUE(many.obstacle_contact(on_box).touching);
  EXPECT_EQ(many.obstacle_contact(on_box).obstacle, 0);
  EXPECT_NEAR(many.state(on_box).com_W.z(), alone.state(single).com_W.z(), 1e-9);
}

}  // namespace
}  // namespace ftasim::engine
