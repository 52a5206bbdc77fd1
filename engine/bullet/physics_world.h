// PhysicsWorld: the Bullet multibody world of one simulation (double precision; from 512 bodies, shards of it stepped in parallel), behind a Bullet-free interface.
#pragma once

#include <array>
#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "engine/body_model.h"
#include "engine/body_state.h"
#include "engine/bullet/shard_layout.h"
#include "engine/scenario.h"
#include "engine/slot_pull.h"
#include "engine/world_state.h"

namespace ftasim::engine {

// What Bullet itself holds for a body, read back from its own objects (for cross-checks).
// The composite of the base and every link (each its mass, diagonal inertia and world pose).
struct BulletMassReadback {
  double mass_kg = 0;
  Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  Eigen::Matrix3d inertia_W_kgm2 = Eigen::Matrix3d::Zero();  // about com_W, world axes
  int links = 0;
  int collider_children = 0;  // module tetrahedra
};

// What the Bullet world holds right now (for checks that a removal left nothing behind).
struct WorldCounts {
  int bodies_live = 0;         // added and not removed
  int collision_objects = 0;   // the ground and every live body's colliders
  int overlapping_pairs = 0;   // broadphase pairs
  int multibody_constraints = 0;
};

// What a pull applied to the arriving body over one step (world frame): the force at its com
// and the torque. The receiving body got the opposite force at that point and the opposite
// torque. Per row of the constraint (0..2 force, N; 3..5 torque, N m): Bullet's applied impulse
// over the step, and the bound the solver clamped it to.
struct PullWrench {
  Eigen::Vector3d force_W = Eigen::Vector3d::Zero();
  Eigen::Vector3d torque_W = Eigen::Vector3d::Zero();
  std::array<double, 6> row_load = {0, 0, 0, 0, 0, 0};
  std::array<double, 6> row_bound = {0, 0, 0, 0, 0, 0};
};

// Bullet's collision margin of each module's tetrahedron: the collider is the tetrahedron grown by
// this much all round, so that touching shapes meet in the margin (robust contacts).
inline constexpr double kModuleColliderMargin_m = 0.002;

// How far the colliders of two bodies go into each other: the tetrahedra themselves, without
// their margins (two bodies sharing a port vertex in their slots: about 0).
struct BodyPenetration {
  int body_a = 0, body_b = 0;  // body_a < body_b
  double depth_m = 0;          // the deepest over the pair's module pairs; negative: apart by that much
};

// A body's contact with the ground, as the last step() left it (the manifolds Bullet's collision
// detection made at the start of that step, over every collider of the body).
struct GroundContact {
  bool touching = false;  // a contact point within 1 mm of the ground, or into it
  // The nearest contact point's distance (negative: into the ground); +inf without one.
  double distance_m = std::numeric_limits<double>::infinity();
  // The solver pushed the body off the ground during the step (speculative contacts included:
  // Bullet brakes a body that would reach the ground within the step before it touches).
  bool pushed = false;
  Eigen::Vector3d point_W = Eigen::Vector3d::Zero();  // the deepest contact point on the body
  // Bullet keeps a manifold with the ground (within its breaking threshold, a few cm): the body
  // may meet the ground within a step or two.
  bool near() const { return distance_m < std::numeric_limits<double>::infinity(); }
};

// A body's contact with the field's obstacles (GroundDef::obstacles), read as the ground's: the
// same fields over every obstacle together, and which obstacle holds the nearest point.
struct ObstacleContact : GroundContact {
  int obstacle = -1;  // index into GroundDef::obstacles; -1 without a contact
};

// How far a body's colliders go into an obstacle (the solids, without their margins).
struct ObstaclePenetration {
  int body = 0, obstacle = 0;
  double depth_m = 0;  // the deepest; negative: apart by that much
};

// How the world's collision and constraint structure changed with the last step() (counting what
// changed between it and the step before, such as bodies added). Bullet sizes its work arrays as
// the structure grows (a pair's collision algorithm, a manifold, more contact rows for the
// solver, the first step of a new body or pull), so those are the steps in which it may
// allocate; a step without any of these reuses what they hold (tests/engine/step_allocation_test.cpp).
struct WorldChanges {
  int bodies_or_pulls_added = 0;                  // add_body or add_pull: every body before the first step
  int bodies_moved = 0;                           // into another shard (its colliders into another Bullet world)
  int pairs_made = 0, pairs_dropped = 0;          // broadphase pairs: two colliders' boxes began or ceased to overlap
  int manifolds_made = 0, manifolds_dropped = 0;  // contact manifolds, also of a compound's children
  // Made in the step before: a compound collider's pair gathers its children's manifolds into an
  // array of its own the step after a child's manifold was made (btCompoundCollisionAlgorithm).
  int manifolds_made_before = 0;
  // More contact rows for the solver than after any earlier step (points within Bullet's contact
  // processing threshold, or those points weighted by the degrees of freedom of the two bodies).
  bool contact_peak = false;
  bool any() const {
    return bodies_or_pulls_added + bodies_moved + pairs_made + pairs_dropped + manifolds_made + manifolds_dropped + manifolds_made_before > 0 ||
           contact_peak;
  }
};

struct GroundDef {
  double half_extent_m = 500.0;  // a large finite box: an infinite plane pairs with every collider (PITFALLS.md)
  double friction = 0.8;
  // Static boxes and vertical cylinders standing in the field (`obstacles:`), with the ground's
  // friction: in every shard's world, as the ground is.
  std::vector<scenario::Obstacle> obstacles;
};

// The field a scenario's bodies fly in: the ground and its obstacles.
inline GroundDef field_of(const scenario::Scenario& s) {
  GroundDef g;
  g.obstacles = s.obstacles;
  return g;
}

class PhysicsWorld {
 public:
  PhysicsWorld(double dt_s, const GroundDef& ground = {});
  ~PhysicsWorld();
  PhysicsWorld(const PhysicsWorld&) = delete;
  PhysicsWorld& operator=(const PhysicsWorld&) = delete;

