// PhysicsWorld's insides, shared by its two sources: the canonical Bullet world, a shard (one Bullet world with its ground) and PhysicsWorld::Impl. Bullet types: the adapter's sources only.
#pragma once

#include <algorithm>
#include <array>
#include <cstdint>
#include <limits>
#include <memory>
#include <unordered_set>
#include <utility>
#include <vector>

#include <Eigen/Geometry>

#include <btBulletDynamicsCommon.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyInplaceSolverIslandCallback.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

#include "assembly/gravity.h"
#include "engine/bullet/bt_eigen.h"
#include "engine/bullet/physics_world.h"
#include "engine/bullet/shard_layout.h"
#include "engine/bullet/slot_pull_constraint.h"
#include "engine/demand.h"

namespace ftasim::engine {

// The parts of PhysicsWorld's Bullet worlds (not in an anonymous namespace: PhysicsWorld::Impl, one
// type in both sources, holds them).
namespace world_parts {

inline constexpr int kGroundGroup = 1;
inline constexpr int kBodyGroup = 2;
inline constexpr int kPullSweepsPerIteration = 5;

// Every body collider carries its body's index as Bullet's user index; the ground has -1 and
// obstacle i has -2 - i (both in the ground's collision group).
inline int body_of(const btCollisionObject* o) { return o->getUserIndex(); }
inline constexpr int kGroundIndex = -1;
inline int obstacle_user_index(int obstacle) { return -2 - obstacle; }
inline int obstacle_of(int user_index) { return -2 - user_index; }
inline int body_of(const btBroadphaseProxy* p) { return body_of(static_cast<const btCollisionObject*>(p->m_clientObject)); }

inline std::uint64_t pair_key(int a, int b) {
  if (a > b) std::swap(a, b);
  return (std::uint64_t(std::uint32_t(a)) << 32) | std::uint32_t(b);
}

// Links of one multibody never collide with each other: filtered before the broadphase pairs
// them (PITFALLS.md: at 1024 links the pairs alone cost more than the dynamics). Pairs of
// bodies whose collisions are switched off (docking partners) are filtered here too: Bullet's
// per-object ignore list has no effect between two multibodies' link colliders (PITFALLS.md).
struct BodyPairFilter : btOverlapFilterCallback {
  std::unordered_set<std::uint64_t> disabled;  // pair_key of body indices
  bool needBroadphaseCollision(btBroadphaseProxy* a, btBroadphaseProxy* b) const override {
    if (!(a->m_collisionFilterGroup & b->m_collisionFilterMask) || !(b->m_collisionFilterGroup & a->m_collisionFilterMask))
      return false;
    const auto* oa = static_cast<btCollisionObject*>(a->m_clientObject);
    const auto* ob = static_cast<btCollisionObject*>(b->m_clientObject);
    const auto* ca = btMultiBodyLinkCollider::upcast(oa);
    const auto* cb = btMultiBodyLinkCollider::upcast(ob);
    if (ca && cb && ca->m_multiBody == cb->m_multiBody) return false;
    if (disabled.empty()) return true;
    const int ia = body_of(oa), ib = body_of(ob);
    return ia < 0 || ib < 0 || !disabled.contains(pair_key(ia, ib));
  }
};

// Counts the broadphase pairs made and dropped (Bullet's ghost-pair hook: told of every pair the
// cache adds or removes, it changes nothing), for WorldChanges.
struct PairCounter : btOverlappingPairCallback {
  std::int64_t made = 0, dropped = 0;
  btBroadphasePair* addOverlappingPair(btBroadphaseProxy*, btBroadphaseProxy*) override {
    ++made;
    return nullptr;
  }
  void* removeOverlappingPair(btBroadphaseProxy*, btBroadphaseProxy*, btDispatcher*) override {
    ++dropped;
    return nullptr;
  }
  void removeOverlappingPairsContainingProxy(btBroadphaseProxy*, btDispatcher*) override {}
};

// A collider's place in the world's state: its body (-1: the ground) and its link (-1: the base).
struct ColliderKey {
  int body = -1, link = -1;
  auto operator<=>(const ColliderKey&) const = default;
};
inline ColliderKey collider_key(const btCollisionObject* o) {
  const auto* c = btMultiBodyLinkCollider::upcast(o);
  return {body_of(o), c ? c->m_link : -1};
}

// Where a manifold stands in the solver's order: manifolds with contact points first, by their
// two colliders (the lower key first) and the compound children the points are on (one
// manifold per child pair), then those without points (which give the solver nothing).
struct ManifoldKey {
  int empty = 0;
  ColliderKey a, b;
  int part_a = 0, index_a = 0, part_b = 0, index_b = 0;
  auto operator<=>(const ManifoldKey&) const = default;
};
// The lower collider first, with its points' part and child index.
inline ManifoldKey ordered(ManifoldKey k) {
  if (k.b < k.a) {
    std::swap(k.a, k.b);
    std::swap(k.part_a, k.part_b);
    std::swap(k.index_a, k.index_b);
  }
  return k;
}
inline ManifoldKey manifold_key(const btPersistentManifold* m) {
  ManifoldKey k;
  k.empty = m->getNumContacts() == 0 ? 1 : 0;
  k.a = collider_key(m->getBody0());
  k.b = collider_key(m->getBody1());
  if (!k.empty) {
    const btManifoldPoint& p = m->getContactPoint(0);
    k.part_a = p.m_partId0;
    k.index_a = p.m_index0;
    k.part_b = p.m_partId1;
    k.index_b = p.m_index1;
  }
  return ordered(k);
}

// Bullet's dispatcher, counting the contact manifolds it makes and releases (for WorldChanges),
// and putting them in their canonical order (ManifoldKey) for the solver. Bullet solves
// contacts in the order of its manifold array, which is the history of the pairs' creation and
// release (a release moves the last manifold into the freed place); sorted by what they join,
// the solver's input depends on the state alone, so that a world rebuilt from a saved state
// solves as the one that was saved.
struct CountingDispatcher : btCollisionDispatcher {
  using btCollisionDispatcher::btCollisionDispatcher;
  std::int64_t made = 0, released = 0;
  btPersistentManifold* getNewManifold(const btCollisionObject* b0, const btCollisionObject* b1) override {
    ++made;
    return btCollisionDispatcher::getNewManifold(b0, b1);
  }
  void releaseManifold(btPersistentManifold* manifold) override {
    ++released;
    btCollisionDispatcher::releaseManifold(manifold);
  }
  void sort_canonical() {
    const int n = m_manifoldsPtr.size();
    if (n == 0) return;
    btPersistentManifold** m = &m_manifoldsPtr[0];
    // Keys are unique among manifolds with points; std::sort allocates nothing (stable_sort would).
    std::sort(m, m + n, [](const btPersistentManifold* x, const btPersistentManifold* y) {
      return manifold_key(x) < manifold_key(y);
    });
    for (int i = 0; i < n; ++i) m[i]->m_index1a = i;  // where releaseManifold looks for it
  }
};

// Bullet's multibody world with a solver input that depends on the state alone (see
// CountingDispatcher): the manifolds sorted after collision detection and handed to the solver
// in that order, as one island. Bullet's own island processing numbers islands by a union-find
// over the broadphase pairs, whose boxes carry history (each is fattened, and moved only when
// its collider leaves it), then quick-sorts the manifolds by island number, which permutes
// those of one island depending on how many others there are (zero-point manifolds included).
// Here every body is in one island (calculateSimulationIslands), so the pulls, sorted by island,
// keep a fixed permutation of the order they were added, and solveConstraints passes the
// manifolds as sorted. (Not splitting islands would do it too, but Bullet 3.24's unsplit path
// hands the solver m_numConstraints, the rigid constraints' count, as the number of multibody
// constraints: no pull would act.) Solved together, bodies that share no contact or pull do
// not change each other's solution: the solver sweeps all rows until none changes, and the
// rows of a part that no longer changes stay as they are while the others iterate.
struct CanonicalWorld : btMultiBodyDynamicsWorld {
  CountingDispatcher& dispatch;
  btAlignedObjectArray<btCollisionObject*> island_bodies;
  btAlignedObjectArray<btPersistentManifold*> island_manifolds;
  int island = -1;  // the island tag every body has (-1: no body)
  CanonicalWorld(CountingDispatcher* d, btBroadphaseInterface* b, btMultiBodyConstraintSolver* s, btCollisionConfiguration* c)
      : btMultiBodyDynamicsWorld(d, b, s, c), dispatch(*d) {}
  void performDiscreteCollisionDetection() override {
    btMultiBodyDynamicsWorld::performDiscreteCollisionDetection();
    dispatch.sort_canonical();
  }
  void calculateSimulationIslands() override {
    btSimulationIslandManager& islands = *getSimulationIslandManager();
    islands.updateActivationState(this, &dispatch);
    int first = -1;
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      const btCollisionObject* o = m_collisionObjects[i];
      if (o->isStaticOrKinematicObject()) continue;
      if (first < 0) first = o->getIslandTag();
      else islands.getUnionFind().unite(first, o->getIslandTag());
    }
    islands.storeIslandActivationState(this);
  }
  void solveConstraints(btContactSolverInfo& info) override {
    solveExternalForces(info);
    // Bullet's bookkeeping of the islands (activation), then the one island as sorted.
    m_islandManager->buildIslands(&dispatch, this);
    island_bodies.resize(0);
    island = -1;
    for (int i = 0; i < m_collisionObjects.size(); ++i) {
      btCollisionObject* o = m_collisionObjects[i];
      if (o->isStaticOrKinematicObject()) continue;
      island = o->getIslandTag();
      island_bodies.push_back(o);
    }
    island_manifolds.resize(0);
    for (int i = 0; i < dispatch.getNumManifolds(); ++i) {
      btPersistentManifold* m = dispatch.getManifoldByIndexInternal(i);
      if (dispatch.needsResponse(m->getBody0(), m->getBody1())) island_manifolds.push_back(m);
    }
    if (island >= 0)
      m_solverMultiBodyIslandCallback->processIsland(&island_bodies[0], island_bodies.size(),
                                                     island_manifolds.size() ? &island_manifolds[0] : nullptr,
                                                     island_manifolds.size(), island);
    solveInternalConstraints(info);
  }
};

// Bullet's multibody world as the flight needs it (see PhysicsWorld's constructor for why each setting).
inline void set_up_world(CanonicalWorld& w, BodyPairFilter* filter, PairCounter* pairs) {
  w.setGravity(btVector3(0, 0, -assembly::kGravity_m_s2));
  // Keep the solver's order fixed: determinism across runs (PITFALLS.md).
  w.getSolverInfo().m_solverMode &= ~SOLVER_RANDMIZE_ORDER;
  // The pulls (SlotPullConstraint, the only non-contact constraints) are six coupled rows: a
  // force at the arriving com turns the receiving body, which the angular rows feel. Bullet's
  // 10 Gauss-Seidel sweeps leave a few per cent of each step's target unmet, which softens the
  // law (a 1 mm gap closed 1.5 % of it off the law); 5 inner sweeps per sweep meet it to 1e-5
  // (tests/engine/bullet/slot_pull_constraint_test.cpp). Contacts keep Bullet's own iterations.
  w.getSolverInfo().m_numNonContactInnerIterations = kPullSweepsPerIteration;
  w.getPairCache()->setOverlapFilterCallback(filter);
  w.getPairCache()->setInternalGhostPairCallback(pairs);
}

inline btTransform ground_pose() {
  btTransform at;
  at.setIdentity();
  at.setOrigin(btVector3(0, 0, -0.5));  // top face at z = 0
  return at;
}

// Bullet's pools of contact manifolds and collision algorithms: its default (4096 of each) for
// the first world, 256 for each further shard. A pool is allocated and touched whole when its
// world is made (the default's: about 16 ms on this project's machine), and the shards are made
// in the step that splits the bodies, inside the run's time; a pool that runs out takes from
// the heap, in the steps in which contacts are made (WorldChanges), never in a quiet one.
inline btDefaultCollisionConstructionInfo pools(int share) {
  btDefaultCollisionConstructionInfo info;
  info.m_defaultMaxPersistentManifoldPoolSize = share;
  info.m_defaultMaxCollisionAlgorithmPoolSize = share;
  return info;
}
constexpr int kFirstWorldPool = 4096;
constexpr int kShardPool = 256;

// One Bullet world with a ground of its own: every body below kShardMinBodies, one shard of them
// from there on (shard_layout.h). A shard shares nothing with another that a step writes: the
// ground's shape and the pair filter's switches are only read while the shards step, each on its
// own thread (Bullet 3.24 as Debian builds it keeps no other mutable global on this path:
// docs/architecture.md, "Shards").
struct Shard {
  btDefaultCollisionConfiguration config;  // its pools: see pools()
  CountingDispatcher dispatcher{&config};
  btDbvtBroadphase broadphase;
  btMultiBodyConstraintSolver solver;
  CanonicalWorld world{&dispatcher, &broadphase, &solver, &config};
  PairCounter pair_counter;
  btDefaultMotionState ground_motion{ground_pose()};
  std::unique_ptr<btRigidBody> ground;
  std::vector<std::unique_ptr<btRigidBody>> obstacles;  // static, at their poses (Impl::obstacle_poses)
  // The bodies whose ground_contacts or obstacle_contacts entry this shard set in its last pass,
  // to clear before the next (a body that moves to another shard takes its entries along).
  std::vector<int> grounded;
  std::vector<std::uint64_t> touching;  // its body pairs in contact after its last step (pair_key)
  std::vector<std::uint64_t> near;      // its body pairs with a contact point kept at all
  std::int64_t rows = 0, dof_rows = 0;  // the solver's contact rows in the last step (note_changes)
  int live = 0;                         // bodies in it
  // Its bodies and their multibodies, in no particular order (the step's passes over them write
  // each body's own entries only): a pass reads this array, not Bullet's objects, to find them.
  struct Member {
    int body;
    btMultiBody* multibody;
  };
  std::vector<Member> members;
  Eigen::AlignedBox3d bounds;           // its bodies' grown spheres (BodySphere) where they are now
  Shard(int pool, btCollisionShape* ground_shape, double friction, BodyPairFilter* filter,
        const std::vector<std::unique_ptr<btCollisionShape>>& obstacle_shapes, const std::vector<btTransform>& obstacle_poses)
      : config(pools(pool)) {
    set_up_world(world, filter, &pair_counter);
    btRigidBody::btRigidBodyConstructionInfo info(0.0, &ground_motion, ground_shape);
    info.m_friction = friction;
    ground = std::make_unique<btRigidBody>(info);
    ground->setUserIndex(kGroundIndex);  // not a body (BodyPairFilter, touches)
    world.addRigidBody(ground.get(), kGroundGroup, kBodyGroup);
    // The obstacles' shapes are shared by every shard, read only (as the ground's).
    for (std::size_t i = 0; i < obstacle_shapes.size(); ++i) {
      btRigidBody::btRigidBodyConstructionInfo o(0.0, nullptr, obstacle_shapes[i].get());
      o.m_startWorldTransform = obstacle_poses[i];
      o.m_friction = friction;
      obstacles.push_back(std::make_unique<btRigidBody>(o));
      obstacles.back()->setUserIndex(obstacle_user_index(static_cast<int>(i)));
      world.addRigidBody(obstacles.back().get(), kGroundGroup, kBodyGroup);
    }
    touching.reserve(64);
    near.reserve(64);
  }
  ~Shard() {
    for (auto& o : obstacles) world.removeRigidBody(o.get());
    world.removeRigidBody(ground.get());
    world.getPairCache()->setInternalGhostPairCallback(nullptr);  // pair_counter goes before the world
  }
  Shard(const Shard&) = delete;
  Shard& operator=(const Shard&) = delete;
};
}  // namespace world_parts

