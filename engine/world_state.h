// WorldState: what the Bullet world holds beyond the bodies' models (raw base states, contact manifolds with their warm-start impulses, pull order), Bullet-free.
#pragma once

#include <cstdint>
#include <vector>

#include <Eigen/Core>

namespace ftasim::engine {

// What PhysicsWorld::save_state reads out of Bullet and restore_state puts back, so that a world
// rebuilt from the bodies' models and this steps exactly as the saved one (engine/bullet).
struct WorldState {
  // Bullet's own numbers for each live body's base, in body-index order: a BodyState computed
  // from them rounds, and the next step starts from these, not from that.
  struct Base {
    Eigen::Vector3d position = Eigen::Vector3d::Zero();
    Eigen::Vector4d world_to_base_xyzw = Eigen::Vector4d(0, 0, 0, 1);  // Bullet's world-to-base rotation
    Eigen::Vector3d velocity = Eigen::Vector3d::Zero();
    Eigen::Vector3d omega = Eigen::Vector3d::Zero();
  };
  std::vector<Base> bases;
  // One contact point of a manifold: every field of Bullet's btManifoldPoint that the next
  // collision detection and solve read (the refresh, the point cache, the warm start).
  struct Point {
    Eigen::Vector3d local_a = Eigen::Vector3d::Zero(), local_b = Eigen::Vector3d::Zero();
    Eigen::Vector3d world_a = Eigen::Vector3d::Zero(), world_b = Eigen::Vector3d::Zero();
    Eigen::Vector3d normal_b = Eigen::Vector3d::Zero();
    Eigen::Vector3d lateral_1 = Eigen::Vector3d::Zero(), lateral_2 = Eigen::Vector3d::Zero();
    double distance_m = 0, friction = 0, rolling_friction = 0, spinning_friction = 0, restitution = 0;
    double impulse = 0, previous_rhs = 0, lateral_impulse_1 = 0, lateral_impulse_2 = 0;
    double motion_1 = 0, motion_2 = 0, cfm_or_stiffness = 0, erp_or_damping = 0, friction_cfm = 0;
    int part_a = 0, index_a = 0, part_b = 0, index_b = 0, flags = 0, lifetime = 0;
  };
  // A manifold with contact points, in the solver's (canonical) order: the colliders it joins
  // (body index, -1 the ground, -2 - i obstacle i; link, -1 the base), as Bullet orders them,
  // and its points.
  struct Manifold {
    int body_a = -1, link_a = -1, body_b = -1, link_b = -1;
    std::vector<Point> points;
  };
  std::vector<Manifold> manifolds;
  // The ground contact of each body that touches or was pushed (PhysicsWorld::ground_contact),
  // as the last step left it: what the engine reads before the next step.
  struct Ground {
    int body = 0;
    bool touching = false, pushed = false;
    double distance_m = 0;
    Eigen::Vector3d point_W = Eigen::Vector3d::Zero();
  };
  std::vector<Ground> grounds;
  std::vector<int> pull_order;                 // live pull handles, in the order the solver takes them
  std::vector<std::uint64_t> disabled_pairs;   // body pairs whose collisions are off (a << 32 | b, a < b), sorted
  int bodies_added = 0, pulls_added = 0;       // indices handed out so far (removed ones included)
  // The Bullet worlds the bodies are split into (PhysicsWorld::shards) and, with more than one,
  // each live body's, in body-index order; pull_order then runs shard after shard.
  int shards = 1;
  std::vector<int> body_shards;

  template <class V>
  void visit(V& v) {
    v(bodies_added);
    v(pulls_added);
    v(bases);
    v(manifolds);
    v(grounds);
    v(pull_order);
    v(disabled_pairs);
    v(shards);
    v(body_shards);
  }
};

template <class V>
void visit_fields(V& v, WorldState::Base& b) {
  v(b.position);
  v(b.world_to_base_xyzw);
  v(b.velocity);
  v(b.omega);
}
template <class V>
void visit_fields(V& v, WorldState::Point& p) {
  v(p.local_a);
  v(p.local_b);
  v(p.world_a);
  v(p.world_b);
  v(p.normal_b);
  v(p.lateral_1);
  v(p.lateral_2);
  v(p.distance_m);
  v(p.friction);
  v(p.rolling_friction);
  v(p.spinning_friction);
  v(p.restitution);
  v(p.impulse);
  v(p.previous_rhs);
  v(p.lateral_impulse_1);
  v(p.lateral_impulse_2);
  v(p.motion_1);
  v(p.motion_2);
  v(p.cfm_or_stiffness);
  v(p.erp_or_damping);
  v(p.friction_cfm);
  v(p.part_a);
  v(p.index_a);
  v(p.part_b);
  v(p.index_b);
  v(p.flags);
  v(p.lifetime);
}
template <class V>
void visit_fields(V& v, WorldState::Ground& g) {
  v(g.body);
  v(g.touching);
  v(g.pushed);
  v(g.distance_m);
  v(g.point_W);
}
template <class V>
void visit_fields(V& v, WorldState::Manifold& m) {
  v(m.body_a);
  v(m.link_a);
  v(m.body_b);
  v(m.link_b);
  v(m.points);
}

}  // namespace ftasim::engine