  // A rigid body, as one of two representations of the same physics. Collapsed: one base with
  // the body's mass and principal inertia and a compound collider of its modules' tetrahedra
  // (fastest). Links: one multibody whose modules are links held by fixed joints along the latch
  // tree, each with its own mass, inertia and collider (joint structure kept). Returns its index.
  int add_body(const BodyModel& body, const BodyState& initial,
               scenario::Representation representation = scenario::Representation::Collapsed);
  // Links: module tree index 0 is the base, the others are links 0.. in tree order.
  bool has_links(int body) const;

  // Takes the body out of the world: its multibody, its colliders (and their broadphase pairs
  // and contacts) and every multibody constraint that involves it. Indices are never reused:
  // the other bodies keep theirs. Using a removed body other than through removed() is a bug
  // (asserted).
  void remove_body(int body);
  bool removed(int body) const;
  int bodies_added() const;  // indices handed out so far, removed bodies included

  // Whether the colliders of two different bodies may touch (both representations; links of one
  // body never pair). Disabling drops their current broadphase pairs and contacts; restoring
  // finds the pairs that overlap now at once, without waiting for the bodies to move.
  void set_pair_collision(int body_a, int body_b, bool collide);
  // Whether any collider of body_a is in contact with any collider of body_b (penetration or a
  // gap under 1 mm, as touches_ground).
  bool touches(int body_a, int body_b) const;
  WorldCounts counts() const;

  // A pull of `arriving` into its slot on `receiving` (SlotPullDef, both representations: it
  // acts on the bases, which carry the rigid body); acts from the next step() on. Returns its
  // handle; handles are never reused. remove_body removes every pull of the body first, so no
  // pull outlives a body it holds.
  PullId add_pull(int arriving, int receiving, const SlotPullDef& pull);
  void remove_pull(PullId pull);
  bool has_pull(PullId pull) const;  // added, and removed neither by remove_pull nor with a body
  PullWrench pull_wrench(PullId pull) const;  // over the last step (zero before the first)