struct PhysicsWorld::Impl {
  using Shard = world_parts::Shard;
  double dt_s;
  std::unique_ptr<btBoxShape> ground_shape;  // every shard's ground
  double ground_friction = 0.8;
  std::vector<std::unique_ptr<btCollisionShape>> obstacle_shapes;  // every shard's obstacles
  std::vector<btTransform> obstacle_poses;
  world_parts::BodyPairFilter filter;  // every shard's pair cache asks it
  std::vector<std::unique_ptr<Shard>> shards;
  struct Body {
    std::unique_ptr<btMultiBody> multibody;
    std::unique_ptr<btMultiBodyLinkCollider> collider;  // the base's
    std::vector<std::unique_ptr<btMultiBodyLinkCollider>> link_colliders;
    std::unique_ptr<btCompoundShape> compound;                  // collapsed: every module
    std::vector<std::unique_ptr<btCompoundShape>> link_shapes;  // links: one module each
    std::unique_ptr<btConvexHullShape> module_shape;
    // Bullet's base frame relative to frame B: rotation R_B,base and the base's com relative to
    // the body's com. For the collapsed body the base is P at the com.
    Eigen::Matrix3d base_axes_B;
    Eigen::Quaterniond q_base_B;  // the same rotation from B to the base, as a quaternion (R_base,B)
    Eigen::Vector3d base_offset_B = Eigen::Vector3d::Zero();
    bool links = false;
    std::vector<int> link_of_module;  // -1: the base
    std::vector<Eigen::Vector3d> module_com_B;  // each module's com relative to the body com
    int shard = 0;
    double reach_m = 0;  // the grown bounding sphere about the base (BodySphere)
  };
  std::vector<Body> bodies;  // by index; a removed body keeps its slot with no multibody
  int live_bodies = 0;
  // Between two steps the engine reads every body's base and adds its loads, on the stepping
  // thread, while each shard's Bullet objects stay with the thread that steps them: read there
  // and written by it, a multibody's cache lines would cross between the cores twice a step
  // (for 1024 bodies on two threads that doubled the step of the helper's shards). So each
  // shard's step copies its bases out as the step left them, and adds the loads gathered here
  // for it before it steps: one line or two per body cross, in arrays of their own. By body index.
  struct alignas(64) BaseCopy {
    btVector3 position, velocity, omega;
    btQuaternion world_to_base;  // Bullet's rotation from world to base
  };
  struct alignas(64) BaseLoad {
    btVector3 force{0, 0, 0}, torque{0, 0, 0};  // on the base, world frame, as addBaseForce/addBaseTorque take them
  };
  std::vector<BaseCopy> base_copies;
  std::vector<BaseLoad> base_loads;
  void copy_base(std::size_t body, const btMultiBody& mb) {
    base_copies[body] = {mb.getBasePos(), mb.getBaseVel(), mb.getBaseOmega(), mb.getWorldToBaseRot()};
  }
  void copy_base(std::size_t body) { copy_base(body, *bodies[body].multibody); }
  // By body index: where each body's grown bounding sphere is (kept while there are shards).
  std::vector<BodySphere> spheres;
  // By body index, from one pass over each shard's manifolds after each step (a pass per body
  // would cost bodies x manifolds per step with many modules resting on the ground).
  std::vector<GroundContact> ground_contacts;
  std::vector<ObstacleContact> obstacle_contacts;  // by body index, from the same pass
  std::vector<std::uint64_t> touching;  // every shard's touching pairs after the last step, sorted
  std::vector<std::uint64_t> near;      // every shard's pairs with a contact point, sorted
  void find_ground_contacts(Shard& s);
  void count_rows(Shard& s);
  void bound(Shard& s);
  struct Pull {
    std::unique_ptr<SlotPullConstraint> constraint;  // null once removed
    int arriving = -1, receiving = -1;
    bool in_world = false;  // in the world of its bodies' shard (out of it only while bodies move)
  };
  std::vector<Pull> pulls;  // by handle, like bodies
  // WorldChanges: the counts at the end of the last step, the peaks of the contact rows so far.
  std::int64_t added = 0;  // bodies and pulls
  std::int64_t moved = 0;  // bodies moved from one shard to another
  struct Totals {
    std::int64_t added = 0, moved = 0, pairs_made = 0, pairs_dropped = 0, manifolds_made = 0, manifolds_dropped = 0;
  } at_last_step;
  Totals totals() const {
    Totals t{added, moved, 0, 0, 0, 0};
    for (const auto& s : shards) {
      t.pairs_made += s->pair_counter.made;
      t.pairs_dropped += s->pair_counter.dropped;
      t.manifolds_made += s->dispatcher.made;
      t.manifolds_dropped += s->dispatcher.released;
    }
    return t;
  }
  std::int64_t peak_rows = 0, peak_dof_rows = 0;
  WorldChanges last_changes;
  void note_changes();
  // Scratch of the shards' proximity pass and of the moves, sized with the bodies and pulls, so
  // that a step that moves nothing allocates nothing.
  std::vector<int> near_a, near_b, seeds, component, stamp, moving_pulls;
  int stamp_now = 0;