  BodyState state(int body) const;
  // World-frame force at the com and torque; cleared by each step().
  void apply(int body, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W);
  // World-frame force at module `module`'s own com (index in the body's module list) and torque;
  // in the collapsed representation the same as apply() with the force's moment about the com.
  void apply_to_module(int body, int module, const Eigen::Vector3d& force_W, const Eigen::Vector3d& torque_W);
  // One Bullet step of dt (gravity, applied forces, contacts) with the shards' Bullet steps run by for_each(n, f), which calls f(k) once
  // for each k in [0, n), in any order and on any threads (StepExecutor::for_each): each
  // shard's world is stepped by one call and touches nothing another call does. What the step
  // gives does not depend on how for_each spreads them. Returns what for_each returns.
  template <class ForEach>
  auto step(ForEach&& for_each) {
    const int n = begin_step();
    auto ran = for_each(static_cast<std::size_t>(n), [this](std::size_t k) { step_shard(static_cast<int>(k)); });
    end_step();
    return ran;
  }
  // The parts of step(), for its template: the shards laid out (the first step with
  // kShardMinBodies or more bodies splits them) and every pair of bodies that may touch put
  // into one shard (shard_layout.h), serially; returns the shard count. Then each shard's step
  // (concurrently with the others'), then the changes summed in shard order.
  int begin_step();
  void step_shard(int shard);
  void end_step();
  // One Bullet step of dt: gravity, applied forces, contacts (the shards one after another).
  void step() {
    step([](std::size_t n, const auto& f) {
      for (std::size_t k = 0; k < n; ++k) f(k);
      return 1;
    });
  }
  // How many Bullet worlds the bodies are split into (1 below kShardMinBodies), and a body's.
  int shards() const;
  int shard_of(int body) const;

  // Saving and restoring (engine/world_state.h). save_state: after a step, everything Bullet
  // carries into the next one beyond the bodies' models. To restore, build a new world with the
  // same bodies at the same indices (add_body_at, in increasing index order, each in about the
  // pose saved) and the live pulls at their handles in WorldState::pull_order (restore_pull),
  // then restore_state: the bases exactly as saved, the collision switches, and every contact
  // manifold with its points (Bullet's collision detection makes the manifolds where the
  // colliders are now; the saved points replace theirs). The world then steps as the saved one
  // did: Bullet's solver sees its input in an order that depends on this state alone.
  WorldState save_state() const;
  int add_body_at(int index, const BodyModel& body, const BodyState& initial, scenario::Representation representation);
  void restore_pull(PullId pull, int arriving, int receiving, const SlotPullDef& def);
  void restore_state(const WorldState& state);
  int pulls_added() const;
  // What the last step() changed (zeros before the first).
  const WorldChanges& last_step_changes() const;
  BulletMassReadback readback(int body) const;
  // A module of a links body as Bullet holds it now: its link's mass and the world position of its
  // com (the link's origin); module 0 is the base. For cross-checks of per-module loads.
  struct ModuleReadback {
    double mass_kg = 0.0;
    Eigen::Vector3d com_W = Eigen::Vector3d::Zero();
  };
  ModuleReadback module_readback(int body, int module) const;
  // Whether any collider of the body touches the ground (a contact with penetration or touch).
  bool touches_ground(int body) const { return ground_contact(body).touching; }
  GroundContact ground_contact(int body) const;
  // The body's contact with the obstacles, as the last step() left it (as ground_contact).
  ObstacleContact obstacle_contact(int body) const;
  // The pairs of different bodies with a contact point within 1 mm (or into each other) after
  // the last step(): pair keys a << 32 | b of body indices, a < b, sorted. Pairs whose
  // collisions are off have none.
  const std::vector<std::uint64_t>& touching_pairs() const;
  // The pairs of different bodies Bullet keeps a contact point between after the last step (within
  // its breaking threshold, about 2 cm): every touching pair among them. Keys and order as above.
  const std::vector<std::uint64_t>& near_pairs() const;
  // One pass of Bullet's collision detection over the bodies where they are now (no step): for
  // each pair of different bodies (not the ground) whose colliders come within Bullet's contact
  // threshold (about 2 cm) of each other, the deepest penetration, in body order.
  std::vector<BodyPenetration> body_penetrations();
  // The same pass against the obstacles: each body's deepest penetration into each obstacle its
  // colliders come within the contact threshold of, by body and then obstacle.
  std::vector<ObstaclePenetration> obstacle_penetrations();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ftasim::engine