  explicit Impl(double dt) : dt_s(dt) {
    touching.reserve(256);
    near.reserve(256);
  }
  ~Impl() {
    for (std::size_t i = 0; i < bodies.size(); ++i)
      if (bodies[i].multibody) remove(static_cast<int>(i));
    shards.clear();  // before the ground's and the obstacles' shapes
  }
  Body& live(int body) {
    FTASIM_DEMAND(body >= 0 && body < static_cast<int>(bodies.size()) && bodies[static_cast<std::size_t>(body)].multibody,
                  "a world body index names a body in the world (not removed: indices are never reused)");
    return bodies[static_cast<std::size_t>(body)];
  }
  const Body& live(int body) const { return const_cast<Impl*>(this)->live(body); }
  Shard& shard_of(int body) { return *shards[static_cast<std::size_t>(live(body).shard)]; }
  const Shard& shard_of(int body) const { return *shards[static_cast<std::size_t>(live(body).shard)]; }
  // Every collider of a body: the base's and the links'.
  std::vector<btMultiBodyLinkCollider*> colliders(int body) const {
    const Body& b = live(body);
    std::vector<btMultiBodyLinkCollider*> out;
    if (b.collider) out.push_back(b.collider.get());
    for (const auto& c : b.link_colliders) out.push_back(c.get());
    return out;
  }
  Pull& live_pull(int pull) {
    FTASIM_DEMAND(pull >= 0 && pull < static_cast<int>(pulls.size()) && pulls[static_cast<std::size_t>(pull)].constraint,
                  "a PullId names a pull in the world (not removed: ids are never reused)");
    return pulls[static_cast<std::size_t>(pull)];
  }
  void drop(Pull& p) {
    if (p.in_world) shard_of(p.arriving).world.removeMultiBodyConstraint(p.constraint.get());
    p.constraint.reset();
    p.in_world = false;
  }
  // Puts a body's colliders and multibody into a shard's world (base collider first, then the
  // links', as add_body always has).
  void attach(int body, int shard) {
    Body& b = live(body);
    Shard& s = *shards[static_cast<std::size_t>(shard)];
    if (b.collider) s.world.addCollisionObject(b.collider.get(), world_parts::kBodyGroup, world_parts::kGroundGroup | world_parts::kBodyGroup);
    for (const auto& c : b.link_colliders) s.world.addCollisionObject(c.get(), world_parts::kBodyGroup, world_parts::kGroundGroup | world_parts::kBodyGroup);
    s.world.addMultiBody(b.multibody.get());
    s.members.push_back({body, b.multibody.get()});  // within the capacity add_body reserved
    b.shard = shard;
    ++s.live;
  }
  // Takes them out again: removeCollisionObject also drops the colliders' broadphase pairs and
  // contact manifolds in that world.
  void detach(int body) {
    Body& b = live(body);
    Shard& s = shard_of(body);
    for (btMultiBodyLinkCollider* c : colliders(body)) s.world.removeCollisionObject(c);
    s.world.removeMultiBody(b.multibody.get());
    const auto it = std::find_if(s.members.begin(), s.members.end(), [body](const Shard::Member& m) { return m.body == body; });
    *it = s.members.back();
    s.members.pop_back();
    --s.live;
  }
  // A body into another shard. Its contacts stay behind (the next step's collision detection
  // makes them again in the new world, without their warm start); its ground contact reading,
  // and the duty of clearing it, go with it.
  void move(int body, int to) {
    Shard& from = shard_of(body);
    detach(body);
    const auto it = std::find(from.grounded.begin(), from.grounded.end(), body);
    if (it != from.grounded.end()) {
      from.grounded.erase(it);
      shards[static_cast<std::size_t>(to)]->grounded.push_back(body);
    }
    attach(body, to);
    spheres[static_cast<std::size_t>(body)].centre_W = eig(live(body).multibody->getBasePos());
    grow(*shards[static_cast<std::size_t>(to)], body);
    ++moved;
  }
  void grow(Shard& s, int body) {
    const BodySphere& sp = spheres[static_cast<std::size_t>(body)];
    s.bounds.extend(Eigen::AlignedBox3d(sp.centre_W.array() - sp.reach_m, sp.centre_W.array() + sp.reach_m));
  }
  // Every body's sphere and every shard's bounds where the bodies are now.
  void bound_all() {
    for (auto& s : shards) s->bounds.setEmpty();
    for (std::size_t i = 0; i < bodies.size(); ++i) {
      if (!bodies[i].multibody) continue;
      spheres[i] = {eig(bodies[i].multibody->getBasePos()), bodies[i].reach_m};
      grow(*shards[static_cast<std::size_t>(bodies[i].shard)], static_cast<int>(i));
    }
  }
  void add_shards(int count) {
    while (static_cast<int>(shards.size()) < count) {
      shards.push_back(std::make_unique<Shard>(shards.empty() ? world_parts::kFirstWorldPool : world_parts::kShardPool, ground_shape.get(), ground_friction, &filter,
                                               obstacle_shapes, obstacle_poses));
      shards.back()->grounded.reserve(bodies.size());
      shards.back()->members.reserve(bodies.size());
    }
  }
  void unite(int seed);
  void lay_out(const std::vector<int>& live_list, const std::vector<int>& shard);
  void split();
  void keep_touching_bodies_together();
  void remove(int body) {
    Body& b = live(body);
    btMultiBody* mb = b.multibody.get();
    // Its pulls first: they point at the multibody.
    for (Pull& p : pulls)
      if (p.constraint && (p.arriving == body || p.receiving == body)) drop(p);
    btMultiBodyDynamicsWorld& world = shard_of(body).world;
    for (int i = world.getNumMultiBodyConstraints() - 1; i >= 0; --i) {
      btMultiBodyConstraint* c = world.getMultiBodyConstraint(i);
      if (c->getMultiBodyA() == mb || c->getMultiBodyB() == mb) world.removeMultiBodyConstraint(c);
    }
    detach(body);
    --live_bodies;
    spheres[static_cast<std::size_t>(body)].reach_m = -1.0;
    // Colliders before the multibody and the shapes they point at.
    b.collider.reset();
    b.link_colliders.clear();
    b.multibody.reset();
    b.link_shapes.clear();
    b.compound.reset();
    b.module_shape.reset();
  }
};

}  // namespace ftasim::engine
